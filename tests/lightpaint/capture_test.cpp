// Each step of the capture preparation checked alone (dissertation 2.3.1).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "lightpaint/capture/detect.h"
#include "lightpaint/capture/fill.h"
#include "lightpaint/capture/linearize.h"
#include "lightpaint/capture/prepare.h"
#include "lightpaint/capture/track.h"
#include "support/test_support.h"

namespace tl::lightpaint {

TEST(Linearization, APowerResponseFitsItsGammaExactly) {
    EXPECT_NEAR(fitLinearization(ColorSpace::power(2.2f)).gamma, 2.2f, 1e-5f);
    EXPECT_NEAR(fitLinearization(ColorSpace::power(1.8f)).gamma, 1.8f, 1e-5f);
    EXPECT_FLOAT_EQ(fitLinearization(ColorSpace::linear()).gamma, 1.0f);
    const float srgb = fitLinearization(ColorSpace::srgb()).gamma;
    EXPECT_GT(srgb, 2.0f);
    EXPECT_LT(srgb, 2.4f);
}

TEST(Linearization, WhiteMapsToOneAndValuesFollowThePower) {
    Linearization l{2.0f, 1.0f};
    EXPECT_FLOAT_EQ(l.apply(1.0f), 1.0f);
    EXPECT_FLOAT_EQ(l.apply(0.5f), 0.25f);
    Image u8(2, 1, 3, PixelType::U8);
    u8.at<std::uint8_t>(0, 0, 0) = 255;
    u8.at<std::uint8_t>(1, 0, 1) = 51;
    Image lin = linearizeFrame(u8.view(), l);
    EXPECT_FLOAT_EQ(lin.at<float>(0, 0, 0), 1.0f);
    EXPECT_NEAR(lin.at<float>(1, 0, 1), 0.04f, 1e-6f);
}

namespace {

/// A float RGB frame with a disc of value v (all channels) and a background b.
Image disc(int w, int h, glm::vec2 c, float r, float v, float b = 0.2f) {
    Image img(w, h, 3, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float d = glm::length(glm::vec2(x + 0.5f, y + 0.5f) - c);
            for (int k = 0; k < 3; ++k) img.at<float>(x, y, k) = d <= r ? v : b;
        }
    return img;
}

void addDisc(Image& img, glm::vec2 c, float r, float v) {
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            if (glm::length(glm::vec2(x + 0.5f, y + 0.5f) - c) <= r)
                for (int k = 0; k < 3; ++k) img.at<float>(x, y, k) = v;
}

}  // namespace

TEST(LightDetection, SaturatedSeedsGrowToPointNineOnEncodedValues) {
    Image img = disc(64, 48, {20.5f, 20.5f}, 3.0f, 1.0f);
    addDisc(img, {20.5f, 20.5f}, 3.0f, 1.0f);
    // A 0.95 halo around the seed joins the light; a 0.95 blob without a seed does not.
    for (int y = 14; y < 28; ++y)
        for (int x = 14; x < 28; ++x)
            if (img.at<float>(x, y, 0) < 1.0f && glm::length(glm::vec2(x + 0.5f, y + 0.5f) - glm::vec2(20.5f)) <= 6.0f)
                for (int k = 0; k < 3; ++k) img.at<float>(x, y, k) = 0.95f;
    addDisc(img, {50.5f, 30.5f}, 4.0f, 0.95f);
    // Saturated in two channels only: not a light.
    for (int y = 40; y < 44; ++y)
        for (int x = 4; x < 8; ++x) { img.at<float>(x, y, 0) = 1.0f; img.at<float>(x, y, 1) = 1.0f; }
    Detection d = detectLights(img.view(), LightDetectParams{});
    ASSERT_EQ(d.regions.size(), 1u);
    EXPECT_NEAR(d.regions[0].centre.x, 20.5f, 0.1f);
    EXPECT_NEAR(d.regions[0].centre.y, 20.5f, 0.1f);
    EXPECT_NEAR(d.regions[0].area, 3.14159 * 36, 20);  // grown to the 0.95 halo
}

TEST(LightTracking, FollowsAFastLightThroughAnOcclusionAndIgnoresItsReflection) {
    const int w = 320, h = 120;
    LightTracker tracker;
    std::vector<TrackSample> track;
    std::vector<glm::vec2> truth;
    for (int f = 0; f < 24; ++f) {
        const glm::vec2 p{10.0f + 13.0f * f, 40.0f + 6.0f * std::sin(f * 0.5f)};  // 13 px per frame
        truth.push_back(p);
        Image img = disc(w, h, p, 5.0f, 0.3f, 0.2f);
        const bool occluded = f >= 10 && f <= 12;  // three frames behind something
        if (!occluded) addDisc(img, p, 5.0f, 1.0f);
        addDisc(img, {p.x + 4.0f, 100.0f}, 3.0f, 1.0f);  // a smaller reflection in the floor
        Detection d = detectLights(img.view(), LightDetectParams{});
        track.push_back(tracker.feed(img.view(), d));
    }
    fillOcclusions(track);
    for (int f = 0; f < 24; ++f) {
        const bool occluded = f >= 10 && f <= 12;
        EXPECT_EQ(track[f].state, occluded ? TrackState::Occluded : TrackState::Seen) << f;
        EXPECT_LT(glm::length(track[f].position - truth[f]), occluded ? 6.0f : 0.3f) << f;
    }
}

TEST(AmbientDetection, TheFramesBeforeTheLightLessOneMargin) {
    std::vector<double> b = {0.3, 0.301, 0.299, 0.3, 0.3, 0.34, 0.4, 0.45};
    EXPECT_EQ(detectAmbientFrames(7, b), 4);   // brightness rises at 5, before the light is seen
    EXPECT_EQ(detectAmbientFrames(3, b), 2);   // the light is seen first
    EXPECT_EQ(detectAmbientFrames(0, b), 0);   // no ambient frame
}

TEST(Passes, TheTurnSplitsLeftToRightFromBack) {
    std::vector<TrackSample> t(40);
    for (int i = 0; i < 40; ++i) {
        t[i].state = i < 3 ? TrackState::None : TrackState::Seen;
        const float x = i < 22 ? 10.0f * i : 10.0f * (44 - i);
        t[i].position = {x + 8.0f * std::sin(i * 1.7f), 50.0f};  // waving
    }
    auto p = assignPasses(t);
    for (int i = 0; i < 40; ++i)
        if (std::abs(i - 22) > 2) EXPECT_EQ(p[i], i < 3 ? -1 : (i <= 22 ? 0 : 1)) << i;  // ±2 frames at the turn are ambiguous
}

TEST(TrimmedMean, DropsTenPercentAtEachEnd) {
    std::vector<Image> frames;
    std::vector<ConstImageView> views;
    for (int k = 0; k < 10; ++k) {
        Image f(2, 1, 1, PixelType::Float);
        f.at<float>(0, 0) = static_cast<float>(k);    // 0…9: trims 0 and 9
        f.at<float>(1, 0) = k == 3 ? 100.0f : 1.0f;   // an outlier (the light) is removed
        frames.push_back(std::move(f));
    }
    for (auto& f : frames) views.push_back(f.view());
    Image t = trimmedMean(views, 0.1f);
    EXPECT_FLOAT_EQ(t.at<float>(0, 0), 4.5f);
    EXPECT_FLOAT_EQ(t.at<float>(1, 0), 1.0f);
}

TEST(LightFill, TheGuidedFillRecoversASmoothlyLitPatch) {
    // A lit wall (smooth falloff times stripes); the light's disc covers part; the guide has the
    // stripes at a lower contrast (a trimmed mean), which the gradient rule scales back.
    const int w = 96, h = 64;
    Image truth(w, h, 3, PixelType::Float), guide(w, h, 3, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float stripes = 1.0f + 0.3f * std::sin(x * 0.6f);
            const float d2 = (x - 48.0f) * (x - 48.0f) + (y - 32.0f) * (y - 32.0f);
            const float lit = 0.6f / (1.0f + d2 / 900.0f);
            for (int c = 0; c < 3; ++c) {
                truth.at<float>(x, y, c) = lit * stripes;
                guide.at<float>(x, y, c) = 0.1f * stripes;
            }
        }
    Image mask(w, h, 1, PixelType::Float), image = truth.clone();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (glm::length(glm::vec2(x, y) - glm::vec2(48, 32)) <= 7.0f) {
                mask.at<float>(x, y) = 1.0f;
                for (int c = 0; c < 3; ++c) image.at<float>(x, y, c) = 4.0f;  // the saturated light
            }
    const PixelRect box = maskBounds(mask.view(), 2);
    const float k = topGradientMean(truth.view(), box, 0.01f) / topGradientMean(guide.view(), box, 0.01f);
    EXPECT_NEAR(k, 6.0f, 0.6f);  // the patch is lit ~6x the guide's level
    SilentProgress progress;
    ASSERT_TRUE(fillRegion(image.view(), mask.view(), guide.view(), k, solvers::PoissonParams{}, progress).ok());
    double err = 0, unscaled = 0;
    Image plain = truth.clone();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (mask.at<float>(x, y) > 0.5f)
                for (int c = 0; c < 3; ++c) plain.at<float>(x, y, c) = 4.0f;
    ASSERT_TRUE(fillRegion(plain.view(), mask.view(), guide.view(), 1.0f, solvers::PoissonParams{}, progress).ok());
    int n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (mask.at<float>(x, y) > 0.5f) {
                err = std::max(err, static_cast<double>(std::abs(image.at<float>(x, y, 1) - truth.at<float>(x, y, 1))));
                unscaled = std::max(unscaled, static_cast<double>(std::abs(plain.at<float>(x, y, 1) - truth.at<float>(x, y, 1))));
                ++n;
            }
    std::printf("fill of %d px: max error %.4f scaled, %.4f unscaled (level 0.6)\n", n, err, unscaled);
    EXPECT_LT(err, 0.05);  // 6 % of the level; unscaled it is 30 %
    EXPECT_LT(err, 0.5 * unscaled) << "the top-1 % gradient scaling restores the stripes' contrast";
    // Outside the mask nothing changes.
    EXPECT_FLOAT_EQ(image.at<float>(5, 5, 0), truth.at<float>(5, 5, 0));
}

}  // namespace tl::lightpaint

namespace tl::lightpaint {

TEST(Specularities, HighlightsBesidesTheLightAreFoundAndFilled) {
    // Encoded frame: the light (saturated disc) and a saturated highlight elsewhere.
    Image enc = disc(80, 40, {20.5f, 20.5f}, 4.0f, 1.0f, 0.3f);
    addDisc(enc, {60.5f, 20.5f}, 2.5f, 0.97f);
    Detection d = detectLights(enc.view(), LightDetectParams{});
    ASSERT_EQ(d.regions.size(), 1u);  // 0.97 has no seed: not a light
    Image lightMask(80, 40, 1, PixelType::Float);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 80; ++x) lightMask.at<float>(x, y) = d.labels.at<float>(x, y) > 0 ? 1.0f : 0.0f;
    Image spec = saturatedMask(enc.view(), 0.95f, lightMask.view());
    EXPECT_FLOAT_EQ(spec.at<float>(60, 20), 1.0f);
    EXPECT_FLOAT_EQ(spec.at<float>(20, 20), 0.0f);  // the light itself is excluded
    // Filled from a flat guide, the highlight takes the surroundings' level.
    Image lin = disc(80, 40, {60.5f, 20.5f}, 2.5f, 5.0f, 0.25f), guide(80, 40, 3, PixelType::Float);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 80 * 3; ++x) guide.row<float>(y)[x] = 0.1f;
    Image grown = growMask(spec.view(), 2);
    SilentProgress progress;
    ASSERT_TRUE(fillRegion(lin.view(), grown.view(), guide.view(), 1.0f, solvers::PoissonParams{}, progress).ok());
    EXPECT_NEAR(lin.at<float>(60, 20, 0), 0.25f, 0.01f);
}

}  // namespace tl::lightpaint
