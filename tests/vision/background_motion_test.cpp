// Background motion: a homography from feature matches with RANSAC, ignoring object masks, on a
// synthetic pan with a known answer and on the panning tennis footage.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/color/transfer.h"
#include "core/io/image_io.h"
#include "support/test_support.h"
#include "vision/wave_texture.h"
#include "vision/background_motion.h"

namespace tl::vision {
namespace {

using Texture = tl::test::WaveTexture;  // tests/vision/wave_texture.h

constexpr int kW = 400, kH = 260;

cv::Point2d apply(const cv::Matx33d& h, cv::Point2d p) {
    const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
    return {q[0] / q[2], q[1] / q[2]};
}

// Largest distance between where two homographies send the frame's corners and centre.
double maxCornerError(const cv::Matx33d& a, const cv::Matx33d& b) {
    double worst = 0;
    for (cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(kW - 1, 0), cv::Point2d(0, kH - 1),
                          cv::Point2d(kW - 1, kH - 1), cv::Point2d(kW / 2.0, kH / 2.0)}) {
        const cv::Point2d d = apply(a, p) - apply(b, p);
        worst = std::max(worst, std::hypot(d.x, d.y));
    }
    return worst;
}

// A camera pan (translation, a little rotation and zoom) of a background, with an object (a
// textured rectangle) moving its own way. Frame B's pixel x shows the background at H⁻¹ x.
struct PanScene {
    cv::Matx33d truth;
    Image a, b, maskA, maskB;
    PanScene(cv::Rect objectA, cv::Point2f objectMotion) {
        const double angle = 0.6 * CV_PI / 180.0, scale = 1.004;
        const double c = scale * std::cos(angle), s = scale * std::sin(angle);
        const cv::Point2d centre(kW / 2.0, kH / 2.0), shift(11.6, -5.3);
        // x_B = R (x_A − centre) + centre + shift
        truth = cv::Matx33d(c, -s, centre.x - c * centre.x + s * centre.y + shift.x,  //
                            s, c, centre.y - s * centre.x - c * centre.y + shift.y,   //
                            0, 0, 1);
        const cv::Matx33d inv = truth.inv();
        const Texture bg(7), fg(8);
        const cv::Rect objectB(objectA.x + int(objectMotion.x), objectA.y + int(objectMotion.y), objectA.width,
                               objectA.height);
        auto frame = [&](bool second, Image& img, Image& mask) {
            img = Image(kW, kH, 3, PixelType::Float);
            mask = Image(kW, kH, 1, PixelType::U8);
            const cv::Rect obj = second ? objectB : objectA;
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x) {
                    float v;
                    if (obj.contains({x, y})) {
                        v = 0.3f + 0.6f * fg(float(x - obj.x), float(y - obj.y));
                        mask.at<std::uint8_t>(x, y) = 255;
                    } else {
                        const cv::Point2d p = second ? apply(inv, cv::Point2d(x, y)) : cv::Point2d(x, y);
                        v = bg(float(p.x), float(p.y));
                    }
                    for (int k = 0; k < 3; ++k) img.at<float>(x, y, k) = v * (1.0f - 0.1f * float(k));
                }
        };
        frame(false, a, maskA);
        frame(true, b, maskB);
    }
};

TEST(BackgroundMotion, AKnownPanIsRecoveredWithinOnePixel) {
    PanScene scene({150, 80, 90, 90}, {-14, 9});
    SilentProgress progress;
    auto m = estimateBackgroundMotion(scene.a, scene.b, scene.maskA, scene.maskB, BackgroundMotionParams{}, progress);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const double err = maxCornerError(m->homography, scene.truth);
    std::printf("pan (11.6, -5.3) px, 0.6 deg, zoom 1.004: corner error %.3f px, %d inliers of %d, rms %.3f px, %s\n",
                err, m->inliers, m->matches, m->rmsResidualPx, m->refined ? "refined" : "not refined");
    EXPECT_LT(err, 1.0);
    EXPECT_TRUE(m->refined);
    EXPECT_LT(m->rmsResidualPx, 0.5);
}

TEST(BackgroundMotion, TheMasksKeepADominantObjectsMotionOut) {
    // The object covers half the frame, more contrasted than the background, and moves
    // (−20, 12): without its mask it wins RANSAC. At least 28 px of background show on each side.
    PanScene scene({50, 35, 290, 185}, {-20, 12});
    SilentProgress progress;
    auto masked = estimateBackgroundMotion(scene.a, scene.b, scene.maskA, scene.maskB, {}, progress);
    auto unmasked = estimateBackgroundMotion(scene.a, scene.b, ConstImageView(), ConstImageView(), {}, progress);
    ASSERT_TRUE(masked.ok()) << masked.error().message;
    ASSERT_TRUE(unmasked.ok()) << unmasked.error().message;
    const double withMask = maxCornerError(masked->homography, scene.truth);
    const double without = maxCornerError(unmasked->homography, scene.truth);
    std::printf("dominant object: corner error with masks %.3f px (%d inliers of %d, %s), without %.1f px\n", withMask,
                masked->inliers, masked->matches, masked->refined ? "refined" : "not refined", without);
    EXPECT_LT(withMask, 1.0);
    EXPECT_GT(without, 5.0);
}

TEST(BackgroundMotion, AligningAMovesItsBackgroundOntoB) {
    PanScene scene({150, 80, 90, 90}, {-14, 9});
    SilentProgress progress;
    auto m = estimateBackgroundMotion(scene.a, scene.b, scene.maskA, scene.maskB, {}, progress);
    ASSERT_TRUE(m.ok());
    Image coverage;
    Image aligned = alignByHomography(scene.a, m->homography, kW, kH, &coverage);
    // Compare on B's background that A saw: covered, off both objects (A's moved by H too).
    Image movedMask = alignByHomography(convert(scene.maskA, PixelType::Float), m->homography, kW, kH);
    double seAligned = 0, seRaw = 0;
    int n = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            if (!coverage.at<std::uint8_t>(x, y) || scene.maskB.at<std::uint8_t>(x, y) || movedMask.at<float>(x, y) > 0.0f ||
                scene.maskA.at<std::uint8_t>(x, y))
                continue;
            for (int c = 0; c < 3; ++c) {
                const double d1 = aligned.at<float>(x, y, c) - scene.b.at<float>(x, y, c);
                const double d0 = scene.a.at<float>(x, y, c) - scene.b.at<float>(x, y, c);
                seAligned += d1 * d1;
                seRaw += d0 * d0;
            }
            ++n;
        }
    ASSERT_GT(n, kW * kH / 2);
    const double dbAligned = 10 * std::log10(3.0 * n / seAligned), dbRaw = 10 * std::log10(3.0 * n / seRaw);
    std::printf("background PSNR against B: aligned %.1f dB, not aligned %.1f dB\n", dbAligned, dbRaw);
    EXPECT_GT(dbAligned, 35.0);
    EXPECT_LT(dbRaw, 20.0);
    // Coverage: the pan moves A's left/top edges into view, so some of B is not covered.
    EXPECT_EQ(coverage.at<std::uint8_t>(kW / 2, kH / 2), 255);
    EXPECT_EQ(coverage.at<std::uint8_t>(2, kH - 3), 0);
}

TEST(BackgroundMotion, AFlatFrameIsAnErrorNotAGuess) {
    Image flat(kW, kH, 3, PixelType::Float);
    SilentProgress progress;
    auto m = estimateBackgroundMotion(flat, flat, ConstImageView(), ConstImageView(), {}, progress);
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("agree on one motion"), std::string::npos) << m.error().message;
}

TEST(BackgroundMotion, RefusesMasksOfAnotherSize) {
    PanScene scene({150, 80, 90, 90}, {-14, 9});
    Image small(10, 10, 1, PixelType::U8);
    SilentProgress progress;
    auto m = estimateBackgroundMotion(scene.a, scene.b, small, ConstImageView(), {}, progress);
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.error().message.find("maskA"), std::string::npos) << m.error().message;
    progress.cancel();
    auto c = estimateBackgroundMotion(scene.a, scene.b, scene.maskA, scene.maskB, {}, progress);
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(c.error().kind, ErrorKind::Cancelled);
}

TEST(BackgroundMotion, ParamsRoundTripThroughJson) {
    BackgroundMotionParams p;
    p.maskMarginPx = 12;
    p.ratio = 0.7f;
    BackgroundMotionParams q;
    ASSERT_TRUE(readFields(writeFields(p), q, {"shot.json", ""}).ok());
    EXPECT_EQ(p, q);
    nlohmann::json bad = writeFields(p);
    bad["min_inliers"] = 2;
    EXPECT_FALSE(readFields(bad, q, {"shot.json", ""}).ok());
}

// ---- real footage ----

TEST(BackgroundMotionTennis, TheHomographyIgnoringThePlayerAlignsTheBackground) {
    SKIP_WITHOUT_SHARED_DATA();
    const auto dir = test::sharedDataDir() / "tennis";
    auto fa = readImage((dir / "frames/00010.jpg").string()), fb = readImage((dir / "frames/00011.jpg").string());
    auto ma = readImage((dir / "masks/00010.png").string()), mb = readImage((dir / "masks/00011.png").string());
    ASSERT_TRUE(fa.ok() && fb.ok() && ma.ok() && mb.ok());
    Image a = toLinearFloat(*fa, ColorSpace::srgb()), b = toLinearFloat(*fb, ColorSpace::srgb());
    SilentProgress progress;
    auto m = estimateBackgroundMotion(a, b, *ma, *mb, {}, progress);
    ASSERT_TRUE(m.ok()) << m.error().message;
    const int w = a.width(), h = a.height();
    Image coverage;
    Image aligned = alignByHomography(a, m->homography, w, h, &coverage);
    // Background of B that A saw: covered, off both frames' masks (A's carried by H), 8 px in.
    Image movedMask = alignByHomography(convert(*ma, PixelType::Float), m->homography, w, h);
    // PSNR on sRGB-encoded values (what a viewer judges), over the background.
    double seAligned = 0, seRaw = 0;
    long n = 0;
    for (int y = 8; y < h - 8; ++y)
        for (int x = 8; x < w - 8; ++x) {
            if (!coverage.at<std::uint8_t>(x, y) || mb->at<std::uint8_t>(x, y) || ma->at<std::uint8_t>(x, y) ||
                movedMask.at<float>(x, y) > 0.0f)
                continue;
            for (int c = 0; c < 3; ++c) {
                const double vb = linearToSrgb(b.at<float>(x, y, c));
                const double d1 = linearToSrgb(aligned.at<float>(x, y, c)) - vb;
                const double d0 = linearToSrgb(a.at<float>(x, y, c)) - vb;
                seAligned += d1 * d1;
                seRaw += d0 * d0;
            }
            ++n;
        }
    ASSERT_GT(n, long(w) * h / 2);
    const double dbAligned = 10 * std::log10(3.0 * n / seAligned), dbRaw = 10 * std::log10(3.0 * n / seRaw);
    const cv::Point2d centre = apply(m->homography, {w / 2.0, h / 2.0}) - cv::Point2d(w / 2.0, h / 2.0);
    std::printf("tennis 10->11: background moves (%.2f, %.2f) px at the centre; %d inliers of %d, rms %.3f px; "
                "background PSNR aligned %.1f dB, not aligned %.1f dB\n",
                centre.x, centre.y, m->inliers, m->matches, m->rmsResidualPx, dbAligned, dbRaw);
    EXPECT_TRUE(m->refined);
    EXPECT_LT(m->rmsResidualPx, 0.5);
    EXPECT_GT(dbAligned, dbRaw + 8.0);
    EXPECT_GT(dbAligned, 28.0);
}

}  // namespace
}  // namespace tl::vision
