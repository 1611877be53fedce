// The document, the mask cache, the order of objects, the fills' agreement and the render's
// contracts (chunks, errors), on the synthetic scene.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "core/cache/disk_cache.h"
#include "retime/composite.h"
#include "retime/document.h"
#include "retime/drag.h"
#include "retime/masks/mask_store.h"
#include "retime/reconstruct/fill.h"
#include "scene_support.h"

namespace tl::retime {
namespace {

using namespace test_scene;

SampleSceneParams tinyScene() {
    SampleSceneParams p;
    p.width = 240;
    p.height = 136;
    p.frames = 20;
    return p;
}

std::string writeProject(const test::ScratchDir& dir, nlohmann::json fields, const char* name = "shot.json") {
    const std::string path = dir.file(name);
    EXPECT_TRUE(saveDocument(path, "retime", fields).ok());
    return path;
}

Expected<RetimeDocument> parse(const std::string& text) {
    auto doc = parseDocument(text, "shot.json");
    if (!doc) return doc.error();
    return readRetimeDocument(*doc);
}

TEST(RetimeDocument, MalformedFieldsNameTheFileAndPointer) {
    auto bad = [](const std::string& objects, const std::string& rest = "") {
        auto r = parse(R"({"timelight": 1, "mode": "retime", "input": {"path": "clip.mp4"}, "objects": )" + objects + rest + "}");
        EXPECT_FALSE(r.ok());
        return r.ok() ? std::string() : r.error().message;
    };
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [1, 2, 3]}])"), "\"shot.json\": /objects/0/rect must be [x, y, w, h]; found 3 values.");
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [1, 2, 3, 4]}, {"id": "a", "rect": [1, 2, 3, 4]}])"),
              "\"shot.json\": /objects/1/id is \"a\", which another object already uses.");
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [0, 0, 4, 4], "time_map": [{"t": 5}, {"t": 5}]}])"),
              "\"shot.json\": /objects/0/time_map/1/t is not after the previous key's; key times must increase.");
    EXPECT_EQ(bad(R"([{"id": "a", "source": "b"}])"), "\"shot.json\": /objects/0/source is \"b\"; no object has that id.");
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [0, 0, 4, 4], "sampling": "cubic"}])"),
              "\"shot.json\": /objects/0/sampling is \"cubic\"; expected one of \"nearest\", \"interpolated\".");
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [0, 0, 4, 4]}])", R"(, "order": ["x"])"),
              "\"shot.json\": /order/0 is \"x\"; no object has that id.");
    EXPECT_EQ(bad(R"([])", R"(, "fills": [{"kind": "anchors"}])"),
              "\"shot.json\": /fills/0/anchors is empty; an anchor fill needs at least one anchor.");
    EXPECT_EQ(bad(R"([{"id": "a", "rect": [0, 0, 4, 4], "shutter": {"weights": [1.5]}}])"),
              "\"shot.json\": /objects/0/shutter/weights/0 is 1.5; expected 0 to 1.");
}

TEST(RetimeDocument, RoundTripsThroughJson) {
    auto d = parse(R"({"timelight": 1, "mode": "retime", "input": {"path": "clip.mp4"},
        "objects": [{"id": "a", "rect": [1, 2, 30, 40], "scribbles": [{"points": [[3, 4], [5, 6]], "erase": true}],
                     "time_map": [{"t": 0, "shift": -3, "speed": 0.5}], "shift": [{"t": 2, "x": 4, "y": -1}],
                     "lassos": [{"keys": [{"frame": 1, "points": [[0, 0], [9, 0], [9, 9]]}]}]},
                    {"id": "b", "source": "a", "sampling": "interpolated"}],
        "order": ["b", "a"], "fills": [{"kind": "patch", "offset": [3, 0], "src_frame": 2}]})");
    ASSERT_TRUE(d.ok()) << d.error().message;
    auto again = parseDocument(nlohmann::json{{"timelight", 1}, {"mode", "retime"}}.dump(), "x.json");
    ASSERT_TRUE(again.ok());
    nlohmann::json j = writeFields(*d);
    j["timelight"] = 1;
    j["mode"] = "retime";
    auto d2 = parse(j.dump());
    ASSERT_TRUE(d2.ok()) << d2.error().message;
    EXPECT_EQ(*d, *d2);
    EXPECT_EQ(compositingOrder(*d), (std::vector<int>{1, 0}));
}

TEST(RetimeCompositing, OrderDecidesWhoIsInFront) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    // Frame 2: A (disc) is at the left, B (square) at the right; B is shifted (whole pixels) onto A.
    const glm::vec2 a = sampleObjectA(p, 2), b = sampleObjectB(p, 2);
    const int sx = int(std::lround(a.x - b.x)), sy = int(std::lround(a.y - b.y));
    nlohmann::json fields = projectWithTrueMasks({}, {{"shift", {{{"t", 0}, {"x", sx}, {"y", sy}}}}});
    fields["static_camera"] = true;
    const int cx = int(a.x), cy = int(a.y);
    SilentProgress progress;
    const SampleFrame truth = renderSampleScene(p, 2, 2, 2);
    for (const char* front : {"a", "b"}) {
        fields["order"] = {front};
        auto o = openProject(writeProject(dir, fields));
        auto c = o->scene->composite(2, progress);
        ASSERT_TRUE(c.ok());
        // The centre of the disc shows the disc when A is in front, the square's (moved) pixel when B is.
        const bool aFront = std::string(front) == "a";
        for (int ch = 0; ch < 3; ++ch) {
            const float want = aFront ? truth.colour.at<float>(cx, cy, ch) : truth.colour.at<float>(cx - sx, cy - sy, ch);
            EXPECT_NEAR(c->preview.at<float>(cx, cy, ch), want, 1e-3f) << "front " << front;
        }
    }
}

TEST(RetimeCompositing, RemovedObjectLeavesAHoleThatIsFilledFromOtherFrames) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({{"removed", true}}, {});
    fields["static_camera"] = true;
    auto o = openProject(writeProject(dir, fields));
    SilentProgress progress;
    BackgroundAligner aligner(*o->scene, true);
    Image holes;
    auto f = renderFrame(*o->scene, aligner, 3, progress, &holes);
    ASSERT_TRUE(f.ok());
    const Image plate = truthFrame(p, 3, 3, 3, false, true);
    long n = 0;
    EXPECT_GE(maskedPsnr(f->view(), plate.view(), holes.view(), false, &n), 30.0);
    EXPECT_GT(n, 1000);
    // The data of the mismatch volume: the removed object's place is a mismatch, B is an object.
    auto slice = o->scene->mismatchSlice(3, 1, progress);
    ASSERT_TRUE(slice.ok());
    EXPECT_TRUE(identical(slice->mismatch.view(), holes.view()));
    const glm::vec2 b = sampleObjectB(p, 3);
    EXPECT_EQ(slice->selected.at<std::uint8_t>(int(b.x), int(b.y)), 255);
    EXPECT_EQ(slice->objects.at<std::uint8_t>(int(b.x), int(b.y)), 255);
}

TEST(RetimeFills, AnchorsWithOneTranslationEqualAPatchCopy) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    auto o = openProject(writeProject(dir, projectWithTrueMasks({}, {})));
    SilentProgress progress;
    Image region(p.width, p.height, 1, PixelType::U8);
    for (int y = 90; y < 120; ++y)
        for (int x = 60; x < 120; ++x) region.at<std::uint8_t>(x, y) = 255;
    const glm::vec2 offset(-30, 10);
    auto patch = patchFill(*o->scene, region.view(), 4, offset, ValidPixels::Background, -1, progress);
    ASSERT_TRUE(patch.ok());
    std::vector<AnchorPoint> anchors;
    for (glm::vec2 dst : {glm::vec2(62, 91), glm::vec2(118, 94), glm::vec2(90, 118), glm::vec2(70, 110)})
        anchors.push_back({dst, dst + offset, 4});
    auto D = anchorOffsets(p.width, p.height, 10, anchors, progress);
    ASSERT_TRUE(D.ok());
    EXPECT_NEAR(D->at<float>(100, 100, 0), -30.0f, 1e-5f);
    EXPECT_NEAR(D->at<float>(100, 100, 1), 10.0f, 1e-5f);
    EXPECT_NEAR(D->at<float>(100, 100, 2), -6.0f, 1e-5f);
    auto anchored = anchorFill(*o->scene, region.view(), 10, anchors, ValidPixels::Background, -1, progress);
    ASSERT_TRUE(anchored.ok());
    EXPECT_TRUE(identical(patch->filled.view(), anchored->filled.view()));
    EXPECT_IMAGES_NEAR(patch->content.view(), anchored->content.view(), 1e-5f);
    long filled = 0;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) filled += patch->filled.at<std::uint8_t>(x, y) != 0;
    EXPECT_GT(filled, 1500);  // most of the region: its source is background
}

TEST(RetimeFills, FlowPropagationMovesThePatchRegionWithTheContent) {
    test::ScratchDir dir;
    SampleSceneParams p = tinyScene();
    p.panPxPerFrame = 3.0f;  // the background moves 3 px left per frame
    writeScene(dir, p);
    auto o = openProject(writeProject(dir, projectWithTrueMasks({}, {})));
    SilentProgress progress;
    Fill f;
    f.kind = FillKind::Patch;
    f.frame = 2;
    f.last = 6;
    f.offset = {0, 0};
    f.region = {{100, 90}, {130, 90}, {130, 120}, {100, 120}};
    f.propagate = Propagation::Flow;
    auto placed = placeFill(*o->scene, f, 6, progress);
    ASSERT_TRUE(placed.ok() && placed->has_value());
    const PixelRect b = maskBounds((*placed)->region.view());
    EXPECT_NEAR(b.x0, 100 - 12, 1.5);
    EXPECT_NEAR(b.y0, 90, 1.5);
    f.propagate = Propagation::AsIs;
    auto same = placeFill(*o->scene, f, 6, progress);
    EXPECT_EQ(maskBounds((*same)->region.view()).x0, 100);
    auto none = placeFill(*o->scene, f, 7, progress);
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->has_value());
}

TEST(RetimeDrag, ADragAlongTheMotionGivesTheShiftAndSpeed) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    auto o = openProject(writeProject(dir, projectWithTrueMasks({}, {})));
    SilentProgress progress;
    const glm::vec2 v = sampleObjectB(p, 5) - sampleObjectB(p, 4);  // B: constant velocity
    const DragSample one[] = {{3, 3.0f * v}};
    auto r = retimeFromDrag(*o->scene, 1, one, progress);
    ASSERT_TRUE(r.ok()) << r.error().message;
    // The mask moves by whole pixels (8 or 9 for a true 8.8): k is exact within ~1/8.
    EXPECT_NEAR(r->key.shift, 3.0, 0.4);
    EXPECT_NEAR(r->key.speed, 1.0, 1e-9);
    const DragSample two[] = {{2, 0.0f * v}, {6, 2.0f * v}};  // 2 frames ahead after 4: ρ = 1.5
    auto r2 = retimeFromDrag(*o->scene, 1, two, progress);
    ASSERT_TRUE(r2.ok());
    EXPECT_NEAR(r2->key.shift, 0.0, 0.1);
    EXPECT_NEAR(r2->key.speed, 1.5, 0.07);
    const DragSample across[] = {{3, glm::vec2(-v.y, v.x) * 3.0f}};
    EXPECT_FALSE(retimeFromDrag(*o->scene, 1, across, progress).ok());
}

TEST(RetimeRender, FrameChunksAreBitIdenticalToTheFullRender) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({{"time_map", {{{"t", 0}, {"shift", -5}}}}}, {{"time_map", {{{"t", 0}, {"speed", 0.5}}}}});
    fields["static_camera"] = true;
    const std::string project = writeProject(dir, fields);
    ASSERT_TRUE(renderProject(project, dir.file("full_%04d.exr")).ok());
    RenderOptions o;
    o.frames = FrameRange{7, 11};
    ASSERT_TRUE(renderProject(project, dir.file("part_%04d.exr"), o).ok());
    auto full = readOutput(dir, 7, 11, "full"), part = readOutput(dir, 7, 11, "part");
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(identical(full[i].view(), part[i].view())) << "frame " << 7 + i;
    EXPECT_FALSE(test::fs::exists(dir.file("part_0006.exr")));
    EXPECT_FALSE(test::fs::exists(dir.file("part_0012.exr")));
}

TEST(RetimeMasks, SegmentFillsTheCacheAndRenderUsesIt) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    const glm::vec2 a = sampleObjectA(p, 0);
    const int r = int(kSampleDiscRadius) + 6;
    nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                             {"static_camera", true},
                             {"objects", {{{"id", "disc"}, {"rect", {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r}},
                                           {"end_frame", 8}}}}};
    const std::string project = writeProject(dir, fields);
    // Render with --no-prepare fails naming the command to run, and writes nothing.
    RenderOptions farm;
    farm.noPrepare = true;
    Status s = renderProject(project, dir.file("out_%04d.exr"), farm);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("timelight retime segment"), std::string::npos) << s.error().message;
    EXPECT_FALSE(test::fs::exists(dir.file("out_0000.exr")));

    ASSERT_TRUE(findMode("retime"));
    const ModeCommand& segment = findMode("retime")->commands.at(0);
    EXPECT_EQ(segment.name, "segment");
    SilentProgress progress;
    EXPECT_EQ(segment.run({}, progress).error().kind, ErrorKind::Usage);
    ASSERT_TRUE(segment.run({project, "--quiet"}, progress).ok());
    // Every propagated mask covers the disc: IoU with the truth (grown by the edge spread, as
    // stored) ≥ 0.9 on every frame.
    auto o = openProject(project);
    for (int f = 0; f <= 8; ++f) {
        auto m = o->masks->mask(0, f);
        ASSERT_TRUE(m.ok());
        const SampleFrame truth = renderSampleScene(p, f, f, f);
        const Image spread = spreadMask(truth.maskA.view(), PropagationParams{}.edgeSpreadPx);  // what is stored
        double inter = 0, uni = 0;
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x) {
                const bool g = (*m)->at<std::uint8_t>(x, y) > 127, t = spread.at<std::uint8_t>(x, y) > 127;
                inter += g && t;
                uni += g || t;
            }
        EXPECT_GE(inter / uni, 0.9) << "frame " << f;
    }
    auto after = o->masks->mask(0, 9);  // past end_frame: empty
    ASSERT_TRUE(after.ok());
    EXPECT_EQ(maskBounds((*after)->view()), PixelRect{});
    EXPECT_TRUE(renderProject(project, dir.file("out_%04d.exr"), farm).ok());
}

TEST(RetimeMasks, ACacheMadeForAnotherClipIsNeverUsed) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p, "clip");
    SampleSceneParams q = p;
    q.panPxPerFrame = 4;
    writeScene(dir, q, "other");
    const glm::vec2 a = sampleObjectA(p, 0);
    const int r = int(kSampleDiscRadius) + 6;
    auto fields = [&](const char* stem) {
        return nlohmann::json{{"input", {{"path", std::string(stem) + ".####.exr"}, {"color_space", "linear"}}},
                              {"static_camera", true},
                              {"objects", {{{"id", "disc"}, {"rect", {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r}}, {"end_frame", 3}}}}};
    };
    const std::string first = writeProject(dir, fields("clip"), "one.json");
    SilentProgress progress;
    ASSERT_TRUE(findMode("retime")->commands.at(0).run({first, "--quiet"}, progress).ok());
    // Another project on another clip, handed the first project's cache.
    const std::string second = writeProject(dir, fields("other"), "two.json");
    test::fs::copy(projectCacheFolder(first), projectCacheFolder(second), test::fs::copy_options::recursive);
    RenderOptions farm;
    farm.noPrepare = true;
    Status s = renderProject(second, dir.file("two_%04d.exr"), farm);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("made for another clip"), std::string::npos) << s.error().message;
    // Other settings also miss the cache.
    nlohmann::json changed = fields("clip");
    changed["propagation"] = {{"band_px", 9}};
    const std::string third = writeProject(dir, changed, "one.json");
    EXPECT_FALSE(renderProject(third, dir.file("three_%04d.exr"), farm).ok());
}

TEST(RetimeMasks, AnObjectIdNeverReachesOutsideTheCache) {
    // Ids are the user's text: "q/../../victimdir" once named cache/retime-masks-q/../../victimdir,
    // the folder beside the project, which the commit of its masks replaced (deleting it).
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    writeScene(dir, p);
    test::fs::create_directories(dir.path() / "victimdir");
    std::ofstream(dir.file("victimdir/keep.txt")) << "precious";
    const glm::vec2 a = sampleObjectA(p, 0);
    const int r = int(kSampleDiscRadius) + 6;
    const nlohmann::json rect = {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r};
    nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                             {"static_camera", true},
                             {"objects", {{{"id", "q"}, {"rect", rect}, {"end_frame", 2}},
                                          {{"id", "q/../../victimdir"}, {"rect", rect}, {"end_frame", 2}}}}};
    const std::string project = writeProject(dir, fields);
    SilentProgress progress;
    ASSERT_TRUE(findMode("retime")->commands.at(0).run({project, "--quiet"}, progress).ok());
    // The folder beside the project is untouched, and both objects' masks are in the cache under
    // names that stay inside it.
    std::ifstream kept(dir.file("victimdir/keep.txt"));
    std::string text;
    std::getline(kept, text);
    EXPECT_EQ(text, "precious");
    EXPECT_EQ(test::listFiles(dir.path() / "victimdir").size(), 1u);
    const test::fs::path cache = projectCacheFolder(project);
    EXPECT_TRUE(test::fs::is_directory(cache / "retime-masks-q"));
    std::string listing;
    for (const auto& e : test::fs::directory_iterator(cache)) listing += e.path().filename().string() + " ";
    EXPECT_TRUE(test::fs::is_directory(cache / ("retime-masks-" + pathSafeName("q/../../victimdir")))) << listing;
    for (const auto& e : test::fs::directory_iterator(cache)) {
        const std::string name = e.path().filename().string();
        EXPECT_EQ(name.find('/'), std::string::npos);
        EXPECT_NE(name.rfind("retime-masks-", 0), std::string::npos) << name;
    }
    // The render reads them back from there.
    RenderOptions farm;
    farm.noPrepare = true;
    EXPECT_TRUE(renderProject(project, dir.file("out_%04d.exr"), farm).ok());
}

TEST(RetimeRender, CoordinatesFarOutsideTheFrameAreNamedBeforeAnythingRuns) {
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();  // 240x136
    writeScene(dir, p);
    auto project = [&](nlohmann::json object, nlohmann::json fills = nlohmann::json::array()) {
        nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                                 {"static_camera", true},
                                 {"objects", {object}},
                                 {"fills", fills}};
        return writeProject(dir, fields);
    };
    const std::string far = project({{"id", "a"}, {"rect", {10, 10, 20, 90000}}, {"end_frame", 2}});
    Status s = renderProject(far, dir.file("out_%04d.exr"));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/objects/0/rect is [30, 90010], outside the 240x136 frame"), std::string::npos)
        << s.error().message;
    SilentProgress progress;
    Status seg = findMode("retime")->commands.at(0).run({far, "--quiet"}, progress);
    ASSERT_FALSE(seg.ok());
    EXPECT_NE(seg.error().message.find("/objects/0/rect "), std::string::npos) << seg.error().message;
    const std::string anchor = project({{"id", "a"}, {"rect", {10, 10, 20, 20}}, {"end_frame", 2}},
                                       {{{"kind", "anchors"}, {"anchors", {{{"dst", {5, 5}}, {"src", {-300, 5}}, {"src_frame", 1}}}}}});
    s = renderProject(anchor, dir.file("out_%04d.exr"));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/fills/0/anchors/0/src is [-300, 5]"), std::string::npos) << s.error().message;
    EXPECT_TRUE(test::listFiles(dir.path()).size() > 0);
    EXPECT_FALSE(test::fs::exists(dir.file("out_0000.exr")));
    EXPECT_FALSE(test::fs::exists(projectCacheFolder(far)));
}

TEST(RetimeDocs, TheExampleProjectInTheFormatDocRenders) {
    std::ifstream in(test::fs::path(TL_TEST_DATA_DIR).parent_path().parent_path() / "docs" / "project-format.md");
    ASSERT_TRUE(in) << "docs/project-format.md is missing";
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const auto section = text.find("## mode \"retime\"");
    ASSERT_NE(section, std::string::npos);
    const auto open = text.find("```json", section), close = text.find("```", open + 7);
    ASSERT_NE(open, std::string::npos);
    const std::string example = text.substr(open + 7, close - open - 7);
    test::ScratchDir dir;
    const SampleSceneParams p = tinyScene();
    test::fs::create_directories(dir.path() / "media");
    writeScene(dir, p, "media/crossing");
    std::ofstream(dir.file("shot.retime.json")) << example;
    auto doc = loadDocument(dir.file("shot.retime.json"));
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    auto d = readRetimeDocument(*doc);
    ASSERT_TRUE(d.ok()) << d.error().message;
    SilentProgress progress;
    ASSERT_TRUE(renderRetime(RenderJob{*doc, dir.file("out_%04d.exr"), {}}, progress).ok());
    EXPECT_TRUE(test::fs::exists(dir.file("out_0019.exr")));
}

}  // namespace
}  // namespace tl::retime

namespace tl::retime {
namespace {

using namespace test_scene;

TEST(RetimeShutter, ABoxShutterAveragesTheObjectOverItsWindowAndNaturalBlurFollowsTheSpeed) {
    test::ScratchDir dir;
    SampleSceneParams p;
    p.width = 240;
    p.height = 136;
    p.frames = 20;
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({}, {{"shutter", {{"weights", {1, 1, 1}}}}});
    fields["objects"].push_back({{"id", "fast"}, {"source", "b"}, {"time_map", {{{"t", 0}, {"speed", 2}}}},
                                 {"shutter", {{"natural_blur", true}}}});
    fields["static_camera"] = true;
    const std::string path = dir.file("shutter.json");
    ASSERT_TRUE(saveDocument(path, "retime", fields).ok());
    auto o = openProject(path);
    RetimeScene& scene = *o->scene;
    SilentProgress progress;
    auto box = scene.layer(1, 4, progress);
    ASSERT_TRUE(box.ok()) << box.error().message;
    auto fast = scene.layer(2, 3, progress);  // τ = 6, ρ = 2: samples at τ ± 0.5 → frames 6 and 7
    ASSERT_TRUE(fast.ok()) << fast.error().message;
    const Image a = box->alphaImage(), b = fast->alphaImage();
    std::vector<FramePtr> m;
    for (int f = 3; f <= 7; ++f) m.push_back(*o->masks->mask(1, f));
    double worstBox = 0, worstFast = 0, sumBox = 0;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            auto at = [&](int f) { return m[f - 3]->at<std::uint8_t>(x, y) / 255.0; };
            const double wantBox = (at(3) + at(4) + at(5)) / 3.0, wantFast = (at(6) + at(7)) / 2.0;
            worstBox = std::max(worstBox, std::abs(a.at<float>(x, y) - wantBox));
            worstFast = std::max(worstFast, std::abs(b.at<float>(x, y) - wantFast));
            sumBox += a.at<float>(x, y);
        }
    EXPECT_LT(worstBox, 1e-5);
    EXPECT_LT(worstFast, 1e-5);
    EXPECT_GT(sumBox, 1000.0);  // the object is there
}

}  // namespace
}  // namespace tl::retime

namespace tl::retime {
namespace {

using namespace test_scene;

TEST(RetimeCorrections, StrokesAndKeyframedLassosEditTheMasksOfTheirFrames) {
    test::ScratchDir dir;
    SampleSceneParams p;
    p.width = 240;
    p.height = 136;
    p.frames = 8;
    writeScene(dir, p);
    const glm::vec2 a = sampleObjectA(p, 0);
    const int r = int(kSampleDiscRadius) + 6;
    nlohmann::json fields = {
        {"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
        {"static_camera", true},
        {"objects",
         {{{"id", "disc"},
           {"rect", {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r}},
           {"end_frame", 5},
           // Frame 2: erase a horizontal band through the disc, not fed back.
           {"corrections", {{{"frame", 2}, {"feed_back", false},
                             {"stroke", {{"points", {{0, 70}, {239, 70}}}, {"width", 6}, {"erase", true}}}}}},
           // Frames 1–3: a square at the top left, moving right by 10 px per frame (not fed back:
           // the propagation would carry frame 1's square on as part of the object).
           {"lassos", {{{"feed_back", false},
                        {"keys", {{{"frame", 1}, {"points", {{150, 5}, {170, 5}, {170, 25}, {150, 25}}}},
                                  {{"frame", 3}, {"points", {{170, 5}, {190, 5}, {190, 25}, {170, 25}}}}}}}}}}}}};
    const std::string project = dir.file("corr.json");
    ASSERT_TRUE(saveDocument(project, "retime", fields).ok());
    SilentProgress progress;
    ASSERT_TRUE(findMode("retime")->commands.at(0).run({project, "--quiet"}, progress).ok());
    auto doc = loadDocument(project);
    auto d = readRetimeDocument(*doc);
    auto clip = RetimeClip::open(*doc, *d);
    auto masks = MaskSet::open(*doc, *d, **clip, true, progress);
    ASSERT_TRUE(masks.ok()) << masks.error().message;
    auto at = [&](int f, int x, int y) { return (*masks->mask(0, f))->at<std::uint8_t>(x, y); };
    EXPECT_EQ(at(0, 160, 15), 0);    // before the lasso's first key
    EXPECT_EQ(at(1, 160, 15), 255);  // its first key
    EXPECT_EQ(at(2, 175, 15), 255);  // halfway: moved by 10 px
    EXPECT_EQ(at(2, 152, 15), 0);
    EXPECT_EQ(at(3, 185, 15), 255);
    EXPECT_EQ(at(2, int(sampleObjectA(p, 2).x), 70), 0);    // the erase stroke
    EXPECT_EQ(at(2, int(sampleObjectA(p, 2).x), 60), 255);  // the disc above it

    // A fed-back correction that erases the whole disc on frame 3 leaves nothing to propagate
    // (and the frames read above are not served again from the frame cache).
    fields["objects"][0]["corrections"].push_back(
        {{"frame", 3}, {"stroke", {{"points", {{0, 68}, {239, 68}}}, {"width", 120}, {"erase", true}}}});
    ASSERT_TRUE(saveDocument(project, "retime", fields).ok());
    ASSERT_TRUE(findMode("retime")->commands.at(0).run({project, "--quiet"}, progress).ok());
    doc = loadDocument(project);
    d = readRetimeDocument(*doc);
    masks = MaskSet::open(*doc, *d, **clip, true, progress);
    ASSERT_TRUE(masks.ok()) << masks.error().message;
    EXPECT_NE(maskBounds((*masks->mask(0, 2))->view()), PixelRect{});
    EXPECT_LE(maskBounds((*masks->mask(0, 3))->view()).y1, 26);  // only the lasso's square is left
    for (int f = 4; f <= 5; ++f) EXPECT_EQ(maskBounds((*masks->mask(0, f))->view()), PixelRect{}) << "frame " << f;
}

/// The inode of a file (0 when it cannot be read): a frame taken from an older cache entry is
/// a hard link to its file there, the same inode.
ino_t inodeOf(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

/// Every mask of object 0 of a segmented project, by input frame.
std::vector<Image> storedMasks(const std::string& project, int frames) {
    std::vector<Image> out;
    SilentProgress progress;
    auto doc = loadDocument(project);
    auto d = readRetimeDocument(*doc);
    auto clip = RetimeClip::open(*doc, *d);
    auto masks = MaskSet::open(*doc, *d, **clip, true, progress);
    EXPECT_TRUE(masks.ok()) << masks.error().message;
    if (!masks) return out;
    for (int f = 0; f < frames; ++f) out.push_back((*masks->mask(0, f))->clone());
    return out;
}

TEST(RetimePropagation, AMaskThatIsAThinLineAcrossAWideFrameIsPropagated) {
    // A long thin correction stroke fed back leaves the object a line: its crop is 18:1, too thin
    // for the flow unless it grows across.
    SampleSceneParams p;
    p.width = 1920;
    p.height = 1080;
    p.frames = 2;
    const Image f0 = renderSampleScene(p, 0, 0, 0).colour, f1 = renderSampleScene(p, 1, 1, 1).colour;
    Image line(p.width, p.height, 1, PixelType::U8);
    for (int y = 9; y < 15; ++y)
        for (int x = 20; x < 960; ++x) line.at<std::uint8_t>(x, y) = 255;
    auto prop = makeFlowPropagator({});
    ASSERT_TRUE(prop->start(f0.view(), line.view()).ok());
    SilentProgress quiet;
    auto next = prop->next(f1.view(), quiet);
    ASSERT_TRUE(next.ok()) << next.error().message;
    EXPECT_EQ(next->width(), p.width);
}

TEST(RetimeCorrections, ACorrectionResumesFromItsFrameAndGivesTheMasksOfAFullPropagation) {
    test::ScratchDir dir;
    SampleSceneParams p;
    p.width = 240;
    p.height = 136;
    p.frames = 10;
    writeScene(dir, p);
    const glm::vec2 a = sampleObjectA(p, 0);
    const int r = int(kSampleDiscRadius) + 6;
    nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                             {"static_camera", true},
                             {"objects", {{{"id", "disc"}, {"rect", {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r}}}}}};
    const std::string project = dir.file("resume.json");
    ASSERT_TRUE(saveDocument(project, "retime", fields).ok());
    const ModeCommand& segment = findMode("retime")->commands.at(0);
    SilentProgress progress;
    ASSERT_TRUE(segment.run({project, "--quiet"}, progress).ok());
    const std::string entry = (projectCacheFolder(project) / maskKind("disc")).string();
    const std::vector<Image> before = storedMasks(project, p.frames);
    auto inodeAt = [&](int f) {
        char b[32];
        std::snprintf(b, sizeof b, "/%06d.png", f);
        return inodeOf(entry + b);
    };
    std::vector<ino_t> first;
    for (int f = 0; f < p.frames; ++f) first.push_back(inodeAt(f));
    ASSERT_NE(first[3], 0u);

    // A fed-back correction on frame 6 erases the disc's top: the propagation goes on from what
    // is left (the colour models and state of frames 0–5 restored from the older entry).
    const float top = sampleObjectA(p, 6).y - 16;
    fields["objects"][0]["corrections"] = {
        {{"frame", 6}, {"stroke", {{"points", {{0, top}, {239, top}}}, {"width", 16}, {"erase", true}}}}};
    ASSERT_TRUE(saveDocument(project, "retime", fields).ok());
    ASSERT_TRUE(segment.run({project, "--quiet"}, progress).ok());
    const std::vector<Image> resumed = storedMasks(project, p.frames);
    for (int f = 0; f < 6; ++f) {
        EXPECT_EQ(inodeAt(f), first[std::size_t(f)]) << "frame " << f << " is taken from the older masks, not made again";
        EXPECT_TRUE(identical(resumed[std::size_t(f)].view(), before[std::size_t(f)].view())) << "frame " << f;
    }
    for (int f = 6; f < p.frames; ++f) EXPECT_NE(inodeAt(f), first[std::size_t(f)]) << "frame " << f;
    EXPECT_FALSE(identical(resumed[6].view(), before[6].view()));
    EXPECT_NE(maskBounds(resumed[9].view()), PixelRect{}) << "the rest of the disc is carried on";

    // Propagating every frame again (--force) gives the resumed masks bit for bit.
    ASSERT_TRUE(segment.run({project, "--force", "--quiet"}, progress).ok());
    const std::vector<Image> full = storedMasks(project, p.frames);
    for (int f = 0; f < p.frames; ++f) {
        EXPECT_TRUE(identical(full[std::size_t(f)].view(), resumed[std::size_t(f)].view())) << "frame " << f;
        EXPECT_NE(inodeAt(f), first[std::size_t(f)]) << "frame " << f << " was made again";
    }

    // A damaged state is never used: a second correction, on frame 7, propagates from the start
    // since the state after frame 6 is damaged.
    const std::string state = entry + "/state-000006.zst";
    ASSERT_TRUE(test::fs::exists(state));
    {
        std::FILE* f = std::fopen(state.c_str(), "r+b");
        ASSERT_NE(f, nullptr);
        std::fseek(f, 20, SEEK_SET);
        std::fputc(0x5a, f);
        std::fputc(0xa5, f);
        std::fclose(f);
    }
    std::vector<ino_t> forced;
    for (int f = 0; f < p.frames; ++f) forced.push_back(inodeAt(f));
    fields["objects"][0]["corrections"].push_back(
        {{"frame", 7}, {"stroke", {{"points", {{0, 68}, {239, 68}}}, {"width", 120}, {"erase", true}}}});
    ASSERT_TRUE(saveDocument(project, "retime", fields).ok());
    ASSERT_TRUE(segment.run({project, "--quiet"}, progress).ok());
    const std::vector<Image> again = storedMasks(project, p.frames);
    for (int f = 0; f < 7; ++f) {
        EXPECT_NE(inodeAt(f), forced[std::size_t(f)]) << "frame " << f << " was made again";
        EXPECT_TRUE(identical(again[std::size_t(f)].view(), full[std::size_t(f)].view())) << "frame " << f;
    }
    for (int f = 7; f < p.frames; ++f) EXPECT_EQ(maskBounds(again[std::size_t(f)].view()), PixelRect{}) << "frame " << f;
}

}  // namespace
}  // namespace tl::retime

namespace tl::retime {
namespace {

using namespace test_scene;

TEST(RetimeShutter, APanningCameraSumsTheWindowWhereTheSceneIsInTheOutputFrame) {
    test::ScratchDir dir;
    SampleSceneParams p;
    p.width = 320;
    p.height = 180;
    p.frames = 12;
    p.panPxPerFrame = 4.0f;
    writeScene(dir, p);
    nlohmann::json fields = projectWithTrueMasks({{"shutter", {{"weights", {1, 1, 1}}}}}, nlohmann::json::object());
    const std::string path = dir.file("pan.json");
    ASSERT_TRUE(saveDocument(path, "retime", fields).ok());
    auto o = openProject(path);
    BackgroundAligner aligner(*o->scene, false);
    o->scene->setAligner(&aligner);
    SilentProgress progress;
    const int t = 4;
    auto layer = o->scene->layer(0, t, progress);
    ASSERT_TRUE(layer.ok()) << layer.error().message;
    const Image alpha = layer->alphaImage();
    // The truth: the camera of frame t seeing the disc at times t − 1, t, t + 1 (B left out).
    std::vector<SampleFrame> truth;
    for (int j = t - 1; j <= t + 1; ++j) truth.push_back(renderSampleScene(p, t, j, j, true, false));
    double alphaError = 0, alphaSum = 0, unalignedError = 0;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            double want = 0, unaligned = 0;
            for (int j = 0; j < 3; ++j) {
                want += truth[j].maskA.at<std::uint8_t>(x, y) / 255.0 / 3.0;
                unaligned += (*o->masks->mask(0, t - 1 + j))->at<std::uint8_t>(x, y) / 255.0 / 3.0;
            }
            alphaError += std::abs(alpha.at<float>(x, y) - want);
            unalignedError += std::abs(unaligned - want);
            alphaSum += want;
        }
    // Relative L1 error of the summed alpha; the unaligned sum is smeared by the pan (4 px a frame).
    std::printf("alpha error: aligned %.4f, unaligned %.4f (relative L1)\n", alphaError / alphaSum,
                unalignedError / alphaSum);
    EXPECT_LT(alphaError / alphaSum, 0.02);
    EXPECT_GT(unalignedError / alphaSum, 0.1);
}

}  // namespace
}  // namespace tl::retime
