// Exemplar inpainting against the truth: a disc cut out of a brick wall and filled again.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/color/transfer.h"
#include "core/io/image_io.h"
#include "core/parallel.h"
#include "support/brick_texture.h"
#include "vision/patch_inpaint.h"

namespace tl::vision {
namespace {

struct Wall {
    Image truth, hole, source;
};

/// A brick wall with a disc of radius `r` at (cx, cy) as the hole; every other pixel a source.
Wall wallWithHole(int w, int h, float cx, float cy, float r) {
    Wall s{Image(w, h, 3, PixelType::Float), Image(w, h, 1, PixelType::U8), Image(w, h, 1, PixelType::U8)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            test::brickColour(x + 0.5f, y + 0.5f, &s.truth.at<float>(x, y, 0));
            const bool in = std::hypot(x + 0.5f - cx, y + 0.5f - cy) < r;
            s.hole.at<std::uint8_t>(x, y) = in ? 255 : 0;
            s.source.at<std::uint8_t>(x, y) = in ? 0 : 255;
        }
    return s;
}

double holePsnr(const Image& a, const Image& b, const Image& hole) {
    double se = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            if (hole.at<std::uint8_t>(x, y) < 128) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.at<float>(x, y, c)) - b.at<float>(x, y, c);
                se += d * d;
            }
            n += 3;
        }
    return 10.0 * std::log10(1.0 / std::max(se / std::max(n, 1L), 1e-12));
}

TEST(PatchInpaint, ADiscCutFromABrickWallIsFilledWithBricks) {
    const Wall s = wallWithHole(240, 160, 90, 80, 30);
    Image filled = s.truth.clone();
    // The hole starts black: nothing of the truth is left in it.
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 240; ++x) {
            if (s.hole.at<std::uint8_t>(x, y)) filled.at<float>(x, y, 0) = filled.at<float>(x, y, 1) = filled.at<float>(x, y, 2) = 0;
        }
    SilentProgress quiet;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(patchInpaint(filled.view(), s.hole.view(), s.source.view(), {}, quiet).ok());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double psnr = holePsnr(filled, s.truth, s.hole);
    std::printf("patch fill of a 60-px disc in bricks: %.2f dB in the hole, %.0f ms\n", psnr, ms);
    {  // for the eye: truth | filled, sRGB
        Image both(480, 160, 3, PixelType::Float);
        for (int y = 0; y < 160; ++y)
            for (int x = 0; x < 240; ++x)
                for (int c = 0; c < 3; ++c) {
                    both.at<float>(x, y, c) = s.truth.at<float>(x, y, c);
                    both.at<float>(240 + x, y, c) = filled.at<float>(x, y, c);
                }
        encodeInPlace(both.view(), ColorSpace::srgb());
        (void)writeImage(std::string(TL_BINARY_DIR) + "/patch_inpaint_bricks.png", convert(both.view(), PixelType::U8));
    }
    EXPECT_GT(psnr, 24.0);
    // Outside the hole nothing changed.
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 240; ++x) {
            if (!s.hole.at<std::uint8_t>(x, y)) {
                ASSERT_EQ(filled.at<float>(x, y, 1), s.truth.at<float>(x, y, 1));
            }
        }
}

TEST(PatchInpaint, TheFillIsTheSameWhateverTheThreadCount) {
    const Wall s = wallWithHole(200, 120, 100, 60, 24);
    SilentProgress quiet;
    Image one = s.truth.clone(), many = s.truth.clone();
    const int threads = threadCount();
    setThreadCount(1);
    ASSERT_TRUE(patchInpaint(one.view(), s.hole.view(), s.source.view(), {}, quiet).ok());
    setThreadCount(4);
    ASSERT_TRUE(patchInpaint(many.view(), s.hole.view(), s.source.view(), {}, quiet).ok());
    setThreadCount(threads);
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 200; ++x)
            for (int c = 0; c < 3; ++c) ASSERT_EQ(one.at<float>(x, y, c), many.at<float>(x, y, c)) << x << "," << y;
}

TEST(PatchInpaint, NoSourcePatchIsAClearError) {
    Wall s = wallWithHole(40, 40, 20, 20, 8);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) s.source.at<std::uint8_t>(x, y) = (x + y) % 5 == 0 ? 255 : 0;  // no whole 7×7 patch
    SilentProgress quiet;
    Status st = patchInpaint(s.truth.view(), s.hole.view(), s.source.view(), {}, quiet);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("patch"), std::string::npos) << st.error().message;
}

}  // namespace
}  // namespace tl::vision
