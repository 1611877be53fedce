#include "lightpaint_fixture.h"

#include <glm/geometric.hpp>

#include "core/io/frame_sink.h"

namespace tl::lightpaint::test {

const GroundTruth& groundTruth() {
    static GroundTruth* gt = [] {
        auto* g = new GroundTruth();
        g->dir = std::make_unique<tl::test::ScratchDir>();
        g->video = g->dir->file("capture.mkv");
        EXPECT_TRUE(writeSampleCapture(g->params, g->video).ok());
        g->bundleDir = g->dir->file("bundle");
        PrepareParams pp;
        pp.colorSpace = ColorSpace::power(2.2f);
        SilentProgress progress;
        Status s = exportCapture({g->video}, pp, g->bundleDir, progress);
        EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
        auto b = CaptureBundle::open(g->bundleDir);
        EXPECT_TRUE(b.ok()) << (b ? "" : b.error().message);
        if (b) g->bundle = *b;
        return g;
    }();
    return *gt;
}

Image renderSamples(const std::shared_ptr<CaptureBundle>& b, const RelightParams& rp, std::span<const LightSample> s) {
    auto r = Relighter::create(b, rp);
    EXPECT_TRUE(r.ok());
    Painting p(*r);
    EXPECT_TRUE(p.add(s, false).ok());
    return p.compose(1.0f, 1.0f, Starburst{});
}

Image truthFor(const SampleCaptureParams& p, std::span<const LightSample> s) {
    Image out = trueAmbient(p);
    for (const LightSample& x : s) addTrueLighting(p, x.position, x.emission.x, out.view());
    return out;
}

std::vector<LightSample> lineSamples(glm::vec2 a, glm::vec2 b, float spacing, float intensity) {
    std::vector<LightSample> out;
    const float len = glm::length(b - a);
    const int n = std::max(1, static_cast<int>(len / spacing));
    for (int i = 0; i <= n; ++i) {
        LightSample s;
        s.position = a + (b - a) * (static_cast<float>(i) / n);
        s.emission = glm::vec3(intensity);
        out.push_back(s);
    }
    return out;
}

}  // namespace tl::lightpaint::test

// ---- the ground-truth tests ---------------------------------------------------------------

#include <algorithm>
#include <chrono>

#include "core/io/image_io.h"

namespace tl::lightpaint {

using test::groundTruth;

TEST(GroundTruth, TrackedPositionsWithinOnePointFivePixelsMedian) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    std::vector<float> err;
    for (const CapturedLight& l : gt.bundle->lights()) {
        glm::vec2 truth{0.0f};
        for (int f = l.firstFrame; f < l.firstFrame + l.frameCount; ++f) truth += *sampleLightPosition(gt.params, f);
        truth /= static_cast<float>(l.frameCount);
        err.push_back(glm::length(truth - l.position));
    }
    const int lit = 2 * gt.params.passFrames;
    EXPECT_GE(static_cast<int>(err.size()), lit * 8 / 10) << "most frames with the light become lighting images";
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    const float median = err[err.size() / 2];
    std::printf("lights %zu, median position error %.3f px, max %.3f px\n", err.size(), median,
                *std::max_element(err.begin(), err.end()));
    EXPECT_LE(median, 1.5f);
}

TEST(GroundTruth, ThePolesHidingOfTheLightIsAPreparationProblemWithItsFrames) {
    const auto& gt = test::groundTruth();
    const PreparationProblem* hidden = nullptr;
    for (const PreparationProblem& p : gt.bundle->problems()) {
        EXPECT_FALSE(p.message.empty());
        EXPECT_FALSE(p.frames.empty()) << p.kind;
        if (p.kind == "light-hidden") hidden = &p;
    }
    ASSERT_NE(hidden, nullptr) << "the pole hides the light on each pass";
    EXPECT_EQ(hidden->layer, 0);
    EXPECT_NE(hidden->message.find(std::to_string(hidden->frames.size()) + " frame"), std::string::npos) << hidden->message;
    // Every frame named has the light behind the pole (within its width and the light's radius),
    // and each pass has at least one.
    const float x0 = 0.63f * gt.params.width, x1 = x0 + 5.0f;
    std::set<int> passes;
    for (int f : hidden->frames) {
        const auto q = sampleLightPosition(gt.params, f);
        ASSERT_TRUE(q.has_value()) << "frame " << f;
        EXPECT_GT(q->x, x0 - gt.params.lightRadius - 4.0f) << "frame " << f;
        EXPECT_LT(q->x, x1 + gt.params.lightRadius + 4.0f) << "frame " << f;
        passes.insert(samplePass(gt.params, f));
    }
    EXPECT_EQ(passes.size(), 2u);
    // The bundle keeps them: reopened, the same problems.
    auto again = CaptureBundle::open(gt.bundle->folder());
    ASSERT_TRUE(again.ok());
    ASSERT_EQ((*again)->problems().size(), gt.bundle->problems().size());
    EXPECT_EQ((*again)->problems()[0].frames, gt.bundle->problems()[0].frames);
}

TEST(GroundTruth, AmbientFramesAreDetectedAndTheAmbientImageMatches) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    const int n = gt.bundle->layers()[0].ambientFrames;
    EXPECT_GE(n, gt.params.ambientFrames - 1);
    EXPECT_LE(n, gt.params.ambientFrames);
    Image truth = trueAmbient(gt.params);
    const double db = tl::test::psnr(gt.bundle->ambient().view(), truth.view());
    std::printf("ambient PSNR %.2f dB\n", db);
    EXPECT_GE(db, 40.0);
}

TEST(GroundTruth, BothPassesAndThePersonSideAreRecognized) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    int passOk = 0, sideOk = 0, n = 0;
    for (const CapturedLight& l : gt.bundle->lights()) {
        const int truePass = samplePass(gt.params, l.firstFrame);
        passOk += l.pass == truePass;
        sideOk += l.person == (truePass == 0 ? Side::Left : Side::Right);
        ++n;
    }
    std::printf("pass right %d / %d, person side right %d / %d\n", passOk, n, sideOk, n);
    EXPECT_GE(passOk, n - 2);
    EXPECT_GE(sideOk, n * 95 / 100);
}

TEST(GroundTruth, StrokeRendersMatchTheTrueLongExposure) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    const float w = static_cast<float>(gt.params.width), h = static_cast<float>(gt.params.height);
    struct Case { glm::vec2 a, b; };
    for (Case c : {Case{{0.15f * w, 0.45f * h}, {0.85f * w, 0.45f * h}}, Case{{0.3f * w, 0.3f * h}, {0.7f * w, 0.6f * h}},
                   Case{{0.5f * w, 0.35f * h}, {0.52f * w, 0.36f * h}}}) {
        auto s = test::lineSamples(c.a, c.b, 2.0f, 1.0f);
        for (LightSample& x : s) x.emission /= static_cast<float>(s.size());  // one frame's light in all
        Image truth = test::truthFor(gt.params, s);
        Image got = test::renderSamples(gt.bundle, RelightParams{}, s);
        const double db = tl::test::psnr(got.view(), truth.view());
        std::printf("stroke (%g,%g)-(%g,%g): %zu samples, PSNR %.2f dB\n", c.a.x, c.a.y, c.b.x, c.b.y, s.size(), db);
        EXPECT_GE(db, 30.0);
        static int k = 0;
        (void)writeImage(std::string(TL_BINARY_DIR) + "/lightpaint-gt-" + std::to_string(k) + "-got.png", encodeForOutput(got.view(), "x.png"));
        (void)writeImage(std::string(TL_BINARY_DIR) + "/lightpaint-gt-" + std::to_string(k++) + "-truth.png", encodeForOutput(truth.view(), "x.png"));
    }
}

}  // namespace tl::lightpaint

namespace tl::lightpaint {

namespace {

/// Pixels some frame's person covered, as a mask.
std::vector<std::uint8_t> personRegion(const SampleCaptureParams& p) {
    std::vector<std::uint8_t> m(static_cast<std::size_t>(p.width) * p.height, 0);
    for (int f = 0; f < sampleFrameCount(p); ++f) {
        auto e = samplePerson(p, f);
        if (!e) continue;
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x) {
                const glm::vec2 d = (glm::vec2(x + 0.5f, y + 0.5f) - e->first) / e->second;
                if (glm::dot(d, d) <= 1.0f) m[static_cast<std::size_t>(y) * p.width + x] = 1;
            }
    }
    return m;
}

double regionRms(ConstImageView a, ConstImageView b, const std::vector<std::uint8_t>& m) {
    double s = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            if (!m[static_cast<std::size_t>(y) * a.width() + x]) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = a.row<float>(y)[3 * x + c] - b.row<float>(y)[3 * x + c];
                s += d * d;
                ++n;
            }
        }
    return std::sqrt(s / std::max(1L, n));
}

}  // namespace

TEST(GroundTruth, ThePersonLeavesNoGhost) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    const float w = static_cast<float>(gt.params.width), h = static_cast<float>(gt.params.height);
    auto s = test::lineSamples({0.1f * w, 0.5f * h}, {0.9f * w, 0.4f * h}, 2.0f, 1.0f);
    for (LightSample& x : s) x.emission /= static_cast<float>(s.size()) / 2.0f;
    Image truth = test::truthFor(gt.params, s);
    RelightParams aware, plain;
    plain.personAware = false;
    Image a = test::renderSamples(gt.bundle, aware, s), b = test::renderSamples(gt.bundle, plain, s);
    auto region = personRegion(gt.params);
    const double ea = regionRms(a.view(), truth.view(), region), eb = regionRms(b.view(), truth.view(), region);
    std::printf("RMS error where the person stood: person-aware %.5f, plain %.5f (truth mean level %.3f)\n", ea, eb,
                regionRms(truth.view(), Image(truth.spec()).view(), region));
    (void)writeImage(std::string(TL_BINARY_DIR) + "/lightpaint-ghost-aware.png", encodeForOutput(a.view(), "x.png"));
    (void)writeImage(std::string(TL_BINARY_DIR) + "/lightpaint-ghost-plain.png", encodeForOutput(b.view(), "x.png"));
    EXPECT_LE(ea, 0.02);  // about 4 % of the light there (38 dB); the ghost is 30 %
    EXPECT_GE(eb, 5.0 * ea) << "without person-aware weights the person's ghost shows";
}

TEST(GroundTruth, ALightAtACapturedPositionReproducesItsImage) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    const auto& lights = gt.bundle->lights();
    for (int k : {10, 40, 75, 100}) {
        ASSERT_LT(k, static_cast<int>(lights.size()));
        LightSample s;
        s.position = lights[k].position;
        RelightParams plain;
        plain.personAware = false;
        auto r = Relighter::create(gt.bundle, plain);
        ASSERT_TRUE(r.ok());
        Painting p(*r);
        ASSERT_TRUE(p.add(std::span<const LightSample>(&s, 1), false).ok());
        auto held = gt.bundle->light(k);
        ASSERT_TRUE(held.ok());
        Image Lk = convert(held->view, PixelType::Float);
        EXPECT_IMAGES_NEAR(p.lighting().view(), Lk.view(), 1e-6f);

        // Person-aware: exactly L_k on its valid side, beyond the ramp and the other pass's reach.
        auto ra = Relighter::create(gt.bundle, RelightParams{});
        ASSERT_TRUE(ra.ok());
        auto cw = (*ra)->columnWeights(s.position);
        ASSERT_TRUE(cw.count(k));
        Painting pa(*ra);
        ASSERT_TRUE(pa.add(std::span<const LightSample>(&s, 1), false).ok());
        int exact = 0, side = 0;
        const bool personLeft = lights[k].person == Side::Left;
        for (int x = 0; x < gt.bundle->width(); ++x) {
            const float beyond = personLeft ? x + 0.5f - (s.position.x + 32.0f) : (s.position.x - 32.0f) - (x + 0.5f);
            if (beyond < 0) continue;
            ++side;
            if (cw[k][x] < 1.0f - 1e-5f) continue;
            ++exact;
            for (int y = 0; y < gt.bundle->height(); ++y)
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(pa.lighting().at<float>(x, y, c), Lk.at<float>(x, y, c), 1e-5f) << x << "," << y;
        }
        std::printf("light %d: %d of %d columns beyond the ramp reproduce L_k exactly\n", k, exact, side);
        EXPECT_GE(exact, side * 3 / 4);
    }
}

}  // namespace tl::lightpaint

namespace tl::lightpaint {

TEST(GroundTruth, PersonAwareColumnWeightsAreNonNegativeAndSumToOne) {
    const auto& gt = groundTruth();
    ASSERT_TRUE(gt.bundle);
    for (bool aware : {true, false})
        for (RelightParams rp : {RelightParams{}, RelightParams{Interpolation::Shepard, 4.0f, true, 32.0f}}) {
            rp.personAware = aware;
            auto r = Relighter::create(gt.bundle, rp);
            ASSERT_TRUE(r.ok());
            for (glm::vec2 p : {glm::vec2(20, 30), glm::vec2(160, 90), glm::vec2(300, 150), glm::vec2(1, 179),
                                glm::vec2(205, 60)}) {
                auto cw = (*r)->columnWeights(p);
                std::vector<double> sum(gt.bundle->width(), 0.0);
                for (const auto& [light, v] : cw)
                    for (int x = 0; x < gt.bundle->width(); ++x) {
                        ASSERT_GE(v[x], -1e-7f);
                        sum[x] += v[x];
                    }
                for (int x = 0; x < gt.bundle->width(); ++x) ASSERT_NEAR(sum[x], 1.0, 1e-5) << "column " << x;
            }
        }
}

}  // namespace tl::lightpaint
