// DIS optical flow: the grey frames it sees, accuracy on synthetic motion with known flow, the
// forward–backward check, parameters, the flow cache, and the real tennis footage.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/cache/frame_cache.h"
#include "core/color/transfer.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "support/test_support.h"
#include "vision/wave_texture.h"
#include "vision/flow.h"
#include "vision/flow_cache.h"

namespace tl::vision {
namespace {

using Texture = tl::test::WaveTexture;  // tests/vision/wave_texture.h

// A 1-channel float frame whose pixel (x, y) shows tex at source(x, y).
template <class Source>
Image render(const Texture& tex, int w, int h, Source source) {
    Image img(w, h, 1, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const cv::Point2f s = source(float(x), float(y));
            img.at<float>(x, y) = tex(s.x, s.y);
        }
    return img;
}

// Mean endpoint error (px) against true flow, over pixels at least `border` px inside.
template <class Truth>
double meanEndpointError(const Image& flow, int border, Truth truth) {
    double sum = 0.0;
    std::size_t n = 0;
    for (int y = border; y < flow.height() - border; ++y)
        for (int x = border; x < flow.width() - border; ++x) {
            const cv::Point2f t = truth(float(x), float(y));
            sum += std::hypot(flow.at<float>(x, y, 0) - t.x, flow.at<float>(x, y, 1) - t.y);
            ++n;
        }
    return sum / double(n);
}

constexpr int kW = 320, kH = 240;

TEST(FlowGrey, IsTheRoundedSrgbEncodingOfLinearLuma) {
    Image ramp(4096, 1, 1, PixelType::Float);
    for (int x = 0; x < 4096; ++x) ramp.at<float>(x, 0) = float(x) / 4095.0f;
    auto grey = flowGrey(ramp);
    ASSERT_TRUE(grey.ok());
    int mismatches = 0;
    for (int x = 0; x < 4096; ++x) {
        const float enc = 255.0f * linearToSrgb(float(x) / 4095.0f);
        if (std::abs(enc - std::floor(enc) - 0.5f) < 1e-3f) continue;  // a tie: either code is right
        mismatches += grey->at<std::uint8_t>(x, 0) != std::lround(enc);
    }
    EXPECT_EQ(mismatches, 0);

    Image rgb(3, 1, 3, PixelType::Float);
    rgb.at<float>(0, 0, 0) = 1.0f;  // pure red: Y = 0.2126
    rgb.at<float>(1, 0, 1) = 1.0f;  // pure green: Y = 0.7152
    for (int c = 0; c < 3; ++c) rgb.at<float>(2, 0, c) = 4.0f;  // above white clamps
    auto g3 = flowGrey(rgb);
    ASSERT_TRUE(g3.ok());
    EXPECT_EQ(g3->at<std::uint8_t>(0, 0), std::lround(255.0f * linearToSrgb(0.2126f)));
    EXPECT_EQ(g3->at<std::uint8_t>(1, 0), std::lround(255.0f * linearToSrgb(0.7152f)));
    EXPECT_EQ(g3->at<std::uint8_t>(2, 0), 255);
}

TEST(FlowGrey, RefusesEncodedEightBitColour) {
    Image rgb8(8, 8, 3, PixelType::U8);
    auto g = flowGrey(rgb8);
    ASSERT_FALSE(g.ok());
    EXPECT_NE(g.error().message.find("flowGrey"), std::string::npos);
}

TEST(DisFlow, TranslatingTextureWithinAQuarterPixel) {
    const Texture tex(1);
    const cv::Point2f d(3.4f, -2.1f);
    Image a = render(tex, kW, kH, [](float x, float y) { return cv::Point2f(x, y); });
    Image b = render(tex, kW, kH, [&](float x, float y) { return cv::Point2f(x - d.x, y - d.y); });
    auto flow = computeFlow(a, b);
    ASSERT_TRUE(flow.ok()) << flow.error().message;
    const double epe = meanEndpointError(*flow, 16, [&](float, float) { return d; });
    RecordProperty("mean_epe_px", std::to_string(epe));
    std::printf("translation (3.4, -2.1) px: mean endpoint error %.3f px\n", epe);
    EXPECT_LT(epe, 0.25);
}

TEST(DisFlow, RotatingTextureWithinAQuarterPixel) {
    const Texture tex(2);
    const float angle = 3.0f * 3.14159265f / 180.0f, c = std::cos(angle), s = std::sin(angle);
    const cv::Point2f centre(kW / 2.0f, kH / 2.0f);
    // B shows A rotated by +3° about the centre: A's p moves to R (p − c) + c.
    auto rotate = [&](float x, float y, float sgn) {
        const float dx = x - centre.x, dy = y - centre.y;
        return cv::Point2f(centre.x + c * dx - sgn * s * dy, centre.y + sgn * s * dx + c * dy);
    };
    Image a = render(tex, kW, kH, [](float x, float y) { return cv::Point2f(x, y); });
    Image b = render(tex, kW, kH, [&](float x, float y) { return rotate(x, y, -1.0f); });
    auto flow = computeFlow(a, b);
    ASSERT_TRUE(flow.ok()) << flow.error().message;
    const double epe = meanEndpointError(*flow, 16, [&](float x, float y) {
        const cv::Point2f q = rotate(x, y, 1.0f);
        return cv::Point2f(q.x - x, q.y - y);
    });
    std::printf("rotation 3 deg (up to 10 px): mean endpoint error %.3f px\n", epe);
    EXPECT_LT(epe, 0.25);
}

TEST(DisFlow, PresetsTradeAccuracyForSpeedAndOverridesApply) {
    const Texture tex(3);
    const cv::Point2f d(5.3f, 1.7f);
    Image a = render(tex, kW, kH, [](float x, float y) { return cv::Point2f(x, y); });
    Image b = render(tex, kW, kH, [&](float x, float y) { return cv::Point2f(x - d.x, y - d.y); });
    DisFlowParams ultra;
    ultra.preset = DisPreset::UltraFast;
    auto fu = computeFlow(a, b, ultra);
    auto fm = computeFlow(a, b, DisFlowParams{});
    DisFlowParams fine;
    fine.finestScale = 0;  // medium, but computed at full size
    auto ff = computeFlow(a, b, fine);
    ASSERT_TRUE(fu.ok() && fm.ok() && ff.ok());
    auto truth = [&](float, float) { return d; };
    const double eu = meanEndpointError(*fu, 16, truth), em = meanEndpointError(*fm, 16, truth),
                 ef = meanEndpointError(*ff, 16, truth);
    std::printf("mean endpoint error: ultrafast %.3f, medium %.3f, medium at finest scale 0 %.3f px\n", eu, em, ef);
    EXPECT_LT(eu, 1.0);
    EXPECT_LT(em, eu);
    EXPECT_FALSE(identical(fm->view(), ff->view()));  // the override reached DIS
    EXPECT_LT(ef, 0.25);
}

TEST(DisFlow, RefusesFramesOfDifferentSizes) {
    Image a(64, 64, 1, PixelType::Float), b(64, 48, 1, PixelType::Float);
    auto f = computeFlow(a, b);
    ASSERT_FALSE(f.ok());
    EXPECT_NE(f.error().message.find("64x48"), std::string::npos) << f.error().message;
    Image tiny(12, 12, 1, PixelType::Float);
    EXPECT_FALSE(computeFlow(tiny, tiny).ok());
}

TEST(DisFlow, ParamsRoundTripThroughJsonAndAreValidated) {
    DisFlowParams p;
    p.preset = DisPreset::Fast;
    p.patchSize = 12;
    p.occlusionAbsTolerancePx = 0.75f;
    const nlohmann::json j = writeFields(p);
    EXPECT_EQ(j["preset"], "fast");
    DisFlowParams q;
    ASSERT_TRUE(readFields(j, q, {"shot.json", "/flow"}).ok());
    EXPECT_EQ(p, q);
    EXPECT_EQ(flowParamsKey(p), flowParamsKey(q));
    EXPECT_NE(flowParamsKey(p), flowParamsKey(DisFlowParams{}));

    nlohmann::json bad = j;
    bad["patch_size"] = 100;
    Status s = readFields(bad, q, {"shot.json", "/flow"});
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "\"shot.json\": /flow/patch_size is 100; expected -1 to 64.");
}

// A textured square moves 8 px right over a static textured background.
struct MovingSquare {
    Image a, b;
    static constexpr int x0 = 120, y0 = 80, side = 64, dx = 8;
    MovingSquare() {
        const Texture bg(4), fg(5);
        auto frame = [&](int shift) {
            Image img(kW, kH, 1, PixelType::Float);
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x) {
                    const bool in = x >= x0 + shift && x < x0 + shift + side && y >= y0 && y < y0 + side;
                    img.at<float>(x, y) = in ? fg(float(x - shift), float(y)) : bg(float(x), float(y));
                }
            return img;
        };
        a = frame(0);
        b = frame(dx);
    }
};

double fraction(const Image& mask, int x0, int y0, int x1, int y1) {
    int n = 0, on = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            ++n;
            on += mask.at<std::uint8_t>(x, y) != 0;
        }
    return double(on) / n;
}

TEST(FlowConsistency, MarksTheBackgroundAMovingSquareCoversAsOccluded) {
    MovingSquare s;
    SilentProgress progress;
    auto pair = computeFlowPair(s.a, s.b, DisFlowParams{}, progress);
    ASSERT_TRUE(pair.ok()) << pair.error().message;
    // A's background just right of the square is under the square in B; B's just left of it
    // was under the square in A.
    const int right = s.x0 + s.side;
    const double covered = fraction(pair->forwardOcclusion, right + 1, s.y0 + 4, right + s.dx - 1, s.y0 + s.side - 4);
    const double revealed = fraction(pair->backwardOcclusion, s.x0 + 1, s.y0 + 4, s.x0 + s.dx - 1, s.y0 + s.side - 4);
    const double farAway = fraction(pair->forwardOcclusion, 16, 16, 100, kH - 16);
    const double inside = fraction(pair->forwardOcclusion, s.x0 + 12, s.y0 + 12, right - 12, s.y0 + s.side - 12);
    std::printf("occluded: covered band %.2f, revealed band %.2f, static background %.3f, square interior %.3f\n",
                covered, revealed, farAway, inside);
    EXPECT_GT(covered, 0.6);
    EXPECT_GT(revealed, 0.6);
    EXPECT_LT(farAway, 0.02);
    EXPECT_LT(inside, 0.02);
    // The error map agrees with the mask: large on the covered band, small far away.
    EXPECT_GT(pair->forwardError.at<float>(right + s.dx / 2, s.y0 + s.side / 2), 1.0f);
    EXPECT_LT(pair->forwardError.at<float>(50, 120), 0.5f);
}

TEST(FlowBoundaries, RefinementAndOcclusionFillSharpenTheSquaresMotionEdges) {
    MovingSquare s;
    SilentProgress progress;
    DisFlowParams off;
    off.boundaryRadiusPx = 0;
    auto raw = computeFlowPair(s.a, s.b, off, progress);
    auto refined = computeFlowPair(s.a, s.b, DisFlowParams{}, progress);
    ASSERT_TRUE(raw.ok() && refined.ok());
    // True forward flow: (8, 0) on the square, 0 on the background (also where it is covered).
    auto bandError = [&](const Image& flow) {
        double sum = 0;
        int n = 0;
        for (int y = s.y0 + 4; y < s.y0 + s.side - 4; ++y)
            for (int edge : {s.x0, s.x0 + s.side})
                for (int x = edge - 12; x < edge + 12; ++x, ++n) {
                    const bool onSquare = x >= s.x0 && x < s.x0 + s.side;
                    sum += std::hypot(flow.at<float>(x, y, 0) - (onSquare ? float(s.dx) : 0.0f), flow.at<float>(x, y, 1));
                }
        return sum / n;
    };
    const double before = bandError(raw->forward), after = bandError(refined->forward);
    std::printf("mean endpoint error within 12 px of the square's vertical edges: DIS %.2f px, refined %.2f px\n",
                before, after);
    EXPECT_LT(after, 0.7 * before);  // measured: 1.17 → 0.68 px
}

TEST(FlowConsistency, PixelsLeavingTheFrameAreOccluded) {
    Image fwd(40, 30, 2, PixelType::Float), bwd(40, 30, 2, PixelType::Float);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            fwd.at<float>(x, y, 0) = 5.0f;
            bwd.at<float>(x, y, 0) = -5.0f;
        }
    Image e = consistencyError(fwd, bwd);
    Image m = occlusionMask(fwd, bwd);
    for (int x = 0; x < 40; ++x) {
        const bool leaves = x + 5 > 39;
        EXPECT_EQ(m.at<std::uint8_t>(x, 10) != 0, leaves) << "x = " << x;
        if (leaves) EXPECT_TRUE(std::isinf(e.at<float>(x, 10)));
        else EXPECT_FLOAT_EQ(e.at<float>(x, 10), 0.0f);
    }
}

TEST(FlowConsistency, ToleranceGrowsWithTheMotion) {
    // A 1 px disagreement: inconsistent for a 2 px motion (0.01 · (2² + 1²) + 0.5² = 0.30 < 1),
    // consistent for a 20 px one (0.01 · (20² + 19²) + 0.25 = 7.86 > 1).
    auto occluded = [](float f, float g) {
        Image fwd(64, 4, 2, PixelType::Float), bwd(64, 4, 2, PixelType::Float);
        fwd.at<float>(0, 1, 0) = f;
        for (int x = 0; x < 64; ++x) bwd.at<float>(x, 1, 0) = g;
        return occlusionMask(fwd, bwd).at<std::uint8_t>(0, 1) != 0;
    };
    EXPECT_TRUE(occluded(2.0f, -1.0f));
    EXPECT_FALSE(occluded(2.0f, -1.9f));
    EXPECT_FALSE(occluded(20.0f, -19.0f));
    EXPECT_TRUE(occluded(20.0f, -16.0f));
}

TEST(FlowWarp, BackwardFlowMovesAOntoB) {
    const Texture tex(6);
    const cv::Point2f d(4.6f, 2.3f);
    Image a = render(tex, kW, kH, [](float x, float y) { return cv::Point2f(x, y); });
    Image b = render(tex, kW, kH, [&](float x, float y) { return cv::Point2f(x - d.x, y - d.y); });
    SilentProgress progress;
    auto pair = computeFlowPair(a, b, DisFlowParams{}, progress);
    ASSERT_TRUE(pair.ok());
    Image moved = warp(a, pair->backward);
    const int m = 16;
    const double db = test::psnr(moved.view().crop(m, m, kW - 2 * m, kH - 2 * m), b.view().crop(m, m, kW - 2 * m, kH - 2 * m));
    const double before = test::psnr(a.view().crop(m, m, kW - 2 * m, kH - 2 * m), b.view().crop(m, m, kW - 2 * m, kH - 2 * m));
    std::printf("warp(A, backward) vs B: %.1f dB (A vs B: %.1f dB)\n", db, before);
    EXPECT_GT(db, 35.0);
}

TEST(FlowPair, StopsWhenCancelled) {
    Image a(64, 64, 1, PixelType::Float);
    SilentProgress progress;
    progress.cancel();
    auto r = computeFlowPair(a, a, DisFlowParams{}, progress);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::Cancelled);
}

// ---- cache ----

FlowPair fakePair(int w, int h, float value) {
    FlowPair p;
    p.forward = Image(w, h, 2, PixelType::Float);
    p.backward = Image(w, h, 2, PixelType::Float);
    p.forwardError = Image(w, h, 1, PixelType::Float);
    p.backwardError = Image(w, h, 1, PixelType::Float);
    p.forwardOcclusion = Image(w, h, 1, PixelType::U8);
    p.backwardOcclusion = Image(w, h, 1, PixelType::U8);
    p.forward.at<float>(0, 0) = value;
    return p;
}

TEST(FlowCache, ComputesEachKeyOnceAndKeysOnClipPairParamsAndColourSpace) {
    FlowCache cache(std::size_t(64) << 20);
    int computes = 0;
    auto compute = [&]() -> Expected<FlowPair> { return fakePair(32, 32, float(++computes)); };
    const DisFlowParams medium;
    DisFlowParams fast;
    fast.preset = DisPreset::Fast;
    auto first = cache.getOrCompute("clip", 3, 4, medium, ColorSpace::srgb(), compute);
    auto again = cache.getOrCompute("clip", 3, 4, medium, ColorSpace::srgb(), compute);
    ASSERT_TRUE(first.ok() && again.ok());
    EXPECT_EQ(first->get(), again->get());
    EXPECT_EQ(computes, 1);
    EXPECT_TRUE(cache.getOrCompute("clip", 4, 3, medium, ColorSpace::srgb(), compute).ok());
    EXPECT_TRUE(cache.getOrCompute("other", 3, 4, medium, ColorSpace::srgb(), compute).ok());
    EXPECT_TRUE(cache.getOrCompute("clip", 3, 4, fast, ColorSpace::srgb(), compute).ok());
    EXPECT_TRUE(cache.getOrCompute("clip", 3, 4, medium, ColorSpace::linear(), compute).ok());
    EXPECT_EQ(computes, 5);
    EXPECT_EQ(cache.entryCount(), 5u);
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(cache.misses(), 5u);
    EXPECT_EQ(cache.bytesUsed(), 5 * (*first)->byteSize());
    EXPECT_NE(cache.find("clip", 4, 3, medium, ColorSpace::srgb()), nullptr);
    cache.erase("clip");
    EXPECT_EQ(cache.entryCount(), 1u);
    EXPECT_EQ(cache.find("clip", 3, 4, medium, ColorSpace::srgb()), nullptr);
    EXPECT_NE(cache.find("other", 3, 4, medium, ColorSpace::srgb()), nullptr);
}

TEST(FlowCache, EvictsTheLeastRecentlyUsedWithinItsBudget) {
    const std::size_t one = fakePair(32, 32, 0).byteSize();
    FlowCache cache(3 * one);
    auto compute = [&]() -> Expected<FlowPair> { return fakePair(32, 32, 1); };
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(cache.getOrCompute("c", i, i + 1, {}, ColorSpace::srgb(), compute).ok());
    ASSERT_NE(cache.find("c", 0, 1, {}, ColorSpace::srgb()), nullptr);  // 0 is now the most recent
    ASSERT_TRUE(cache.getOrCompute("c", 3, 4, {}, ColorSpace::srgb(), compute).ok());
    EXPECT_LE(cache.bytesUsed(), cache.budget());
    EXPECT_EQ(cache.entryCount(), 3u);
    EXPECT_NE(cache.find("c", 0, 1, {}, ColorSpace::srgb()), nullptr);
    EXPECT_EQ(cache.find("c", 1, 2, {}, ColorSpace::srgb()), nullptr);  // the least recent went
    cache.setBudget(one);
    EXPECT_EQ(cache.entryCount(), 1u);
    // Larger than the whole budget: returned, not kept.
    auto big = cache.getOrCompute("c", 9, 10, {}, ColorSpace::srgb(), []() -> Expected<FlowPair> { return fakePair(64, 64, 2); });
    ASSERT_TRUE(big.ok());
    EXPECT_EQ(cache.find("c", 9, 10, {}, ColorSpace::srgb()), nullptr);
    EXPECT_LE(cache.bytesUsed(), cache.budget());
}

TEST(FlowCache, AFailedComputeIsReturnedAndNotKept) {
    FlowCache cache(std::size_t(16) << 20);
    int calls = 0;
    auto failing = [&]() -> Expected<FlowPair> {
        ++calls;
        return Error::cancelled();
    };
    auto r = cache.getOrCompute("c", 0, 1, {}, ColorSpace::srgb(), failing);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::Cancelled);
    EXPECT_EQ(cache.entryCount(), 0u);
    EXPECT_FALSE(cache.getOrCompute("c", 0, 1, {}, ColorSpace::srgb(), failing).ok());
    EXPECT_EQ(calls, 2);
}

TEST(FlowCache, ConcurrentRequestsForOnePairComputeItOnce) {
    FlowCache cache(std::size_t(16) << 20);
    std::atomic<int> computes{0};
    std::atomic<bool> release{false};
    auto slow = [&]() -> Expected<FlowPair> {
        ++computes;
        while (!release.load()) std::this_thread::yield();
        return fakePair(16, 16, 7);
    };
    std::vector<std::thread> threads;
    std::vector<const FlowPair*> got(4, nullptr);
    for (int i = 0; i < 4; ++i)
        threads.emplace_back([&, i] {
            auto r = cache.getOrCompute("c", 0, 1, {}, ColorSpace::srgb(), slow);
            if (r.ok()) got[i] = r->get();
        });
    while (computes.load() == 0) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the others queue up
    release = true;
    for (auto& t : threads) t.join();
    EXPECT_EQ(computes.load(), 1);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(got[i], got[0]);
    EXPECT_NE(got[0], nullptr);
}

TEST(FlowCache, ReadsAClipAndMatchesADirectComputation) {
    test::ScratchDir dir;
    const Texture tex(7);
    for (int i = 0; i < 2; ++i) {
        Image f = render(tex, 160, 120, [&](float x, float y) { return cv::Point2f(x - 3.0f * i, y); });
        Image rgb(160, 120, 3, PixelType::Float);
        for (int y = 0; y < 120; ++y)
            for (int x = 0; x < 160; ++x)
                for (int c = 0; c < 3; ++c) rgb.at<float>(x, y, c) = linearToSrgb(f.at<float>(x, y));
        ASSERT_TRUE(writeImage(dir.file("f_0000" + std::to_string(i) + ".png"), convert(rgb, PixelType::U8)).ok());
    }
    auto clip = openFrameSource(dir.file("f_%05d.png"));
    ASSERT_TRUE(clip.ok()) << clip.error().message;
    FlowCache cache(std::size_t(16) << 20);
    SilentProgress progress;
    auto cached = cache.get(**clip, 0, 1, {}, ColorSpace::srgb(), progress);
    ASSERT_TRUE(cached.ok()) << cached.error().message;
    auto a = (*clip)->read(0), b = (*clip)->read(1);
    ASSERT_TRUE(a.ok() && b.ok());
    auto direct = computeFlowPair(toLinearFloat(*a, ColorSpace::srgb()), toLinearFloat(*b, ColorSpace::srgb()), {}, progress);
    ASSERT_TRUE(direct.ok());
    EXPECT_TRUE(identical((*cached)->forward, direct->forward));
    EXPECT_TRUE(identical((*cached)->backwardOcclusion, direct->backwardOcclusion));
    EXPECT_NEAR((*cached)->forward.at<float>(80, 60, 0), 3.0f, 0.3f);
    EXPECT_TRUE(cache.get(**clip, 0, 1, {}, ColorSpace::srgb(), progress).ok());
    EXPECT_EQ(cache.hits(), 1u);
    auto outOfRange = cache.get(**clip, 0, 5, {}, ColorSpace::srgb(), progress);
    EXPECT_FALSE(outOfRange.ok());
}

// ---- real footage ----

Image tennisFrame(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/%05d.jpg", i);
    auto img = readImage((test::sharedDataDir() / "tennis" / name).string());
    EXPECT_TRUE(img.ok());
    return img.ok() ? toLinearFloat(*img, ColorSpace::srgb()) : Image();
}
Image tennisMask(const char* kind, int i) {
    char name[48];
    std::snprintf(name, sizeof name, "%s/%05d.png", kind, i);
    auto img = readImage((test::sharedDataDir() / "tennis" / name).string());
    EXPECT_TRUE(img.ok());
    return img.ok() ? std::move(*img) : Image();
}

TEST(FlowTennis, ThePlayersMotionIsLessConsistentThanThePanningBackground) {
    SKIP_WITHOUT_SHARED_DATA();
    Image a = tennisFrame(10), b = tennisFrame(11);
    Image core = tennisMask("core", 10), mask = tennisMask("masks", 10);
    ASSERT_FALSE(a.empty() || b.empty() || core.empty() || mask.empty());
    SilentProgress progress;
    auto pair = computeFlowPair(a, b, DisFlowParams{}, progress);
    ASSERT_TRUE(pair.ok()) << pair.error().message;
    // Background: outside the (dilated) mask grown by a further 16 px, away from the borders.
    cv::Mat grown;
    cv::dilate(toMat(mask.view()) > 0, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {33, 33}));
    const int w = a.width(), h = a.height(), border = 24;
    double errPlayer = 0, errBg = 0;
    int nPlayer = 0, nBg = 0, occPlayer = 0, occBg = 0;
    double panX = 0;
    for (int y = border; y < h - border; ++y)
        for (int x = border; x < w - border; ++x) {
            const float e = std::min(pair->forwardError.at<float>(x, y), 20.0f);
            const bool occ = pair->forwardOcclusion.at<std::uint8_t>(x, y) != 0;
            if (core.at<std::uint8_t>(x, y) > 0) {
                errPlayer += e;
                occPlayer += occ;
                ++nPlayer;
            } else if (!grown.at<std::uint8_t>(y, x)) {
                errBg += e;
                occBg += occ;
                panX += pair->forward.at<float>(x, y, 0);
                ++nBg;
            }
        }
    ASSERT_GT(nPlayer, 1000);
    ASSERT_GT(nBg, 100000);
    errPlayer /= nPlayer;
    errBg /= nBg;
    const double fracPlayer = double(occPlayer) / nPlayer, fracBg = double(occBg) / nBg;
    std::printf("tennis 10->11: mean background motion %.2f px in x; forward-backward error player %.2f px, "
                "background %.2f px; occluded player %.1f%%, background %.1f%%\n",
                panX / nBg, errPlayer, errBg, 100 * fracPlayer, 100 * fracBg);
    EXPECT_GT(errPlayer, 5.0 * errBg);  // measured: 2.6 vs 0.12 px
    EXPECT_GT(fracPlayer, 10.0 * fracBg);  // measured: 42% vs 0.5%
    EXPECT_LT(fracBg, 0.05);
}

}  // namespace
}  // namespace tl::vision
