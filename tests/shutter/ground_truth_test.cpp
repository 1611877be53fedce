// Shutter renders against exact truth (issue 19): a clip whose every frame is computed
// analytically (gratings, a disc and a bar moving at different speeds and directions), rendered
// through documents with their default settings, and the same shutters computed directly, pixel
// by pixel, from the clip's frames. Scores are PSNR in sRGB (linear outputs converted, clamped to
// 0…1, peak 1), as the issue scores them.
//
//  - the rolling shutter of the `rolling-shutter` set-up: row y of output frame t reads the clip at
//    t + d(y), d(y) = Τ·y/(h − 1), between frames linearly (the unit-interval convention of
//    docs/shutter.md: a delta displaced to a fraction f of a frame weighs frames ⌊d⌋ and ⌊d⌋ + 1
//    by 1 − f and f);
//  - a box over 8 frames (the mean of frames t … t + 7);
//  - a split screen with radius 0: a lasso over the left half with a box over 8 frames, the rest
//    the default (a delta at the middle of the window).
//
// TL_SHUTTER_TRUTH_SIZE=WxH runs the rolling shutter at another size (the docs' full-size numbers).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "core/color/transfer.h"
#include "shutter/presets.h"
#include "shutter_test_support.h"

namespace tl::shutter {
namespace {

using namespace tl::shutter::test;

constexpr double kPi = 3.14159265358979323846;

/// Frame f of the analytic scene, linear RGB in 0.02…0.95: two gratings drifting right and up at
/// 1.7 and 0.6 px a frame, a disc crossing at 2.9 px a frame (anti-aliased by its exact distance)
/// and a bar falling at 1.3 px a frame.
Image sceneFrame(int w, int h, int f) {
    Image img(w, h, 3, PixelType::Float);
    const double t = f;
    const double dx = 0.1 * w + 2.9 * t, dy = 0.45 * h, r = 0.12 * h;
    const double by = 0.1 * h + 1.3 * t;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const double g1 = 0.5 + 0.5 * std::sin(2 * kPi * (px - 1.7 * t) / 19.0 + 0.35 * py / 5.0);
            const double g2 = 0.5 + 0.5 * std::cos(2 * kPi * (py + 0.6 * t) / 13.0);
            double c[3] = {0.08 + 0.55 * g1, 0.1 + 0.3 * g1 * g2, 0.12 + 0.5 * g2};
            const double a = std::clamp(r + 0.5 - std::hypot(px - dx, py - dy), 0.0, 1.0);
            const double b = std::clamp(3.5 - std::abs(px - 0.7 * w), 0.0, 1.0) * std::clamp(0.08 * h + 0.5 - std::abs(py - by), 0.0, 1.0);
            const double disc[3] = {0.95, 0.8, 0.2}, bar[3] = {0.15, 0.9, 0.95};
            for (int k = 0; k < 3; ++k) {
                double v = a * disc[k] + (1 - a) * c[k];
                v = b * bar[k] + (1 - b) * v;
                img.at<float>(x, y, k) = static_cast<float>(std::clamp(v, 0.02, 0.95));
            }
        }
    return img;
}

/// The clip as the render reads it: the frames as half (the EXR sequence), back in float.
struct Clip {
    int w, h;
    std::vector<Image> frames;
    std::string pattern;
    Clip(const tl::test::ScratchDir& dir, int w_, int h_, int count) : w(w_), h(h_) {
        for (int f = 0; f < count; ++f) {
            Image half = convert(sceneFrame(w, h, f).view(), PixelType::Half);
            EXPECT_TRUE(writeImage(dir.file("scene." + std::to_string(1001 + f) + ".exr"), half).ok());
            frames.push_back(convert(half.view(), PixelType::Float));
        }
        pattern = "scene.####.exr";
    }
};

/// PSNR in sRGB over the whole frame (linear values clamped to 0…1 first), peak 1.
double srgbPsnr(const Image& a, const Image& b) {
    double se = 0;
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = linearToSrgb(std::clamp(a.at<float>(x, y, c), 0.f, 1.f)) -
                                 linearToSrgb(std::clamp(b.at<float>(x, y, c), 0.f, 1.f));
                se += d * d;
                ++n;
            }
    const double mse = se / double(std::max<std::size_t>(n, 1));
    return mse <= 0 ? 200.0 : 10.0 * std::log10(1.0 / mse);
}

/// The truth of output frame t where pixel (x, y) weighs frame t + τ by weight(x, y, τ)
/// (normalized by their sum, as the document's `normalize`).
Image truthFrame(const Clip& clip, int t, int window, const std::function<double(int, int, int)>& weight) {
    Image out(clip.w, clip.h, 3, PixelType::Float);
    for (int y = 0; y < clip.h; ++y)
        for (int x = 0; x < clip.w; ++x) {
            double acc[3] = {0, 0, 0}, e = 0;
            for (int tau = 0; tau < window; ++tau) {
                const double wt = weight(x, y, tau);
                if (wt == 0) continue;
                e += wt;
                for (int c = 0; c < 3; ++c) acc[c] += wt * clip.frames[std::size_t(t + tau)].at<float>(x, y, c);
            }
            for (int c = 0; c < 3; ++c) out.at<float>(x, y, c) = static_cast<float>(acc[c] / e);
        }
    return out;
}

/// Rolling shutter weights: row y reads t + d, d = (window − 1)·y/(h − 1), linearly between frames.
std::function<double(int, int, int)> rollingWeights(int window, int h) {
    return [=](int, int y, int tau) {
        const double d = double(window - 1) * y / double(h - 1);
        const int k = static_cast<int>(std::floor(d));
        const double f = d - k;
        if (tau == k) return 1.0 - f;
        if (tau == k + 1) return f;
        return 0.0;
    };
}

Image readOut(const std::string& path) {
    auto img = readImage(path);
    EXPECT_TRUE(img) << path;
    return img ? convert(img->view(), PixelType::Float) : Image();
}

std::string outName(const tl::test::ScratchDir& dir, const std::string& stem, int i) {
    char n[32];
    std::snprintf(n, sizeof n, "_%03d.exr", i);
    return dir.file(stem + n);
}

struct Scores {
    double worst = 1e9, mean = 0;
    double seconds = 0;
};

/// The rolling-shutter set-up applied to a clip of w × h with a window of 16, default settings
/// otherwise; output frames 0, 8, 16 scored against the direct rolling shutter.
Scores rollingShutter(int w, int h, const nlohmann::json& extra = nlohmann::json::object()) {
    tl::test::ScratchDir dir;
    const int W = 16;
    Clip clip(dir, w, h, 2 * 8 + W);
    auto setup = presetSetup(*findPreset("rolling-shutter"), w, h, W);
    EXPECT_TRUE(setup) << setup.error().message;
    if (!setup) return {};
    nlohmann::json fields = {{"input", {{"path", clip.pattern}, {"color_space", "linear"}}},
                             {"window", W},
                             {"output", {{"first", 0}, {"step", 8}, {"count", 3}}}};
    fields.update(*setup);
    fields.update(extra);
    auto project = writeProject(dir, fields);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(render(project, dir.file("roll_%03d.exr")));
    Scores s;
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int i = 0; i < 3; ++i) {
        const double db = srgbPsnr(readOut(outName(dir, "roll", i)), truthFrame(clip, 8 * i, W, rollingWeights(W, h)));
        s.worst = std::min(s.worst, db);
        s.mean += db / 3;
    }
    return s;
}

TEST(ShutterGroundTruth, RollingShutterSetUpWithDefaultsIsWithinSixtyDecibels) {
    const Scores s = rollingShutter(160, 90);
    std::printf("rolling shutter 160x90, defaults: worst %.2f dB, mean %.2f dB (render %.2f s)\n", s.worst, s.mean, s.seconds);
    EXPECT_GE(s.worst, 60.0);
    // The text's coarse-to-fine pass alone lags the middle rows (the reason the default converges).
    const Scores pass = rollingShutter(160, 90, {{"diffusion", {{"converged", false}}}});
    std::printf("rolling shutter 160x90, the text's pass alone: worst %.2f dB\n", pass.worst);
    EXPECT_LT(pass.worst, 45.0);
}

TEST(ShutterGroundTruth, RollingShutterAtTheSizeAsked) {
    const char* size = std::getenv("TL_SHUTTER_TRUTH_SIZE");
    int w = 0, h = 0;
    if (!size || std::sscanf(size, "%dx%d", &w, &h) != 2 || w < 2 || h < 2)
        GTEST_SKIP() << "set TL_SHUTTER_TRUTH_SIZE=WxH (e.g. 480x270) to score another size";
    const Scores s = rollingShutter(w, h);
    std::printf("rolling shutter %dx%d, defaults: worst %.2f dB, mean %.2f dB (render %.2f s)\n", w, h, s.worst, s.mean, s.seconds);
    const Scores pass = rollingShutter(w, h, {{"diffusion", {{"converged", false}}}});
    std::printf("rolling shutter %dx%d, the text's pass alone: worst %.2f dB, mean %.2f dB\n", w, h, pass.worst, pass.mean);
    EXPECT_GE(s.worst, 60.0);
}

TEST(ShutterGroundTruth, BoxOverEightFramesIsTheirMean) {
    tl::test::ScratchDir dir;
    const int w = 96, h = 54, W = 8;
    Clip clip(dir, w, h, 2 * 8 + W);
    auto project = writeProject(dir, {{"input", {{"path", clip.pattern}, {"color_space", "linear"}}},
                                      {"window", W},
                                      {"output", {{"first", 0}, {"step", 8}, {"count", 3}}},
                                      {"default_shutter", {{"preset", "box-8"}}}});
    ASSERT_TRUE(render(project, dir.file("box_%03d.exr")));
    for (int i = 0; i < 3; ++i) {
        const double db = srgbPsnr(readOut(outName(dir, "box", i)), truthFrame(clip, 8 * i, W, [](int, int, int) { return 1.0; }));
        std::printf("box over 8 frames, output %d: %.2f dB\n", i, db);
        EXPECT_GE(db, 80.0) << i;
    }
}

TEST(ShutterGroundTruth, SplitScreenWithRadiusZeroIsExactOnEachSide) {
    tl::test::ScratchDir dir;
    const int w = 96, h = 54, W = 16;
    Clip clip(dir, w, h, 2 * 8 + W);
    const double half = w / 2;
    nlohmann::json left = {{"kind", "lasso"},
                           {"influence_radius", 0},
                           {"keys", {{{"t", 0}, {"points", {{-2.0, -2.0}, {half, -2.0}, {half, h + 2.0}, {-2.0, h + 2.0}}}}}}};
    auto project = writeProject(dir, {{"input", {{"path", clip.pattern}, {"color_space", "linear"}}},
                                      {"window", W},
                                      {"output", {{"first", 0}, {"step", 8}, {"count", 3}}},
                                      {"default_shutter", {{"preset", "delta-middle"}}},
                                      {"shutters", {{{"preset", "box-8"}, {"annotations", {left}}}}}});
    ASSERT_TRUE(render(project, dir.file("split_%03d.exr")));
    auto weights = [&](int x, int, int tau) {
        if (x < w / 2) return tau < 8 ? 1.0 : 0.0;
        return tau == (W - 1) / 2 ? 1.0 : 0.0;
    };
    for (int i = 0; i < 3; ++i) {
        const double db = srgbPsnr(readOut(outName(dir, "split", i)), truthFrame(clip, 8 * i, W, weights));
        std::printf("split screen, radius 0, output %d: %.2f dB\n", i, db);
        EXPECT_GE(db, 80.0) << i;
    }
}

}  // namespace
}  // namespace tl::shutter
