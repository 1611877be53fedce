// Rendering shutter documents: exact reproduction, time shifts, box means, the ffmpeg tmix
// oracle, --frames chunks, spatial shutters, the rolling shutter, errors, the demo.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "gpu/select.h"
#include "shutter/coefficients.h"
#include "shutter/document.h"
#include "shutter/full_exposure.h"
#include "shutter/presets.h"
#include "shutter/render.h"
#include "shutter/sample_clip.h"
#include "shutter_test_support.h"
#include "temporal/shutter_function.h"

namespace tl::shutter {
namespace {

namespace fs = std::filesystem;
using namespace tl::shutter::test;

nlohmann::json project(const std::string& clip, int window, std::vector<float> weights) {
    return {{"input", {{"path", clip}, {"color_space", "linear"}}},
            {"window", window},
            {"default_shutter", {{"weights", weights}}}};
}

Image readOut(const std::string& path) {
    auto img = readImage(path);
    EXPECT_TRUE(img) << path;
    return img ? convert(img->view(), PixelType::Float) : Image();
}

Image halfRounded(const Image& f) { return convert(convert(f.view(), PixelType::Half).view(), PixelType::Float); }

/// The largest difference over row y between a render and the pattern clip's frame (as half).
double rowErrorAgainstFrame(const Image& out, int w, int h, int y, int frame) {
    Image f = halfRounded(patternFrame(w, h, frame));
    double e = 0;
    for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) e = std::max(e, double(std::abs(out.at<float>(x, y, c) - f.at<float>(x, y, c))));
    return e;
}

TEST(ShutterRender, DeltaAtZeroReproducesTheInputExactly) {
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 48, 32, 24);
    auto p = writeProject(dir, project(clip, 16, temporal::deltaShutter(0, 16).weights));
    ASSERT_TRUE(render(p, dir.file("out_%03d.exr")));
    for (int i : {0, 5, 8}) {
        Image out = readOut(dir.file("out_" + std::string(i < 10 ? "00" : "0") + std::to_string(i) + ".exr"));
        EXPECT_TRUE(identical(out.view(), halfRounded(patternFrame(48, 32, i)).view())) << i;
    }
}

TEST(ShutterRender, DeltaAtFifteenShiftsByFifteenFrames) {
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 48, 32, 24);
    auto p = writeProject(dir, project(clip, 16, temporal::deltaShutter(15, 16).weights));
    ASSERT_TRUE(render(p, dir.file("out_%03d.exr")));
    for (int i : {0, 3, 8}) {
        Image out = readOut(dir.file("out_00" + std::to_string(i) + ".exr"));
        EXPECT_TRUE(identical(out.view(), halfRounded(patternFrame(48, 32, i + 15)).view())) << i;
    }
}

TEST(ShutterRender, BoxIsTheMeanOfItsFrames) {
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 40, 24, 30);
    for (int n : {5, 12}) {  // direct sum, and the running sum over time (n ≥ 8)
        auto p = writeProject(dir, project(clip, n, std::vector<float>(static_cast<std::size_t>(n), 1.f)));
        ASSERT_TRUE(render(p, dir.file("box" + std::to_string(n) + "_%03d.exr")));
        for (int i : {0, 7, 18 - n + 12 - 12}) {
            Image out = readOut(dir.file("box" + std::to_string(n) + "_" + (i < 10 ? "00" : "0") + std::to_string(i) + ".exr"));
            Image mean(40, 24, 3, PixelType::Float);
            for (int k = 0; k < n; ++k) {
                Image f = halfRounded(patternFrame(40, 24, i + k));
                for (int y = 0; y < 24; ++y)
                    for (int x = 0; x < 40; ++x)
                        for (int c = 0; c < 3; ++c) mean.at<float>(x, y, c) += f.at<float>(x, y, c) / n;
            }
            EXPECT_IMAGES_NEAR(out.view(), mean.view(), 2.5e-4f);  // the EXR output is half
        }
    }
}

bool haveFfmpeg() { return std::system("ffmpeg -version > /dev/null 2>&1") == 0; }

TEST(ShutterRender, BoxMatchesFfmpegTmix) {
    if (!haveFfmpeg()) GTEST_SKIP() << "no ffmpeg binary";
    tl::test::ScratchDir dir;
    const int w = 64, h = 40, frames = 30;
    for (int f = 0; f < frames; ++f) {  // 8-bit PNGs; tagged linear so both average the same codes
        Image img = convert(patternFrame(w, h, f).view(), PixelType::U8);
        char name[64];
        std::snprintf(name, sizeof name, "in_%03d.png", f);
        ASSERT_TRUE(writeImage(dir.file(name), img));
    }
    for (int n : {4, 8}) {
        auto p = writeProject(dir, project("in_%03d.png", n, std::vector<float>(static_cast<std::size_t>(n), 1.f)));
        ASSERT_TRUE(render(p, dir.file("tl" + std::to_string(n) + "_%03d.exr")));
        std::string cmd = "ffmpeg -loglevel error -y -start_number 0 -i " + dir.file("in_%03d.png") + " -vf tmix=frames=" +
                          std::to_string(n) + " -pix_fmt rgb24 -start_number 0 " + dir.file("ff" + std::to_string(n) + "_%03d.png");
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        double worst = 0;
        for (int t = 0; t + n <= frames; ++t) {
            char a[64], b[64];
            std::snprintf(a, sizeof a, "tl%d_%03d.exr", n, t);
            std::snprintf(b, sizeof b, "ff%d_%03d.png", n, t + n - 1);  // tmix: the previous n frames
            Image ours = readOut(dir.file(a)), theirs = readOut(dir.file(b));
            ASSERT_EQ(ours.width(), theirs.width());
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, double(std::abs(ours.at<float>(x, y, c) - theirs.at<float>(x, y, c))));
        }
        EXPECT_LE(worst, 1.0 / 255 + 1e-6) << "tmix frames=" << n;
    }
}

TEST(ShutterRender, FrameChunksAreBitIdentical) {
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 48, 32, 40);
    auto fields = project(clip, 12, std::vector<float>(12, 1.f));  // box: the running-sum path
    fields["output"] = {{"step", 2}};
    auto p = writeProject(dir, fields);
    ASSERT_TRUE(render(p, dir.file("all_%03d.exr")));
    RenderOptions a, b;
    a.frames = FrameRange{0, 6};
    b.frames = FrameRange{7, 14};
    ASSERT_TRUE(render(p, dir.file("chunk_%03d.exr"), a));
    ASSERT_TRUE(render(p, dir.file("chunk_%03d.exr"), b));
    // And a spatially varying project (LUT path, keyframed annotation).
    auto spatial = project(clip, 12, temporal::deltaShutter(0, 12).weights);
    spatial["shutters"] = nlohmann::json::parse(R"([{"weights": [1,1,1,1,1,1,1,1,0,0,0,0], "annotations": [
        {"kind": "scribble", "width": 6, "keys": [{"t": 0, "points": [[30, 0], [30, 32]]}, {"t": 20, "points": [[40, 0], [40, 32]]}]}]}])");
    spatial["output"] = {{"step", 2}};
    auto q = writeProject(dir, spatial, "spatial.json");
    ASSERT_TRUE(render(q, dir.file("sall_%03d.exr")));
    ASSERT_TRUE(render(q, dir.file("schunk_%03d.exr"), a));
    ASSERT_TRUE(render(q, dir.file("schunk_%03d.exr"), b));
    for (int i = 0; i <= 14; ++i) {
        char n[32];
        std::snprintf(n, sizeof n, "_%03d.exr", i);
        EXPECT_TRUE(identical(readOut(dir.file(std::string("all") + n)).view(), readOut(dir.file(std::string("chunk") + n)).view())) << i;
        EXPECT_TRUE(identical(readOut(dir.file(std::string("sall") + n)).view(), readOut(dir.file(std::string("schunk") + n)).view())) << i;
    }
}

TEST(ShutterCoefficients, LeftSharpRightBoxFromTwoScribbles) {
    const int w = 160, h = 40;
    ShutterDocument d;
    d.window = 8;
    d.defaultShutter.weights = temporal::deltaShutter(0, 8).weights;
    Shutter sharp, blur;
    sharp.weights = temporal::deltaShutter(0, 8).weights;
    blur.weights = temporal::boxShutter(8).weights;
    Annotation left, right;
    left.influenceRadius = kInfiniteRadius;
    right.influenceRadius = kInfiniteRadius;
    AnnotationKey kl, kr;
    kl.points = {{20, 5}, {20, 35}};
    kr.points = {{140, 5}, {140, 35}};
    left.keys = {kl};
    right.keys = {kr};
    sharp.annotations = {left};
    blur.annotations = {right};
    d.shutters = {sharp, blur};
    SilentProgress progress;
    solvers::DiffusionParams dp;
    dp.converged = true;
    auto map = computeCoefficients(activeShapes(d, 0, w, h), w, h, false, dp, progress);
    ASSERT_TRUE(map) << map.error().message;
    // Shutters far from the boundary: the scribbles' own, exactly on them.
    EXPECT_FLOAT_EQ(map->at(20, 20)[1], 1.f);
    EXPECT_FLOAT_EQ(map->at(140, 20)[2], 1.f);
    EXPECT_FLOAT_EQ(map->at(20, 20)[0], 0.f);  // infinite radii: no default constraints
    // A monotone transition across the middle.
    float prev = 0.f;
    for (int x = 20; x <= 140; x += 4) {
        float c = map->at(x, 20)[2];
        EXPECT_GE(c, prev - 1e-4f) << x;
        prev = c;
    }
    EXPECT_NEAR(map->at(80, 20)[2], 0.5f, 0.02f);
    for (int x = 0; x < w; x += 7) {
        float s = map->at(x, 7)[0] + map->at(x, 7)[1] + map->at(x, 7)[2];
        EXPECT_NEAR(s, 1.f, 1e-5f);
    }
    // The interpolated shutters there: a delta on the left, the box on the right, a box of ~4.5 between.
    temporal::ShutterSet set(std::vector<temporal::ShutterFunction>{{d.defaultShutter.weights}, {sharp.weights}, {blur.weights}});
    std::vector<float> q(8);
    set.interpolate(std::span<const float>(map->at(10, 20), 3), q);
    EXPECT_EQ(q, sharp.weights);
    set.interpolate(std::span<const float>(map->at(150, 20), 3), q);
    EXPECT_EQ(q, blur.weights);
    double e = set.interpolate(std::span<const float>(map->at(80, 20), 3), q);
    EXPECT_NEAR(e, 4.5, 0.2);
    // Default radius: far pixels are the default's constraints.
    d.shutters[0].annotations[0].influenceRadius = 0.05;  // 8.2 px
    d.shutters[1].annotations[0].influenceRadius = 0.05;
    auto m2 = computeCoefficients(activeShapes(d, 0, w, h), w, h, false, dp, progress);
    ASSERT_TRUE(m2);
    EXPECT_FLOAT_EQ(m2->at(80, 20)[0], 1.f);
    EXPECT_FLOAT_EQ(m2->at(20, 20)[1], 1.f);
    // Aggregation: half-resolution maps.
    auto m3 = computeCoefficients(activeShapes(d, 0, w, h), w, h, true, dp, progress);
    ASSERT_TRUE(m3);
    EXPECT_EQ(m3->width, 80);
    EXPECT_EQ(m3->height, 20);
    EXPECT_FLOAT_EQ(m3->at(10, 10)[1], 1.f);
}

TEST(ShutterCoefficients, DiffuseOnlyWhenAnnotationsChange) {
    ShutterDocument d;
    d.window = 4;
    d.defaultShutter.weights = {1, 1, 1, 1};
    Shutter s;
    s.weights = {1, 0, 0, 0};
    Annotation still, moving;
    AnnotationKey k;
    k.points = {{5, 5}, {20, 5}};
    still.keys = {k};
    s.annotations = {still};
    d.shutters = {s};
    CoefficientCache cache;
    SilentProgress progress;
    for (int t = 0; t < 5; ++t) ASSERT_TRUE(cache.get(activeShapes(d, t, 32, 16), 32, 16, false, {}, progress));
    EXPECT_EQ(cache.solves(), 1);
    AnnotationKey k2 = k;
    k2.t = 10;
    k2.position = {10, 0};
    d.shutters[0].annotations[0].keys.push_back(k2);
    for (int t = 0; t < 5; ++t) ASSERT_TRUE(cache.get(activeShapes(d, t, 32, 16), 32, 16, false, {}, progress));
    EXPECT_EQ(cache.solves(), 1 + 4);  // t = 0 equals the static shape; 1…4 move
}

TEST(ShutterRender, RollingShutterFromTwoShutters) {
    tl::test::ScratchDir dir;
    const int w = 48, h = 33, W = 9;
    auto clip = writeExrClip(dir, w, h, 20);
    auto setup = presetSetup(*findPreset("rolling-shutter"), w, h, W);
    ASSERT_TRUE(setup) << setup.error().message;
    auto fields = project(clip, W, temporal::deltaShutter(0, W).weights);
    fields.update(*setup);
    fields["interpolation"] = {{"method", "exact"}};
    fields["diffusion"] = {{"converged", true}};
    auto p = writeProject(dir, fields);
    ASSERT_TRUE(render(p, dir.file("roll_%03d.exr")));
    Image out = readOut(dir.file("roll_002.exr"));
    // Row 0 is input frame 2, the last row frame 2 + 8, rows between move through time.
    auto rowError = [&](int y, int frame) { return rowErrorAgainstFrame(out, w, h, y, frame); };
    EXPECT_LT(rowError(0, 2), 1e-6);
    EXPECT_LT(rowError(h - 1, 10), 1e-6);
    EXPECT_LT(rowError(h / 2, 6), 0.06);  // the middle row sees the middle of the window
    EXPECT_GT(rowError(h / 2, 2), 0.1);
}

TEST(ShutterSetupCommand, WritesARollingShutterProjectForTheClip) {
    tl::test::ScratchDir dir;
    const int w = 48, h = 33;
    auto clip = writeExrClip(dir, w, h, 20);
    const ModeInfo* mode = findMode("shutter");
    ASSERT_NE(mode, nullptr);
    const ModeCommand* setup = nullptr;
    for (const auto& c : mode->commands)
        if (c.name == "setup") setup = &c;
    ASSERT_NE(setup, nullptr);
    SilentProgress progress;
    const std::string project = dir.file("roll.shutter.json");
    Status st = setup->run({"rolling-shutter", dir.file(clip), "-o", project, "--window", "9"}, progress);
    ASSERT_TRUE(st) << st.error().message;
    auto loaded = loadDocument(project);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_EQ(loaded->root["input"]["path"], clip);  // relative to the project
    auto d = readShutterDocument(*loaded);
    ASSERT_TRUE(d) << d.error().message;
    ASSERT_EQ(d->shutters.size(), 2u);
    EXPECT_EQ(d->window, 9);
    EXPECT_FLOAT_EQ(d->shutters[1].annotations[0].keys[0].points[1][0], float(w));
    EXPECT_FLOAT_EQ(d->shutters[1].annotations[0].keys[0].points[1][1], float(h));
    // It renders: row 0 sees output frame 2's first frame, the last row its last, with defaults.
    ASSERT_TRUE(render(project, dir.file("roll_%03d.exr")));
    Image out = readOut(dir.file("roll_002.exr"));
    auto rowError = [&](int y, int frame) { return rowErrorAgainstFrame(out, w, h, y, frame); };
    EXPECT_LT(rowError(0, 2), 1e-6);
    EXPECT_LT(rowError(h - 1, 10), 1e-6);
    EXPECT_LT(rowError(h / 2, 6), 0.02);  // row 16 of 0…32: exactly half way, frame 2 + 4
    // Refusals: an existing project, a preset that is not a set-up, a window longer than the
    // clip, no output, a bad window.
    EXPECT_FALSE(setup->run({"rolling-shutter", dir.file(clip), "-o", project}, progress));
    Status notSetup = setup->run({"box", dir.file(clip), "-o", dir.file("b.json")}, progress);
    ASSERT_FALSE(notSetup);
    EXPECT_NE(notSetup.error().message.find("not a set-up (set-ups: rolling-shutter)"), std::string::npos) << notSetup.error().message;
    Status tooLong = setup->run({"rolling-shutter", dir.file(clip), "-o", dir.file("c.json"), "--window", "64"}, progress);
    ASSERT_FALSE(tooLong);
    EXPECT_NE(tooLong.error().message.find("fewer than the window of 64"), std::string::npos) << tooLong.error().message;
    EXPECT_EQ(setup->run({"rolling-shutter", dir.file(clip)}, progress).error().kind, ErrorKind::Usage);
    EXPECT_EQ(setup->run({"rolling-shutter", dir.file(clip), "-o", dir.file("d.json"), "--window", "0"}, progress).error().kind,
              ErrorKind::Usage);
    EXPECT_FALSE(fs::exists(dir.file("b.json")) || fs::exists(dir.file("c.json")) || fs::exists(dir.file("d.json")));
}

TEST(ShutterRender, MalformedOrMissingInputWritesNothing) {
    tl::test::ScratchDir dir;
    std::ofstream(dir.file("bad.json")) << R"({"timelight": 1, "mode": "shutter", "input": {"path": "clip.####.exr"},
        "window": 4, "shutters": [{"weights": [1, 0, 0]}]})";
    auto s = render(dir.file("bad.json"), dir.file("o.png"));
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().message, "\"" + dir.file("bad.json") + "\": /shutters/0/weights has 3 values; the window holds 4 frames.");
    auto p = writeProject(dir, project("missing.####.exr", 4, {1, 1, 1, 1}));
    EXPECT_FALSE(render(p, dir.file("o.png")));
    auto clip = writeExrClip(dir, 16, 8, 5);
    auto q = writeProject(dir, project(clip, 8, std::vector<float>(8, 1.f)), "short.json");
    auto e = render(q, dir.file("o.png"));
    ASSERT_FALSE(e);
    EXPECT_NE(e.error().message.find("/window is 8 frames"), std::string::npos) << e.error().message;
    EXPECT_TRUE(tl::test::listFiles(dir.path()).size() == 3 + 5) << "nothing written";
}

TEST(ShutterRender, AnnotationPointsFarOutsideTheFrameAreRefusedBeforeRendering) {
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 16, 8, 6);
    auto fields = project(clip, 4, std::vector<float>(4, 1.f));
    auto lasso = [](double y) {
        return nlohmann::json{{"kind", "lasso"}, {"keys", {{{"t", 0}, {"points", {{0, 0}, {8, 0}, {8, y}}}}}}};
    };
    // One frame size of margin: y = 16 on an 8-pixel-high frame is accepted (it renders).
    fields["shutters"] = {{{"weights", {1, 0, 0, 0}}, {"annotations", {lasso(16)}}}};
    ASSERT_TRUE(render(writeProject(dir, fields, "edge.json"), dir.file("edge.exr")));
    const std::size_t files = tl::test::listFiles(dir.path()).size();
    fields["shutters"] = {{{"weights", {1, 0, 0, 0}}, {"annotations", {lasso(468118)}}}};
    auto e = render(writeProject(dir, fields, "far.json"), dir.file("far.exr"));
    ASSERT_FALSE(e);
    EXPECT_NE(e.error().message.find("/shutters/0/annotations/0/keys/0/points/2 is [8, 468118], outside the 16x8 frame"),
              std::string::npos)
        << e.error().message;
    EXPECT_EQ(tl::test::listFiles(dir.path()).size(), files + 1) << "only the project was written";
}

TEST(ShutterRender, FullExposurePreparationIsCachedAndWarns) {
    FullExposure f;
    f.fullyExposed = false;
    f.shutterAngle = 180;
    EXPECT_EQ(inBetweenFrames(f), 1);
    EXPECT_FALSE(fullExposureWarning(f).empty());
    f.shutterAngle = 45;
    EXPECT_EQ(inBetweenFrames(f), 7);
    EXPECT_TRUE(fullExposureWarning(f).empty());
    f.inBetween = 2;
    EXPECT_EQ(inBetweenFrames(f), 2);
    tl::test::ScratchDir dir;
    const int w = 96, h = 64;
    auto clip = writeExrClip(dir, w, h, 4);
    auto fields = project(clip, 4, temporal::deltaShutter(0, 4).weights);
    fields["source"] = {{"fully_exposed", false}, {"shutter_angle", 90}, {"fps", 24}};  // k = 3
    auto p = writeProject(dir, fields);
    RenderOptions no;
    no.noPrepare = true;
    EXPECT_FALSE(render(p, dir.file("a_%03d.exr"), no));  // not prepared yet
    auto made = render(p, dir.file("a_%03d.exr"));
    ASSERT_TRUE(made) << made.error().message;
    // 4 frames → 3·4 + 1 = 13 prepared; window 4 → 10 outputs; a delta gives the prepared frames:
    // output 4 is input frame 1 itself, output 2 the in-between halfway from 0 to 1.
    EXPECT_TRUE(fs::exists(dir.file("a_009.exr")));
    EXPECT_FALSE(fs::exists(dir.file("a_010.exr")));
    Image o4 = readOut(dir.file("a_004.exr"));
    EXPECT_TRUE(identical(o4.view(), halfRounded(patternFrame(w, h, 1)).view()));
    Image o2 = readOut(dir.file("a_002.exr"));
    // Halfway, the texture has moved 1 px (it moves 2 px a frame): closer to that than to either end.
    Image halfway(w, h, 3, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) halfway.at<float>(x, y, c) = tl::test::noiseSample(7 + c, ((x - 1) % w + w) % w, y, c, 0.05f, 0.6f);
    auto inner = [&](const Image& a) { return Image::copyOf(a.view().crop(8, h / 2 + 6, w - 16, h / 2 - 8)); };
    double mid = tl::test::psnr(inner(o2).view(), inner(halfway).view());
    EXPECT_GT(mid, tl::test::psnr(inner(o2).view(), inner(patternFrame(w, h, 0)).view()) + 3) << mid;
    EXPECT_GT(mid, tl::test::psnr(inner(o2).view(), inner(patternFrame(w, h, 1)).view()) + 3) << mid;
    ASSERT_TRUE(render(p, dir.file("b_%03d.exr"), no));  // cached now
    EXPECT_TRUE(identical(readOut(dir.file("b_002.exr")).view(), o2.view()));
}

TEST(ShutterRender, TheDocumentedExampleRenders) {
    // The example project of docs/project-format.md, section mode "shutter", extracted and rendered.
    std::ifstream in(fs::path(TL_TEST_DATA_DIR).parent_path().parent_path() / "docs" / "project-format.md");
    ASSERT_TRUE(in);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    auto at = text.find("## mode \"shutter\"");
    ASSERT_NE(at, std::string::npos);
    auto start = text.find("```json\n", at);
    ASSERT_NE(start, std::string::npos);
    auto end = text.find("```", start + 8);
    auto next = text.find("\n## ", at + 5);
    ASSERT_TRUE(next == std::string::npos || start < next) << "the example lies in the section";
    std::string json = text.substr(start + 8, end - start - 8);
    tl::test::ScratchDir dir;
    std::ofstream(dir.file("example.shutter.json")) << json;
    auto doc = loadDocument(dir.file("example.shutter.json"));
    ASSERT_TRUE(doc) << doc.error().message;
    auto d = readShutterDocument(*doc);
    ASSERT_TRUE(d) << d.error().message;
    // Its input: the demo clip's frames.
    ShutterClipParams p;
    fs::create_directories(dir.path() / "media");
    for (int f = 0; f < 40; ++f) {
        char name[64];
        std::snprintf(name, sizeof name, "media/speeds.%04d.exr", 1001 + f);
        ASSERT_TRUE(writeImage(dir.file(name), convert(renderShutterClipFrame(p, f).view(), PixelType::Half)));
    }
    ASSERT_TRUE(render(dir.file("example.shutter.json"), dir.file("example.png")));
    EXPECT_TRUE(fs::exists(dir.file("example.png")));
}

TEST(ShutterRender, DemoRendersSharpAndLongExposureRegions) {
    tl::test::ScratchDir dir;
    SilentProgress progress;
    auto demo = makeShutterDemo(dir.path(), progress);
    ASSERT_TRUE(demo) << demo.error().message;
    ASSERT_EQ(demo->size(), 1u);
    ASSERT_TRUE(render((*demo)[0].project, dir.file("demo_%03d.exr")));
    ShutterClipParams p;
    const int t = 6 * 8;  // output 6
    Image out = readOut(dir.file("demo_006.exr"));
    Image sharp = halfRounded(renderShutterClipFrame(p, t));
    Image mean(p.width, p.height, 3, PixelType::Float);
    for (int k = 0; k < 16; ++k) {
        Image f = halfRounded(renderShutterClipFrame(p, t + k));
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x)
                for (int c = 0; c < 3; ++c) mean.at<float>(x, y, c) += f.at<float>(x, y, c) / 16;
    }
    // Left third (away from the echo scribble, top rows): sharp; right edge: the long exposure.
    auto near = [&](const Image& ref, int x0, int x1, int y0, int y1) {
        double worst = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(out.at<float>(x, y, c) - ref.at<float>(x, y, c))));
        return worst;
    };
    EXPECT_LT(near(sharp, 0, 60, 0, 80), 2e-3);
    EXPECT_LT(near(mean, 240, 320, 0, 180), 2e-3);
}

}  // namespace
}  // namespace tl::shutter

namespace tl::shutter {
namespace {

TEST(ShutterRender, GpuRenderMatchesTheCpu) {
    auto ctx = gpu::acquire(gpu::GpuChoice::OSMesa, false);
    if (!ctx) GTEST_SKIP() << "no OpenGL 4.3 context: " << ctx.error().message;
    tl::test::ScratchDir dir;
    auto clip = writeExrClip(dir, 64, 40, 20);
    auto fields = nlohmann::json::parse(R"({"window": 8, "output": {"step": 3},
        "default_shutter": {"preset": "delta-first"},
        "shutters": [{"preset": "box", "annotations": [{"kind": "lasso", "influence_radius": 0.3,
            "keys": [{"t": 0, "points": [[40, 0], [64, 0], [64, 40], [40, 40]]}, {"t": 12, "position": [-10, 0]}]}]},
          {"preset": "delta-last", "annotations": [{"kind": "scribble", "width": 6, "keys": [{"t": 0, "points": [[5, 35], [30, 35]]}]}]}],
        "interpolation": {"method": "exact"}})");
    fields["input"] = {{"path", clip}, {"color_space", "linear"}};
    auto p = test::writeProject(dir, fields);
    RenderOptions cpu, gpuo;
    gpuo.gpu = "osmesa";
    ASSERT_TRUE(test::render(p, dir.file("cpu_%03d.exr"), cpu));
    auto s = test::render(p, dir.file("gpu_%03d.exr"), gpuo);
    ASSERT_TRUE(s) << s.error().message;
    for (int i = 0; i < 5; ++i) {
        char n[32];
        std::snprintf(n, sizeof n, "_%03d.exr", i);
        EXPECT_IMAGES_NEAR(readOut(dir.file(std::string("gpu") + n)).view(), readOut(dir.file(std::string("cpu") + n)).view(), 1e-3f);
    }
}

}  // namespace
}  // namespace tl::shutter
