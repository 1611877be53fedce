// Frame interpolation from bidirectional flow: synthetic motion whose in-between frames are
// known exactly, occlusions, edge cases.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/parallel.h"
#include "support/test_support.h"
#include "vision/wave_texture.h"
#include "vision/flow.h"
#include "vision/interpolate.h"

namespace tl::vision {
namespace {

using Texture = tl::test::WaveTexture;  // tests/vision/wave_texture.h

constexpr int kW = 320, kH = 240;

// RGB frame of three textures shifted by (dx, dy): pixel x shows the texture at x − d.
Image translated(float dx, float dy, std::uint32_t seed = 10) {
    const Texture r(seed), g(seed + 1), b(seed + 2);
    Image img(kW, kH, 3, PixelType::Float);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const float sx = float(x) - dx, sy = float(y) - dy;
            img.at<float>(x, y, 0) = r(sx, sy);
            img.at<float>(x, y, 1) = g(sx, sy);
            img.at<float>(x, y, 2) = b(sx, sy);
        }
    return img;
}

// A textured square (side 72) at x0 + shift over a static textured background.
Image squareOver(float shift) {
    const Texture bg(20), fg(30);
    Image img(kW, kH, 3, PixelType::Float);
    const float x0 = 110.0f, y0 = 80.0f, side = 72.0f;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const bool in = float(x) >= x0 + shift && float(x) < x0 + shift + side && y >= y0 && y < y0 + side;
            const float v = in ? fg(float(x) - shift, float(y)) : bg(float(x), float(y));
            for (int c = 0; c < 3; ++c) img.at<float>(x, y, c) = v * (c == 0 ? 1.0f : c == 1 ? 0.9f : 0.8f);
        }
    return img;
}

double innerPsnr(const Image& a, const Image& b, int margin) {
    return test::psnr(a.view().crop(margin, margin, a.width() - 2 * margin, a.height() - 2 * margin),
                      b.view().crop(margin, margin, b.width() - 2 * margin, b.height() - 2 * margin));
}

FlowPair flowOf(const Image& a, const Image& b) {
    SilentProgress progress;
    auto pair = computeFlowPair(a, b, DisFlowParams{}, progress);
    EXPECT_TRUE(pair.ok()) << (pair.ok() ? "" : pair.error().message);
    return std::move(pair).value();
}

TEST(FrameInterpolation, TranslatingTextureMiddleFrameIsAbove35dB) {
    const float dx = 6.4f, dy = -3.2f;
    Image a = translated(0, 0), b = translated(dx, dy), truth = translated(dx / 2, dy / 2);
    FlowPair flow = flowOf(a, b);
    auto mid = interpolateFrame(a, b, flow, 0.5f);
    ASSERT_TRUE(mid.ok()) << mid.error().message;
    const double db = innerPsnr(*mid, truth, 8);
    const double crossFade = [&] {
        Image blend(kW, kH, 3, PixelType::Float);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW * 3; ++x) blend.row<float>(y)[x] = 0.5f * (a.row<float>(y)[x] + b.row<float>(y)[x]);
        return innerPsnr(blend, truth, 8);
    }();
    std::printf("t = 0.5 of a (6.4, -3.2) px translation: %.1f dB (a plain cross-fade of A and B: %.1f dB)\n", db,
                crossFade);
    EXPECT_GE(db, 35.0);
}

TEST(FrameInterpolation, KFramesSitAtEvenTimes) {
    const float dx = -5.0f, dy = 4.0f;
    Image a = translated(0, 0, 40), b = translated(dx, dy, 40);
    FlowPair flow = flowOf(a, b);
    SilentProgress progress;
    auto frames = interpolateFrames(a, b, flow, 3, InterpolateParams{}, progress);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    ASSERT_EQ(frames->size(), 3u);
    for (int i = 0; i < 3; ++i) {
        const float t = float(i + 1) / 4.0f;
        const double db = innerPsnr((*frames)[i], translated(t * dx, t * dy, 40), 8);
        // Against the wrong time the same frame is far worse: the frames are in order.
        const double wrong = innerPsnr((*frames)[i], translated((1.0f - t) * dx, (1.0f - t) * dy, 40), 8);
        std::printf("t = %.2f: %.1f dB (against t = %.2f: %.1f dB)\n", t, db, 1.0f - t, wrong);
        EXPECT_GE(db, 35.0);
        if (i != 1) {
            EXPECT_LT(wrong, db - 10.0);
        }
    }
    auto none = interpolateFrames(a, b, flow, 0, InterpolateParams{}, progress);
    ASSERT_TRUE(none.ok());
    EXPECT_TRUE(none->empty());
}

TEST(FrameInterpolation, EndpointsReproduceTheFrames) {
    Image a = translated(0, 0, 50), b = translated(3.5f, 1.5f, 50);
    FlowPair flow = flowOf(a, b);
    auto at0 = interpolateFrame(a, b, flow, 0.0f);
    auto at1 = interpolateFrame(a, b, flow, 1.0f);
    ASSERT_TRUE(at0.ok() && at1.ok());
    EXPECT_IMAGES_NEAR(*at0, a, 1e-5f);
    EXPECT_GE(innerPsnr(*at1, b, 8), 40.0);
}

TEST(FrameInterpolation, OcclusionAwareBlendingKeepsTheSquareWholeWhereACrossFadeGhosts) {
    const float shift = 12.0f;
    Image a = squareOver(0), b = squareOver(shift), truth = squareOver(shift / 2);
    FlowPair flow = flowOf(a, b);
    InterpolateParams plain;
    plain.occlusionAware = false;
    auto aware = interpolateFrame(a, b, flow, 0.5f);
    auto fade = interpolateFrame(a, b, flow, 0.5f, plain);
    ASSERT_TRUE(aware.ok() && fade.ok());
    // At t = 0.5 the square spans x 116–188: background it uncovers (x 110–116, seen only in B)
    // and background it has not yet covered (x 188–194, seen only in A), rows inside the square.
    auto bands = [](const Image& img) {
        Image out(12, 64, 3, PixelType::Float);
        copyPixels(img.view().crop(110, 84, 6, 64), out.view().crop(0, 0, 6, 64));
        copyPixels(img.view().crop(188, 84, 6, 64), out.view().crop(6, 0, 6, 64));
        return out;
    };
    auto around = [](const Image& img) { return img.view().crop(90, 64, 120, 104); };
    const double bandAware = test::psnr(bands(*aware), bands(truth)), bandFade = test::psnr(bands(*fade), bands(truth));
    const double aroundAware = test::psnr(around(*aware), around(truth)), aroundFade = test::psnr(around(*fade), around(truth));
    std::printf("moving square, t = 0.5: occlusion bands occlusion-aware %.1f dB, cross-fade %.1f dB; "
                "120x104 around the square %.1f / %.1f dB\n",
                bandAware, bandFade, aroundAware, aroundFade);
    // Measured: bands 20.7 vs 19.0 dB, around 31.1 vs 30.1 dB. What is left is DIS's motion
    // boundary, a few px off even after refinement, not the blending.
    EXPECT_GT(bandAware, bandFade + 1.0);
    EXPECT_GT(aroundAware, aroundFade + 0.5);
    EXPECT_GE(aroundAware, 30.0);
}

TEST(FrameInterpolation, TheResultDoesNotDependOnTheThreadCount) {
    Image a = squareOver(0), b = squareOver(9);
    FlowPair flow = flowOf(a, b);
    const int before = threadCount();
    setThreadCount(1);
    auto one = interpolateFrame(a, b, flow, 0.4f);
    setThreadCount(2);
    auto two = interpolateFrame(a, b, flow, 0.4f);
    setThreadCount(before);
    ASSERT_TRUE(one.ok() && two.ok());
    EXPECT_TRUE(identical(*one, *two));
}

TEST(FrameInterpolation, IntermediateFlowOfATranslationIsTheTranslation) {
    Image a = translated(0, 0, 60), b = translated(4.0f, -2.5f, 60);
    FlowPair flow = flowOf(a, b);
    auto ut = intermediateFlow(a, b, flow, 0.3f);
    ASSERT_TRUE(ut.ok());
    double sum = 0;
    int n = 0;
    for (int y = 16; y < kH - 16; ++y)
        for (int x = 16; x < kW - 16; ++x, ++n)
            sum += std::hypot(ut->at<float>(x, y, 0) - 4.0f, ut->at<float>(x, y, 1) + 2.5f);
    EXPECT_LT(sum / n, 0.1);
}

TEST(FrameInterpolation, HalfFramesAreAccepted) {
    Image a = translated(0, 0, 70), b = translated(2.0f, 2.0f, 70);
    FlowPair flow = flowOf(a, b);
    auto fromFloat = interpolateFrame(a, b, flow, 0.5f);
    auto fromHalf = interpolateFrame(convert(a, PixelType::Half), convert(b, PixelType::Half), flow, 0.5f);
    ASSERT_TRUE(fromFloat.ok() && fromHalf.ok());
    EXPECT_IMAGES_NEAR(*fromFloat, *fromHalf, 2e-3f);  // half's step at 0.85 is 4.9e-4
}

TEST(FrameInterpolation, RefusesBadTimesAndForeignFlow) {
    Image a = translated(0, 0), b = translated(1, 0);
    FlowPair flow = flowOf(a, b);
    auto t = interpolateFrame(a, b, flow, 1.5f);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("t is 1.5"), std::string::npos) << t.error().message;
    Image small(64, 64, 3, PixelType::Float);
    auto foreign = interpolateFrame(small, small, flow, 0.5f);
    ASSERT_FALSE(foreign.ok());
    EXPECT_NE(foreign.error().message.find("64x64"), std::string::npos) << foreign.error().message;
    SilentProgress progress;
    EXPECT_FALSE(interpolateFrames(a, b, flow, -1, {}, progress).ok());
    progress.cancel();
    auto cancelled = interpolateFrames(a, b, flow, 2, {}, progress);
    ASSERT_FALSE(cancelled.ok());
    EXPECT_EQ(cancelled.error().kind, ErrorKind::Cancelled);
}

TEST(FrameInterpolation, ParamsRoundTripThroughJson) {
    InterpolateParams p;
    p.consistencySigmaPx = 2.5f;
    p.cubic = false;
    InterpolateParams q;
    ASSERT_TRUE(readFields(writeFields(p), q, {"shot.json", ""}).ok());
    EXPECT_EQ(p, q);
    nlohmann::json bad = writeFields(p);
    bad["consistency_sigma_px"] = 0;
    EXPECT_FALSE(readFields(bad, q, {"shot.json", ""}).ok());
}

}  // namespace
}  // namespace tl::vision
