#include <gtest/gtest.h>

#include <filesystem>

#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "core/io/sequence.h"
#include "mix/document.h"
#include "mix/render.h"
#include "mix/sample_clip.h"
#include "support/test_support.h"

namespace tl::mix {

namespace {

/// Write frames of a sample clip as a linear EXR sequence and a project mixing them.
std::string writeClipAndProject(const test::ScratchDir& dir, const SampleClipParams& p, nlohmann::json fields) {
    for (int f = 0; f < p.frames; ++f) {
        Image frame = renderSampleFrame(p, f, 1);
        EXPECT_TRUE(writeImage(dir.file("clip." + std::to_string(1001 + f) + ".exr"), frame).ok());
    }
    fields["input"] = {{"path", "clip.####.exr"}, {"color_space", "linear"}};
    std::string project = dir.file("mix.json");
    EXPECT_TRUE(saveDocument(project, "mix", fields).ok());
    return project;
}

Status render(const std::string& project, const std::string& out, RenderOptions o = {}) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    SilentProgress progress;
    return renderMix(RenderJob{*doc, out, o}, progress);
}

}  // namespace

TEST(MixDocument, BoxWeightsAreNormalized) {
    MixDocument d;
    d.window = 4;
    auto w = effectiveWeights(d);
    ASSERT_EQ(w.size(), 4u);
    for (float x : w) EXPECT_FLOAT_EQ(x, 0.25f);
    d.weights = {1, 3, 0, 0};
    w = effectiveWeights(d);
    EXPECT_FLOAT_EQ(w[1], 0.75f);
    d.normalize = false;
    EXPECT_FLOAT_EQ(effectiveWeights(d)[1], 3.0f);
}

TEST(MixDocument, OutputFrameCountFollowsWindowAndStep) {
    MixDocument d;
    d.window = 8;
    d.step = 8;
    EXPECT_EQ(outputFrameCount(d, 48), 6);
    EXPECT_EQ(outputFrameCount(d, 7), 0);
    d.step = 1;
    EXPECT_EQ(outputFrameCount(d, 48), 41);
    d.first = 40;
    EXPECT_EQ(outputFrameCount(d, 48), 1);
}

TEST(MixDocument, WeightCountMustMatchTheWindow) {
    auto doc = parseDocument(R"({"timelight":1,"mode":"mix","input":{"path":"a.mp4"},"window":9,"weights":[1,1,1,1,1,1,1]})",
                             "shot.json");
    ASSERT_TRUE(doc.ok());
    auto d = readMixDocument(*doc);
    ASSERT_FALSE(d.ok());
    EXPECT_EQ(d.error().message, "\"shot.json\": /weights has 7 values; the window has 9.");
    auto zero = parseDocument(R"({"timelight":1,"mode":"mix","input":{"path":"a.mp4"},"window":2,"weights":[1,-1]})", "z.json");
    EXPECT_FALSE(readMixDocument(*zero).ok());
}

TEST(MixRender, HighRateClipMixesToExactMotionBlur) {
    // A clip at 4× the rate, mixed 4 frames at a time, is the 1× clip with a 360° shutter:
    // renderSampleFrame with 4 sub-frames is that ground truth.
    test::ScratchDir dir;
    SampleClipParams high;
    high.width = 160;
    high.height = 90;
    high.frames = 48;
    SampleClipParams low = high;
    low.frames = 12;
    std::string project = writeClipAndProject(dir, high, {{"window", 4}, {"step", 4}});
    ASSERT_TRUE(render(project, dir.file("out.%04d.exr")).ok());
    for (int i : {0, 5, 11}) {
        auto out = readImage(dir.file("out." + std::string(i < 10 ? "000" : "00") + std::to_string(i) + ".exr"));
        ASSERT_TRUE(out.ok()) << out.error().message;
        Image truth = renderSampleFrame(low, i, 4);
        // Inputs and output are half: about 3 significant digits of the disc's value 4.
        EXPECT_GT(test::psnr(out->view(), truth.view(), 4.0), 60.0) << "frame " << i;
        EXPECT_IMAGES_NEAR(convert(out->view(), PixelType::Float).view(), truth.view(), 4e-3f);
    }
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.0012.exr")));
}

TEST(MixRender, StillOutputShowsTheChosenFrame) {
    test::ScratchDir dir;
    SampleClipParams p;
    p.width = 64;
    p.height = 36;
    p.frames = 8;
    std::string project = writeClipAndProject(dir, p, {{"window", 2}, {"step", 2}, {"still_frame", 3}});
    ASSERT_TRUE(render(project, dir.file("still.exr")).ok());
    auto out = readImage(dir.file("still.exr"));
    ASSERT_TRUE(out.ok());
    Image a = renderSampleFrame(p, 6), b = renderSampleFrame(p, 7);
    float expect = 0.5f * a.at<float>(10, 10, 1) + 0.5f * b.at<float>(10, 10, 1);
    EXPECT_NEAR(float(out->at<half>(10, 10, 1)), expect, 1e-3f);
}

TEST(MixRender, TooShortAClipIsAClearError) {
    test::ScratchDir dir;
    SampleClipParams p;
    p.width = 32;
    p.height = 18;
    p.frames = 4;
    std::string project = writeClipAndProject(dir, p, {{"window", 8}});
    Status s = render(project, dir.file("x.png"));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/window needs 8 input frames"), std::string::npos) << s.error().message;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(MixRender, FramesOutsideTheRenderAreAUsageError) {
    test::ScratchDir dir;
    SampleClipParams p;
    p.width = 32;
    p.height = 18;
    p.frames = 4;
    std::string project = writeClipAndProject(dir, p, {{"window", 2}, {"step", 2}});
    RenderOptions o;
    o.frames = FrameRange{5, 9};
    Status s = render(project, dir.file("o_%02d.png"), o);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
}

TEST(MixRender, CancelledMovieLeavesNoFile) {
    test::ScratchDir dir;
    SampleClipParams p;
    p.width = 64;
    p.height = 36;
    p.frames = 12;
    std::string project = writeClipAndProject(dir, p, {{"window", 2}, {"step", 1}});
    auto doc = loadDocument(project);
    ASSERT_TRUE(doc.ok());
    struct CancelAfter : Progress {
    } progress;
    progress.cancel();
    Status s = renderMix(RenderJob{*doc, dir.file("movie.mkv"), {}}, progress);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::Cancelled);
    for (auto& f : test::listFiles(dir.path())) EXPECT_EQ(f.extension().string() == ".mkv", false) << f;
}

TEST(MixRender, IsRegisteredWithADemo) {
    const ModeInfo* m = findMode("mix");
    ASSERT_NE(m, nullptr);
    EXPECT_TRUE(m->render);
    EXPECT_TRUE(m->makeDemo);
}

}  // namespace tl::mix
