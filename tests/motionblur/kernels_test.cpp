#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "motionblur/kernels.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace {

/// Matlab's fspecial('motion', len, theta), transcribed from its documented algorithm (the
/// toolbox source): a half matrix of 1 − distance to the rotated line, with the end pixels'
/// distance measured to the line's end point, unfolded by rot90(·, 2), normalized, flipped up
/// down when cos θ > 0. Rows run down the image, θ is counter-clockwise with y up. Written
/// independently of psfFromSegment, on purpose.
struct Matrix {
    int rows = 0, cols = 0;
    std::vector<double> v;
    double& at(int r, int c) { return v[static_cast<std::size_t>(r) * cols + c]; }
    double at(int r, int c) const { return v[static_cast<std::size_t>(r) * cols + c]; }
};

Matrix fspecialMotion(double len, double theta) {
    const double eps = 2.220446049250313e-16;
    len = std::max(1.0, len);
    double half = (len - 1) / 2;
    double phi = std::fmod(theta, 180.0) / 180.0 * std::numbers::pi;
    double cosphi = std::cos(phi), sinphi = std::sin(phi);
    double xsign = cosphi > 0 ? 1 : (cosphi < 0 ? -1 : 0);
    const double linewdt = 1;
    double sx = std::trunc(half * cosphi + linewdt * xsign - len * eps);
    double sy = std::trunc(half * sinphi + linewdt - len * eps);
    // [x y] = meshgrid(0:xsign:sx, 0:sy)
    std::vector<double> xs, ys;
    if (xsign == 0) xs = {0};
    else
        for (double x = 0; xsign > 0 ? x <= sx + 1e-9 : x >= sx - 1e-9; x += xsign) xs.push_back(x);
    for (double y = 0; y <= sy + 1e-9; y += 1) ys.push_back(y);
    Matrix d{static_cast<int>(ys.size()), static_cast<int>(xs.size()), {}};
    d.v.resize(static_cast<std::size_t>(d.rows) * d.cols);
    for (int r = 0; r < d.rows; ++r)
        for (int c = 0; c < d.cols; ++c) {
            double x = xs[c], y = ys[r];
            double dist2line = y * cosphi - x * sinphi;
            double rad = std::sqrt(x * x + y * y);
            if (rad >= half && std::abs(dist2line) <= linewdt) {
                double x2lastpix = half - std::abs((x + dist2line * sinphi) / cosphi);
                dist2line = std::sqrt(dist2line * dist2line + x2lastpix * x2lastpix);
            }
            dist2line = linewdt + eps - std::abs(dist2line);
            d.at(r, c) = dist2line < 0 ? 0 : dist2line;
        }
    // h = rot90(d, 2); h(end + (1:end) − 1, end + (1:end) − 1) = d
    Matrix h{2 * d.rows - 1, 2 * d.cols - 1, {}};
    h.v.assign(static_cast<std::size_t>(h.rows) * h.cols, 0.0);
    for (int r = 0; r < d.rows; ++r)
        for (int c = 0; c < d.cols; ++c) h.at(r, c) = d.at(d.rows - 1 - r, d.cols - 1 - c);
    for (int r = 0; r < d.rows; ++r)
        for (int c = 0; c < d.cols; ++c) h.at(d.rows - 1 + r, d.cols - 1 + c) = d.at(r, c);
    double sum = 0;
    for (double t : h.v) sum += t;
    for (double& t : h.v) t /= sum + eps * len * len;
    if (cosphi > 0) {
        Matrix f = h;
        for (int r = 0; r < h.rows; ++r)
            for (int c = 0; c < h.cols; ++c) f.at(r, c) = h.at(h.rows - 1 - r, c);
        h = f;
    }
    return h;
}

/// Our PSF of a centred motion of length L at angle θ (counter-clockwise, y up).
Kernel centredPsf(float L, float thetaDeg) {
    float t = thetaDeg * std::numbers::pi_v<float> / 180.0f;
    glm::vec2 v = L * glm::vec2(std::cos(t), -std::sin(t));
    return psfFromSegment(-0.5f * v, 0.5f * v);
}

/// Largest difference between the Matlab matrix (centred) and our kernel over both supports.
double worstDifference(const Matrix& m, const Kernel& k) {
    double worst = 0;
    int cr = m.rows / 2, cc = m.cols / 2;
    for (int r = 0; r < m.rows; ++r)
        for (int c = 0; c < m.cols; ++c) worst = std::max(worst, std::abs(m.at(r, c) - k.at(c - cc, r - cr)));
    for (int dy = -k.originY; dy < k.height - k.originY; ++dy)
        for (int dx = -k.originX; dx < k.width - k.originX; ++dx) {
            int r = dy + cr, c = dx + cc;
            double mv = (r >= 0 && c >= 0 && r < m.rows && c < m.cols) ? m.at(r, c) : 0.0;
            worst = std::max(worst, std::abs(mv - k.at(dx, dy)));
        }
    return worst;
}

}  // namespace

TEST(Psf, SumsToOne) {
    for (float L : {1.0f, 2.5f, 10.0f, 37.3f})
        for (float th : {0.0f, 17.0f, 45.0f, 90.0f, 133.0f}) EXPECT_NEAR(centredPsf(L, th).sum(), 1.0f, 1e-6f) << L << " " << th;
    glm::vec2 path[] = {{0, 0}, {10, 5}, {20, -3}};
    EXPECT_NEAR(psfFromPath(path).sum(), 1.0f, 1e-6f);
}

TEST(Psf, ZeroMotionIsADirac) {
    Kernel k = psfFromSegment({0, 0}, {0, 0});
    EXPECT_TRUE(k.isDirac());
    EXPECT_EQ(k.width, 1);
    EXPECT_EQ(k.height, 1);
    EXPECT_FLOAT_EQ(k.at(0, 0), 1.0f);
    EXPECT_TRUE(psfFromPath(std::span<const glm::vec2>{}).isDirac());
}

TEST(Psf, TenPixelsMatchesMatlabFspecialMotion) {
    // 9 full taps + 2 half taps, sum 10 before normalization.
    Kernel k = centredPsf(10, 0);
    ASSERT_EQ(k.width, 11);
    ASSERT_EQ(k.height, 1);
    EXPECT_NEAR(k.at(-5, 0), 0.05f, 1e-7f);
    EXPECT_NEAR(k.at(5, 0), 0.05f, 1e-7f);
    for (int dx = -4; dx <= 4; ++dx) EXPECT_NEAR(k.at(dx, 0), 0.1f, 1e-7f);
    EXPECT_LT(worstDifference(fspecialMotion(10, 0), k), 1e-7);
}

TEST(Psf, AxisAlignedAndDiagonalMotionsMatchMatlabFspecialMotion) {
    for (double L : {3.0, 5.0, 8.0, 10.0, 15.0, 21.0, 40.0})
        for (double th : {0.0, 90.0, 180.0, 45.0, 135.0}) {
            Matrix m = fspecialMotion(L, th);
            Kernel k = centredPsf(float(L), float(th));
            EXPECT_LT(worstDifference(m, k), 2e-7) << "fspecial('motion', " << L << ", " << th << ")";
        }
}

TEST(Psf, AnchorsShiftTheKernelAlongTheMotion) {
    glm::vec2 rel[] = {{0, 0}, {10, 0}};
    Kernel mid = psfFromPath(anchorTrajectory(rel, Anchor::Middle));
    Kernel start = psfFromPath(anchorTrajectory(rel, Anchor::Start));
    Kernel end = psfFromPath(anchorTrajectory(rel, Anchor::End));
    EXPECT_NEAR(mid.centroid().x, 0.0f, 1e-5f);
    EXPECT_NEAR(start.centroid().x, 5.0f, 1e-5f);
    EXPECT_NEAR(end.centroid().x, -5.0f, 1e-5f);
    for (int dx = -6; dx <= 16; ++dx) {
        EXPECT_FLOAT_EQ(start.at(dx, 0), mid.at(dx - 5, 0)) << dx;
        EXPECT_FLOAT_EQ(end.at(dx - 10, 0), mid.at(dx - 5, 0)) << dx;
    }
    // Start: the photo shows the object where the exposure began; nothing lies behind it.
    EXPECT_EQ(start.at(-1, 0), 0.0f);
    EXPECT_GT(start.at(0, 0), 0.0f);
    EXPECT_EQ(end.at(1, 0), 0.0f);
}

TEST(Psf, PathIsTheUnionOfItsSegments) {
    // An L: 10 px right, then 10 px down. The corner is counted once (union, not a sum).
    glm::vec2 path[] = {{0, 0}, {10, 0}, {10, 10}};
    Kernel k = psfFromPath(path);
    float full = k.at(5, 0);
    EXPECT_GT(full, 0.0f);
    EXPECT_FLOAT_EQ(k.at(10, 0), full);
    EXPECT_FLOAT_EQ(k.at(10, 5), full);
    EXPECT_FLOAT_EQ(k.at(0, 0), 0.5f * full);   // shortened half a pixel at the path's ends
    EXPECT_FLOAT_EQ(k.at(10, 10), 0.5f * full);
    EXPECT_EQ(k.at(5, 5), 0.0f);
    EXPECT_NEAR(full, 1.0f / 20.0f, 1e-6f);      // 19 full taps + 2 half taps
}

TEST(Psf, NonFiniteInputGivesADirac) {
    Kernel k = psfFromSegment({0, 0}, {std::nanf(""), 3});
    EXPECT_TRUE(k.isDirac());
}

TEST(Convolve, MatchesTheDirectConvolution) {
    // Same taps, different summation order (row runs of taps vs. the whole box in double):
    // float rounding of ≤ 100 products of values ≤ 1 stays below 1e-5.
    Image src = test::noiseImage(3, 97, 61, 4, PixelType::Float, 0.0f, 1.0f);
    for (float th : {0.0f, 30.0f, 45.0f, 90.0f, 161.0f}) {
        Kernel k = centredPsf(23.0f, th);
        Image a(97, 61, 4, PixelType::Float), b(97, 61, 4, PixelType::Float);
        convolve(src.view(), k, a.view());
        convolveDirect(src.view(), k, b.view());
        EXPECT_IMAGES_NEAR(a.view(), b.view(), 1e-5f);
    }
    // An off-centre path kernel over a sub-region; outside it dst is untouched.
    glm::vec2 path[] = {{0, 0}, {12, 4}, {3, 15}};
    Kernel k = psfFromPath(path);
    Image a(97, 61, 3, PixelType::Float), b(97, 61, 3, PixelType::Float);
    Image src3 = test::noiseImage(4, 97, 61, 3, PixelType::Float, 0.0f, 1.0f);
    PixelRect r{10, 5, 70, 50};
    convolve(src3.view(), k, a.view(), r);
    convolveDirect(src3.view(), k, b.view(), r);
    EXPECT_IMAGES_NEAR(a.view(), b.view(), 1e-5f);
    EXPECT_EQ(a.at<float>(5, 3, 0), 0.0f);
}

TEST(Convolve, DiracLeavesTheImageUnchanged) {
    Image src = test::noiseImage(5, 40, 30, 3, PixelType::Float, 0.0f, 1.0f);
    Image out(40, 30, 3, PixelType::Float);
    convolve(src.view(), Kernel{}, out.view());
    EXPECT_TRUE(identical(src.view(), out.view()));
}

TEST(Convolve, ShiftsContentAlongTheMotion) {
    // A single bright pixel blurred with a start-anchored 8 px motion to the right spreads over
    // x … x + 8, not to its left.
    Image src(32, 5, 1, PixelType::Float);
    src.at<float>(10, 2) = 1.0f;
    glm::vec2 rel[] = {{0, 0}, {8, 0}};
    Image out(32, 5, 1, PixelType::Float);
    convolve(src.view(), psfFromPath(anchorTrajectory(rel, Anchor::Start)), out.view());
    EXPECT_EQ(out.at<float>(9, 2), 0.0f);
    EXPECT_NEAR(out.at<float>(10, 2), 0.5f / 8, 1e-6f);
    EXPECT_NEAR(out.at<float>(14, 2), 1.0f / 8, 1e-6f);
    EXPECT_NEAR(out.at<float>(18, 2), 0.5f / 8, 1e-6f);
    EXPECT_EQ(out.at<float>(19, 2), 0.0f);
}

}  // namespace tl::motionblur
