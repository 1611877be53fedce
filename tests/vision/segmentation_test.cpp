#include "vision/segmentation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/color/transfer.h"
#include "core/io/image_io.h"
#include "support/test_support.h"

namespace tl::vision {
namespace {

using Scores = test::SelectionScores;

Scores score(const Image& sel, const Image& mask, const Image& core) {
    return test::scoreSelection(sel.view(), mask.view(), core.view());
}

double iou(const Image& a, const Image& b) {
    double inter = 0, uni = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const bool p = a.at<std::uint8_t>(x, y) >= 128, q = b.at<std::uint8_t>(x, y) >= 128;
            inter += p && q;
            uni += p || q;
        }
    return uni > 0 ? inter / uni : 1.0;
}

struct TennisFrame {
    Image frame, mask, core;
};

TennisFrame loadTennis(const std::string& name) {
    const auto dir = test::sharedDataDir() / "tennis";
    TennisFrame t;
    auto f = readImage((dir / "frames" / (name + ".jpg")).string());
    auto m = readImage((dir / "masks" / (name + ".png")).string());
    auto c = readImage((dir / "core" / (name + ".png")).string());
    EXPECT_TRUE(f.ok() && m.ok() && c.ok()) << "tennis frame " << name << " could not be read";
    if (f.ok()) t.frame = std::move(*f);
    if (m.ok()) t.mask = std::move(*m);
    if (c.ok()) t.core = std::move(*c);
    return t;
}

#define SKIP_WITHOUT_TENNIS()                                                                          \
    do {                                                                                               \
        if (test::sharedDataDir().empty() || !test::fs::exists(test::sharedDataDir() / "tennis"))     \
            GTEST_SKIP() << "../shared/data/tennis is absent: the real-footage segmentation tests need it"; \
    } while (0)

PixelRect xywh(int x, int y, int w, int h) { return {x, y, x + w, y + h}; }

// Frame 00000: the rectangle alone keeps only the white shirt and the racket (precision 1.00,
// recall 0.53): the black shorts look like the shaded wall, the legs like the clay. One
// foreground stroke runs from the hair down the shirt, over the right forearm and the shorts to
// the left ankle, one down the other leg, and a background stroke marks the clay between the legs.
std::vector<Scribble> frame0Scribbles() {
    return {
        {{{413, 131}, {427, 131}, {412, 142}, {430, 146}, {421, 180}, {449, 212}, {452, 228}, {430, 250}, {400, 280}, {376, 300}, {377, 350}}, 8.0f, ScribbleLabel::Foreground},
        {{{450, 285}, {474, 316}, {494, 342}}, 6.0f, ScribbleLabel::Foreground},
        {{{400, 318}, {440, 330}, {460, 365}}, 8.0f, ScribbleLabel::Background},
    };
}

const PixelRect kFrame30Rect = xywh(193, 115, 270, 294);
const PixelRect kFrame0Rect = xywh(337, 101, 196, 270);

TEST(Segmentation, TennisFrame30RectangleOnlyFindsThePlayer) {
    SKIP_WITHOUT_TENNIS();
    TennisFrame t = loadTennis("00030");
    SilentProgress progress;
    auto r = segment({t.frame.view(), kFrame30Rect, {}}, {}, progress);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Scores s = score(r->mask, t.mask, t.core);
    RecordProperty("precision", std::to_string(s.precision));
    RecordProperty("recall", std::to_string(s.recall));
    std::printf("frame 00030, rectangle only: precision %.4f recall %.4f\n", s.precision, s.recall);
    EXPECT_GE(s.precision, 0.9);
    EXPECT_GE(s.recall, 0.85);
}

TEST(Segmentation, TennisFrame0RectangleAndThreeScribblesFindsThePlayer) {
    SKIP_WITHOUT_TENNIS();
    TennisFrame t = loadTennis("00000");
    SilentProgress progress;
    auto plain = segment({t.frame.view(), kFrame0Rect, {}}, {}, progress);
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    const Scores p = score(plain->mask, t.mask, t.core);
    std::printf("frame 00000, rectangle only: precision %.4f recall %.4f\n", p.precision, p.recall);

    const std::vector<Scribble> scribbles = frame0Scribbles();
    ASSERT_LE(scribbles.size(), 3u);
    auto r = segment({t.frame.view(), kFrame0Rect, scribbles}, {}, progress);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Scores s = score(r->mask, t.mask, t.core);
    std::printf("frame 00000, rectangle + %zu scribbles: precision %.4f recall %.4f\n", scribbles.size(),
                s.precision, s.recall);
    EXPECT_GE(s.precision, 0.9);
    EXPECT_GE(s.recall, 0.85);
}

TEST(Segmentation, AScribbleAddedToASessionRefinesFromItsModelsAndIsAsGood) {
    // Work, not wall-clock time, is what the test can pin: the session's re-run is capped at
    // params.incrementalIterations coarse iterations from the kept models, where a run from
    // scratch starts with k-means and runs up to params.iterations (bench/segmentation_bench
    // measures the times).
    SKIP_WITHOUT_TENNIS();
    TennisFrame t = loadTennis("00000");
    SilentProgress progress;
    std::vector<Scribble> all = frame0Scribbles();
    const Scribble last = all.back();
    std::vector<Scribble> first(all.begin(), all.end() - 1);
    const SegmentationParams params;

    auto scratch = segment({t.frame.view(), kFrame0Rect, all}, params, progress);
    ASSERT_TRUE(scratch.ok()) << scratch.error().message;
    Image scratchMask = std::move(scratch->mask);

    auto session = InteractiveSegmentation::start({t.frame.view(), kFrame0Rect, first}, params, progress);
    ASSERT_TRUE(session.ok()) << session.error().message;
    auto added = session->addScribble(last, progress);
    ASSERT_TRUE(added.ok()) << added.error().message;
    EXPECT_TRUE(identical(added->mask.view(), session->result().mask.view()));
    Image incrementalMask = std::move(added->mask);
    EXPECT_LE(added->stats.coarseIterations, params.incrementalIterations);
    EXPECT_LT(params.incrementalIterations, params.iterations);

    const Scores s = score(scratchMask, t.mask, t.core);
    const Scores i = score(incrementalMask, t.mask, t.core);
    std::printf("from scratch: precision %.4f recall %.4f; incremental: precision %.4f recall %.4f; IoU %.4f\n",
                s.precision, s.recall, i.precision, i.recall, iou(scratchMask, incrementalMask));
    EXPECT_GE(i.precision, 0.9);
    EXPECT_GE(i.recall, 0.85);
    EXPECT_NEAR(i.precision, s.precision, 0.02);
    EXPECT_NEAR(i.recall, s.recall, 0.02);
}

TEST(Segmentation, EveryRefinementFindsThePlayerInFrame30) {
    SKIP_WITHOUT_TENNIS();
    TennisFrame t = loadTennis("00030");
    SilentProgress progress;
    for (auto ref : {SegmentationRefinement::None, SegmentationRefinement::GuidedFilter,
                     SegmentationRefinement::BandGraphCut}) {
        SegmentationParams p;
        p.refinement = ref;
        auto r = segment({t.frame.view(), kFrame30Rect, {}}, p, progress);
        ASSERT_TRUE(r.ok()) << r.error().message;
        const Scores s = score(r->mask, t.mask, t.core);
        std::printf("frame 00030, refinement %d: precision %.4f recall %.4f\n", int(ref), s.precision, s.recall);
        EXPECT_GE(s.precision, 0.9) << "refinement " << int(ref);
        EXPECT_GE(s.recall, 0.85) << "refinement " << int(ref);
    }
}

// ---------------------------------------------------------------------------------------------
// Synthetic: a textured orange disc on a textured blue-green background, 480x270.

constexpr int kW = 480, kH = 270;
constexpr float kCx = 250.5f, kCy = 131.0f, kR = 72.0f;

bool inDisc(float x, float y) { return (x - kCx) * (x - kCx) + (y - kCy) * (y - kCy) <= kR * kR; }

Image discImage() {
    Image img(kW, kH, 3, PixelType::U8);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const bool d = inDisc(x + 0.5f, y + 0.5f);
            const float n = test::noiseSample(7, x, y, 0, -1.f, 1.f);
            const float stripe = 0.5f + 0.5f * std::sin(0.21f * x + 0.13f * y);
            float rgb[3];
            if (d) {
                rgb[0] = 210 + 25 * n;
                rgb[1] = 120 + 50 * stripe + 15 * n;
                rgb[2] = 40 + 20 * n;
            } else {
                const float check = ((x / 24 + y / 24) % 2) ? 1.f : 0.f;
                rgb[0] = 30 + 30 * check + 15 * n;
                rgb[1] = 90 + 70 * stripe + 20 * n;
                rgb[2] = 140 + 60 * check + 20 * n;
            }
            for (int c = 0; c < 3; ++c)
                img.at<std::uint8_t>(x, y, c) = std::uint8_t(std::clamp(std::lround(rgb[c]), 0L, 255L));
        }
    return img;
}

Image discTruth() {
    Image m(kW, kH, 1, PixelType::U8);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) m.at<std::uint8_t>(x, y) = inDisc(x + 0.5f, y + 0.5f) ? 255 : 0;
    return m;
}

const PixelRect kDiscRect{160, 44, 344, 220};

TEST(Segmentation, DiscOnTexturedBackgroundAtEveryRefinement) {
    const Image img = discImage();
    const Image truth = discTruth();
    SilentProgress progress;
    for (auto ref : {SegmentationRefinement::None, SegmentationRefinement::GuidedFilter,
                     SegmentationRefinement::BandGraphCut}) {
        SegmentationParams p;
        p.workingSidePx = 240;  // coarse to fine: 240x135, then the band at 480x270
        p.refinement = ref;
        auto r = segment({img.view(), kDiscRect, {}}, p, progress);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_EQ(r->stats.coarseWidth, 240);
        EXPECT_EQ(r->stats.coarseHeight, 135);
        EXPECT_GE(iou(r->mask, truth), 0.95) << "refinement " << int(ref);
    }
}

TEST(Segmentation, DiscAtFullResolutionWhenTheImageIsSmall) {
    const Image img = discImage();
    SilentProgress progress;
    auto r = segment({img.view(), kDiscRect, {}}, {}, progress);  // 480 px long side: one level
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->stats.coarseWidth, kW);
    EXPECT_EQ(r->stats.bandFreePixels, 0);
    EXPECT_GE(iou(r->mask, discTruth()), 0.97);
}

TEST(Segmentation, SoftAlphaIsTheMaskAwayFromTheBoundaryAndBetweenAtIt) {
    const Image img = discImage();
    SegmentationParams p;
    p.workingSidePx = 240;
    SilentProgress progress;
    auto r = segment({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_FALSE(r->alpha.empty());
    ASSERT_EQ(r->alpha.type(), PixelType::Float);
    int far = 0, farEqual = 0;
    double err = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const float a = r->alpha.at<float>(x, y);
            ASSERT_TRUE(a >= 0.f && a <= 1.f) << "alpha " << a << " at " << x << "," << y;
            const float d = std::hypot(x + 0.5f - kCx, y + 0.5f - kCy) - kR;
            if (std::abs(d) > 15.f) {
                ++far;
                farEqual += a == (r->mask.at<std::uint8_t>(x, y) ? 1.f : 0.f);
            }
            err += std::abs(a - (inDisc(x + 0.5f, y + 0.5f) ? 1.f : 0.f));
        }
    EXPECT_EQ(farEqual, far);
    EXPECT_LT(err / (2 * 3.14159 * kR), 1.5);  // mean |alpha − truth| per boundary pixel

    p.softAlpha = false;
    auto hard = segment({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(hard.ok());
    EXPECT_TRUE(hard->alpha.empty());
}

TEST(Segmentation, LinearFloatInputGivesTheMaskOfItsSrgbEncoding) {
    const Image img = discImage();
    const Image lin = toLinearFloat(img.view(), ColorSpace::srgb());
    SegmentationParams p;
    p.workingSidePx = 240;
    SilentProgress progress;
    auto a = segment({img.view(), kDiscRect, {}}, p, progress);
    auto b = segment({lin.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_GE(iou(a->mask, b->mask), 0.99);
}

TEST(Segmentation, RepeatedRunsGiveIdenticalMasks) {
    const Image img = discImage();
    SilentProgress progress;
    SegmentationParams p;
    p.workingSidePx = 240;
    auto a = segment({img.view(), kDiscRect, {}}, p, progress);
    auto b = segment({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(identical(a->mask.view(), b->mask.view()));
}

TEST(Segmentation, ScribblesAreHardLabels) {
    const Image img = discImage();
    SilentProgress progress;
    SegmentationParams p;
    p.workingSidePx = 240;
    // A background stroke across the disc and a foreground one on the background inside the box.
    const Scribble bg{{{230, 131}, {270, 131}}, 6.0f, ScribbleLabel::Background};
    const Scribble fg{{{170, 60}, {180, 70}}, 6.0f, ScribbleLabel::Foreground};
    auto r = segment({img.view(), kDiscRect, {bg, fg}}, p, progress);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->mask.at<std::uint8_t>(250, 131), 0);
    EXPECT_EQ(r->mask.at<std::uint8_t>(175, 65), 255);
    EXPECT_EQ(r->alpha.at<float>(250, 131), 0.0f);
    // Far from both strokes the disc is still found.
    EXPECT_EQ(r->mask.at<std::uint8_t>(250, 90), 255);
    EXPECT_EQ(r->mask.at<std::uint8_t>(330, 210), 0);
}

TEST(Segmentation, BadInputIsAClearError) {
    const Image img = discImage();
    SilentProgress progress;
    auto expectError = [&](const SegmentationInput& in, const std::string& words) {
        auto r = segment(in, {}, progress);
        ASSERT_FALSE(r.ok()) << "expected an error mentioning \"" << words << "\"";
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_NE(r.error().message.find(words), std::string::npos) << r.error().message;
    };
    expectError({img.view(), PixelRect{100, 100, 100, 200}, {}}, "is empty");
    expectError({img.view(), PixelRect{500, 10, 600, 100}, {}}, "outside the 480x270 image");
    expectError({img.view(), PixelRect{-50, -50, -1, -1}, {}}, "outside");
    expectError({img.view(), PixelRect{0, 0, kW, kH}, {}}, "nothing is background");
    const Image grey(kW, kH, 1, PixelType::U8);
    expectError({grey.view(), kDiscRect, {}}, "1 channel(s)");
    const Image two(kW, kH, 2, PixelType::Float);
    expectError({two.view(), kDiscRect, {}}, "2 channel(s)");
    expectError({ConstImageView(), kDiscRect, {}}, "image is empty");
    expectError({img.view(), kDiscRect, {Scribble{{{10, 10}}, 5.0f, ScribbleLabel::Background}}}, "scribble 0 has 1 point");
    expectError({img.view(), kDiscRect, {Scribble{{{10, 10}, {20, 20}}, 0.0f, ScribbleLabel::Background}}},
                "width");

    // A rectangle partly outside is clipped, not refused.
    auto clipped = segment({img.view(), PixelRect{160, -20, 344, 220}, {}}, {}, progress);
    EXPECT_TRUE(clipped.ok());

    // A bad scribble added to a session is refused and leaves the session as it was.
    SegmentationParams p;
    p.workingSidePx = 240;
    auto session = InteractiveSegmentation::start({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(session.ok());
    const Image before = session->result().mask.clone();
    auto bad = session->addScribble(Scribble{{{1, 1}}, 4.0f, ScribbleLabel::Foreground}, progress);
    EXPECT_FALSE(bad.ok());
    auto all = session->addScribble(Scribble{{{160, 44}, {344, 220}, {160, 220}, {344, 44}}, 400.0f,
                                             ScribbleLabel::Background}, progress);
    ASSERT_FALSE(all.ok());
    EXPECT_NE(all.error().message.find("nothing can be foreground"), std::string::npos) << all.error().message;
    EXPECT_TRUE(identical(before.view(), session->result().mask.view()));
}

TEST(Segmentation, CancelledProgressStops) {
    const Image img = discImage();
    SilentProgress progress;
    progress.cancel();
    auto r = segment({img.view(), kDiscRect, {}}, {}, progress);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::Cancelled);
}

TEST(Segmentation, ACancelledScribbleLeavesTheSessionAsItWas) {
    const Image img = discImage();
    SegmentationParams p;
    p.workingSidePx = 240;
    SilentProgress progress;
    auto session = InteractiveSegmentation::start({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(session.ok());
    const Image before = session->result().mask.clone();
    const SegmentationStats statsBefore = session->result().stats;
    const Scribble bg{{{230, 131}, {270, 131}}, 6.0f, ScribbleLabel::Background};
    // Cancelled after the first incremental iteration has changed the models and the labels.
    struct CancelAfter : Progress {
        int left;
        explicit CancelAfter(int n) : left(n) {}
        void show(const std::string&, double) override {
            if (--left <= 0) cancel();
        }
    } stop(2);
    auto cancelled = session->addScribble(bg, stop);
    ASSERT_FALSE(cancelled.ok());
    EXPECT_EQ(cancelled.error().kind, ErrorKind::Cancelled);
    EXPECT_TRUE(identical(before.view(), session->result().mask.view()));

    EXPECT_EQ(session->result().stats.coarseIterations, statsBefore.coarseIterations);

    // Another scribble added afterwards gives what it gives in a fresh session: the cancelled
    // one left no hard label behind (it would cut the disc at its centre).
    const Scribble fg{{{170, 60}, {180, 70}}, 6.0f, ScribbleLabel::Foreground};
    auto added = session->addScribble(fg, progress);
    ASSERT_TRUE(added.ok());
    auto fresh = InteractiveSegmentation::start({img.view(), kDiscRect, {}}, p, progress);
    ASSERT_TRUE(fresh.ok());
    auto freshAdded = fresh->addScribble(fg, progress);
    ASSERT_TRUE(freshAdded.ok());
    EXPECT_TRUE(identical(added->mask.view(), freshAdded->mask.view()));
    EXPECT_EQ(added->mask.at<std::uint8_t>(250, 131), 255);
}

TEST(Segmentation, ParamsRoundTripThroughJsonAndRangesAreChecked) {
    SegmentationParams p;
    p.workingSidePx = 320;
    p.refinement = SegmentationRefinement::GuidedFilter;
    p.softAlpha = false;
    const nlohmann::json j = writeFields(p);
    EXPECT_EQ(j["refinement"], "guided_filter");
    SegmentationParams q;
    ASSERT_TRUE(readFields(j, q, {"seg.json", ""}).ok());
    EXPECT_EQ(p, q);

    nlohmann::json bad = j;
    bad["band_px"] = 0;
    Status s = readFields(bad, q, {"seg.json", ""});
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/band_px is 0; expected 1 to 64"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace tl::vision
