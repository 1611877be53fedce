// End to end against exact truths: two textured objects crossing a textured background
// (retime/sample_scene.h), retimed through the document and the render, compared with the same
// scene rendered at the retimed object times. Masks are the scene's own, so these tests pin the
// compositing and the temporal fill; tests/retime/tennis_test.cpp pins the propagation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "retime/composite.h"
#include "retime/document.h"
#include "retime/masks/mask_store.h"
#include "retime/reconstruct/fill.h"
#include "scene_support.h"

namespace tl::retime {
namespace {

using namespace test_scene;

SampleSceneParams smallScene(float pan = 0.0f) {
    SampleSceneParams p;
    p.width = 320;
    p.height = 180;
    p.frames = 36;
    p.panPxPerFrame = pan;
    return p;
}

/// The mismatch masks of a project's output frames, from the engine's own compositing.
std::vector<Image> mismatches(const std::string& project, int first, int last) {
    std::vector<Image> out;
    auto o = openProject(project, true);
    RetimeScene& scene = *o->scene;
    BackgroundAligner aligner(scene, o->d.staticCamera);
    if (!o->d.staticCamera) scene.setAligner(&aligner);
    SilentProgress progress;
    for (int t = first; t <= last; ++t) {
        auto c = scene.composite(t, progress);
        EXPECT_TRUE(c.ok());
        out.push_back(std::move(c->mismatch));
    }
    return out;
}

/// Hole pixels whose background the clip shows at some other frame (camera panning by an
/// integral `pan` px per frame: the world point of (x, y) at t is at x + pan·(t − t2) in t2).
Image recoverable(const SampleSceneParams& p, const std::vector<SampleFrame>& frames, int t, ConstImageView holes) {
    Image r(p.width, p.height, 1, PixelType::U8);
    const int pan = int(p.panPxPerFrame);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            if (!holes.at<std::uint8_t>(x, y)) continue;
            for (int t2 = 0; t2 < p.frames; ++t2) {
                if (t2 == t) continue;
                const int x2 = x + pan * (t - t2);
                if (x2 < 0 || x2 >= p.width) continue;
                if (!frames[t2].maskA.at<std::uint8_t>(x2, y) && !frames[t2].maskB.at<std::uint8_t>(x2, y)) {
                    r.at<std::uint8_t>(x, y) = 255;
                    break;
                }
            }
        }
    return r;
}

struct Scores {
    double outsideMin = 1e9, insideMin = 1e9;
    long insidePixels = 0;
};

/// Render `project` and compare every frame with truth(t) outside the holes and with the clean
/// plate inside the recoverable holes; prints per-frame numbers.
template <class Truth>
Scores compare(const test::ScratchDir& dir, const std::string& project, const SampleSceneParams& p, Truth truth,
               const char* label) {
    Scores s;
    EXPECT_TRUE(renderProject(project, dir.file("out_%04d.exr")).ok());
    auto out = readOutput(dir, 0, p.frames - 1);
    auto holes = mismatches(project, 0, p.frames - 1);
    std::vector<SampleFrame> frames;
    for (int f = 0; f < p.frames; ++f) frames.push_back(renderSampleScene(p, f, f, f));
    for (int t = 0; t < p.frames; ++t) {
        const Image want = truth(t);
        const double outside = maskedPsnr(out[t].view(), want.view(), holes[t].view(), true);
        const Image rec = recoverable(p, frames, t, holes[t].view());
        const Image plate = truthFrame(p, t, t, t, false, false);
        long n = 0;
        const double inside = maskedPsnr(out[t].view(), plate.view(), rec.view(), false, &n);
        std::printf("%s frame %2d: outside holes %.2f dB, inside holes %.2f dB (%ld px)\n", label, t, outside, inside, n);
        s.outsideMin = std::min(s.outsideMin, outside);
        if (n > 0) s.insideMin = std::min(s.insideMin, inside);
        s.insidePixels += n;
    }
    return s;
}

std::string writeProject(const test::ScratchDir& dir, const nlohmann::json& fields, const char* name = "shot.json") {
    const std::string path = dir.file(name);
    EXPECT_TRUE(saveDocument(path, "retime", fields).ok());
    return path;
}

TEST(RetimeGroundTruth, IdentityReproducesTheInputBitExactly) {
    test::ScratchDir dir;
    const SampleSceneParams p = smallScene();
    writeScene(dir, p);
    const std::string project = writeProject(dir, projectWithTrueMasks({}, {}));
    ASSERT_TRUE(renderProject(project, dir.file("out_%04d.exr")).ok());
    for (int t = 0; t < p.frames; t += 7) {
        auto in = readImage(dir.file(numbered("clip", t, "exr")));
        char b[32];
        std::snprintf(b, sizeof b, "out_%04d.exr", t);
        auto out = readImage(dir.file(b));
        ASSERT_TRUE(in.ok() && out.ok());
        ASSERT_EQ(out->type(), PixelType::Half);
        EXPECT_TRUE(identical(in->view(), out->view())) << "frame " << t;
    }
}

TEST(RetimeGroundTruth, ObjectShiftedByTwelveFrames) {
    test::ScratchDir dir;
    const SampleSceneParams p = smallScene();
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({{"time_map", {{{"t", 0}, {"shift", -12}}}}}, {});
    fields["static_camera"] = true;
    const std::string project = writeProject(dir, fields);
    const Scores s = compare(dir, project, p, [&](int t) { return truthFrame(p, t, std::max(0, t - 12), t); }, "shift 12");
    EXPECT_GE(s.outsideMin, 35.0);
    EXPECT_GE(s.insideMin, 30.0);
    EXPECT_GT(s.insidePixels, 1000);
}

TEST(RetimeGroundTruth, HalfSpeedNearestMatchesHeldFrames) {
    test::ScratchDir dir;
    const SampleSceneParams p = smallScene();
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({{"time_map", {{{"t", 0}, {"speed", 0.5}}}}}, {});
    fields["static_camera"] = true;
    const std::string project = writeProject(dir, fields);
    const Scores s = compare(dir, project, p, [&](int t) { return truthFrame(p, t, std::floor(t * 0.5 + 0.5), t); },
                             "half speed, nearest");
    EXPECT_GE(s.outsideMin, 35.0);
    EXPECT_GE(s.insideMin, 30.0);
}

TEST(RetimeGroundTruth, HalfSpeedInterpolatedMatchesTrueInBetweens) {
    test::ScratchDir dir;
    const SampleSceneParams p = smallScene();
    writeScene(dir, p);
    nlohmann::json fields =
        projectWithTrueMasks({{"time_map", {{{"t", 0}, {"speed", 0.5}}}}, {"sampling", "interpolated"}}, {});
    fields["static_camera"] = true;
    const std::string project = writeProject(dir, fields);
    const Scores s = compare(dir, project, p, [&](int t) { return truthFrame(p, t, t * 0.5, t); }, "half speed, interpolated");
    EXPECT_GE(s.outsideMin, 35.0);
    EXPECT_GE(s.insideMin, 30.0);
}

TEST(RetimeGroundTruth, PanningCameraShiftedObjectIsFilledFromAlignedFrames) {
    test::ScratchDir dir;
    const SampleSceneParams p = smallScene(2.0f);
    writeScene(dir, p);
    const std::string project =
        writeProject(dir, projectWithTrueMasks({{"time_map", {{{"t", 0}, {"shift", -12}}}}}, {}));
    const Scores s = compare(dir, project, p, [&](int t) { return truthFrame(p, t, std::max(0, t - 12), t); }, "panning");
    EXPECT_GE(s.outsideMin, 35.0);
    EXPECT_GE(s.insideMin, 30.0);
    EXPECT_GT(s.insidePixels, 1000);
}

}  // namespace
}  // namespace tl::retime
