#include "solvers/poisson.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/test_support.h"

namespace tl::solvers {
namespace {

constexpr int kW = 160, kH = 120;

/// A smooth linear-light gradient, 3 channels of different slopes.
Image gradient(float offset = 0.0f) {
    Image img(kW, kH, 3, PixelType::Float);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            img.at<float>(x, y, 0) = offset + 0.1f + 0.6f * float(x) / kW;
            img.at<float>(x, y, 1) = offset + 0.2f + 0.5f * float(y) / kH;
            img.at<float>(x, y, 2) = offset + 0.3f + 0.2f * float(x + y) / (kW + kH);
        }
    return img;
}

/// The rectangle [x0, x1) × [y0, y1) as a U8 mask.
Image rectMask(int x0, int y0, int x1, int y1) {
    Image m(kW, kH, 1, PixelType::U8);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) m.at<std::uint8_t>(x, y) = 255;
    return m;
}

Image fill(const Image& image, const Image& mask, const Image& guide, PoissonParams p = {},
           PoissonStats* stats = nullptr) {
    SilentProgress progress;
    auto r = poissonFill(image, mask, guide, p, progress, stats);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(*r) : Image();
}

float maxDiffInside(const Image& a, const Image& b, const Image& mask) {
    float worst = 0.0f;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (mask.at<std::uint8_t>(x, y))
                for (int c = 0; c < a.channels(); ++c)
                    worst = std::max(worst, std::abs(a.at<float>(x, y, c) - b.at<float>(x, y, c)));
    return worst;
}

TEST(PoissonFill, SmoothGradientIsReconstructedWithinOneLevel) {
    // The gradient's own Laplacian is 0, so filling a hole in it is exact whatever constant
    // offset the guide has (Pérez) — and with the guide itself, for any ε.
    const Image img = gradient();
    const Image mask = rectMask(40, 30, 110, 90);
    PoissonParams perez;
    perez.epsilon = 0.0f;
    EXPECT_LT(maxDiffInside(fill(img, mask, gradient(0.3f), perez), img, mask), 1.0f / 255);
    EXPECT_LT(maxDiffInside(fill(img, mask, img), img, mask), 1.0f / 255);
    Image flat(kW, kH, 3, PixelType::Float);  // no guide at all: membrane interpolation
    EXPECT_LT(maxDiffInside(fill(img, mask, flat, perez), img, mask), 1.0f / 255);
}

TEST(PoissonFill, PixelsOutsideTheMaskAreUntouched) {
    const Image img = test::noiseImage(4, kW, kH, 3, PixelType::Float, 0.0f, 1.0f);
    const Image mask = rectMask(50, 50, 70, 60);
    const Image out = fill(img, mask, gradient());
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (!mask.at<std::uint8_t>(x, y))
                for (int c = 0; c < 3; ++c) ASSERT_EQ(out.at<float>(x, y, c), img.at<float>(x, y, c));
}

TEST(PoissonFill, GuideStepEdgeIsKept) {
    // The guide has a vertical step 0.2 → 0.8 at x = 80 running through the hole; the image
    // around the hole is the guide 0.1 brighter. The fill keeps the step's height.
    Image guide(kW, kH, 1, PixelType::Float), img(kW, kH, 1, PixelType::Float);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            guide.at<float>(x, y) = x < 80 ? 0.2f : 0.8f;
            img.at<float>(x, y) = guide.at<float>(x, y) + 0.1f;
        }
    const Image mask = rectMask(50, 30, 110, 90);
    for (float eps : {0.0f, PoissonParams{}.epsilon}) {
        PoissonParams p;
        p.epsilon = eps;
        const Image out = fill(img, mask, guide, p);
        for (int y = 30; y < 90; ++y) {
            ASSERT_NEAR(out.at<float>(80, y) - out.at<float>(79, y), 0.6f, 0.01f) << y << " eps " << eps;
            ASSERT_NEAR(out.at<float>(79, y) - out.at<float>(78, y), 0.0f, 0.01f) << y << " eps " << eps;
        }
    }
}

/// The largest |f(p) − f(q)| over 4-neighbour pairs with p in the mask and q outside.
float maxBoundaryJump(const Image& f, const Image& mask) {
    float worst = 0.0f;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x + 1 < kW; ++x)
            for (auto [qx, qy] : {std::pair{x + 1, y}, {x, std::min(y + 1, kH - 1)}}) {
                if ((mask.at<std::uint8_t>(x, y) != 0) == (mask.at<std::uint8_t>(qx, qy) != 0)) continue;
                for (int c = 0; c < f.channels(); ++c)
                    worst = std::max(worst, std::abs(f.at<float>(x, y, c) - f.at<float>(qx, qy, c)));
            }
    return worst;
}

/// The largest |g(p) − g(q)| over all 4-neighbour pairs.
float maxGradient(const Image& g) {
    float worst = 0.0f;
    for (int y = 0; y + 1 < kH; ++y)
        for (int x = 0; x + 1 < kW; ++x)
            for (int c = 0; c < g.channels(); ++c)
                worst = std::max({worst, std::abs(g.at<float>(x + 1, y, c) - g.at<float>(x, y, c)),
                                  std::abs(g.at<float>(x, y + 1, c) - g.at<float>(x, y, c))});
    return worst;
}

TEST(PoissonFill, BoundaryIsSeamless) {
    // A textured guide 0.3 darker than the image: pasted as is, it jumps by ~0.3 at the mask's
    // edge; reconstructed, no jump exceeds the guide's (and the image's) own steepest step.
    const Image img = gradient(0.3f);
    Image guide = test::noiseImage(8, kW, kH, 3, PixelType::Float, 0.0f, 0.04f);
    const Image base = gradient();
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW * 3; ++x) guide.row<float>(y)[x] += base.row<float>(y)[x];
    const Image mask = rectMask(30, 20, 120, 100);
    const float bound = std::max(maxGradient(guide), maxGradient(img));
    Image pasted = img.clone();
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            if (mask.at<std::uint8_t>(x, y))
                for (int c = 0; c < 3; ++c) pasted.at<float>(x, y, c) = guide.at<float>(x, y, c);
    EXPECT_GT(maxBoundaryJump(pasted, mask), 0.2f);  // what a seam looks like
    for (float eps : {0.0f, PoissonParams{}.epsilon}) {
        PoissonParams p;
        p.epsilon = eps;
        EXPECT_LE(maxBoundaryJump(fill(img, mask, guide, p), mask), bound) << "eps " << eps;
    }
}

TEST(PoissonFill, EpsilonLimitsColourBleeding) {
    // The image around a 100 × 100 hole is tinted red (+0.4 in R) against a grey guide. Pérez
    // (ε = 0) carries the tint to the hole's centre in full; Tanaka's ε = 1e-3 lets it decay
    // over ~1/√ε ≈ 32 px, so the centre is much closer to the guide's own colour.
    const int w = 140, h = 140;
    Image guide(w, h, 3, PixelType::Float), img(w, h, 3, PixelType::Float), mask(w, h, 1, PixelType::U8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) guide.at<float>(x, y, c) = 0.5f;
            img.at<float>(x, y, 0) = 0.9f;
            img.at<float>(x, y, 1) = img.at<float>(x, y, 2) = 0.5f;
            if (x >= 20 && x < 120 && y >= 20 && y < 120) mask.at<std::uint8_t>(x, y) = 255;
        }
    SilentProgress progress;
    PoissonParams perez;
    perez.epsilon = 0.0f;
    auto a = poissonFill(img, mask, guide, perez, progress);
    PoissonStats stats;
    auto b = poissonFill(img, mask, guide, PoissonParams{}, progress, &stats);
    ASSERT_TRUE(a.ok() && b.ok());
    const float tintPerez = a->at<float>(70, 70, 0) - 0.5f, tintTanaka = b->at<float>(70, 70, 0) - 0.5f;
    EXPECT_NEAR(tintPerez, 0.4f, 1e-3f);
    EXPECT_LT(tintTanaka, 0.3f);  // 0.21 measured: about half of the tint is gone 50 px in
    EXPECT_GT(tintTanaka, 0.0f);
    EXPECT_NEAR(b->at<float>(20, 70, 0) - 0.5f, 0.4f, 0.05f);  // next to the boundary: the image's tint
    EXPECT_LT(stats.relativeResidual, 1e-6);
    EXPECT_EQ(stats.regionWidth, 102);  // the hole plus a one-pixel border: cost follows the hole
    EXPECT_EQ(stats.regionHeight, 102);
}

TEST(PoissonFill, EmptyAndFullMasks) {
    const Image img = gradient(), guide = gradient(0.2f);
    Image none(kW, kH, 1, PixelType::U8), all(kW, kH, 1, PixelType::U8);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) all.at<std::uint8_t>(x, y) = 255;
    EXPECT_TRUE(test::imagesNear(fill(img, none, guide), img, 0.0f));
    EXPECT_TRUE(test::imagesNear(fill(img, all, guide), guide, 1e-6f));  // no boundary: the guide
}

TEST(PoissonFill, MaskTouchingTheImageBorder) {
    const Image img = gradient();
    const Image mask = rectMask(0, 0, 50, 40);  // the border is zero-flux, the rest Dirichlet
    PoissonParams perez;
    perez.epsilon = 0.0f;
    EXPECT_LT(maxDiffInside(fill(img, mask, gradient(0.3f), perez), img, mask), 1.0f / 255);
}

TEST(PoissonFill, MismatchedShapesAreRefused) {
    SilentProgress progress;
    Image a(10, 10, 3, PixelType::Float), b(10, 10, 1, PixelType::Float), m(10, 10, 1, PixelType::U8);
    EXPECT_FALSE(poissonFill(a, m, b, {}, progress).ok());
    Image m2(10, 11, 1, PixelType::U8);
    EXPECT_FALSE(poissonFill(a, m2, a, {}, progress).ok());
}

TEST(PoissonFill, ParamsRoundTripThroughJson) {
    PoissonParams p;
    p.epsilon = 0.01f;
    PoissonParams q;
    ASSERT_TRUE(readFields(writeFields(p), q, JsonLocation{"a.json", ""}).ok());
    EXPECT_FLOAT_EQ(q.epsilon, 0.01f);
    nlohmann::json bad = writeFields(p);
    bad["epsilon"] = -1.0;
    EXPECT_FALSE(readFields(bad, q, JsonLocation{"a.json", ""}).ok());
}

}  // namespace
}  // namespace tl::solvers
