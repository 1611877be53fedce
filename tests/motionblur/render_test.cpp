#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/cache/disk_cache.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "motionblur/document.h"
#include "motionblur/effects.h"
#include "motionblur/render.h"
#include "motionblur/sample_photo.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace fs = std::filesystem;

namespace {

Status renderFile(const std::string& project, const std::string& out) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    SilentProgress progress;
    return renderMotionBlur(RenderJob{*doc, out, {}}, progress);
}

std::string readMessage(const std::string& json) {
    auto doc = parseDocument(json, "shot.json");
    if (!doc) return doc.error().message;
    auto d = readMotionBlurDocument(*doc);
    return d ? std::string("ok") : d.error().message;
}

void writeSamplePhoto(const std::string& path) {
    Image linear = renderSamplePhoto(640, 360);
    encodeInPlace(linear.view(), ColorSpace::srgb());
    ASSERT_TRUE(writeImage(path, convert(linear.view(), PixelType::U8)).ok());
}

/// The ```json block of the `## mode "motionblur"` section of docs/project-format.md.
std::string docExample() {
    std::ifstream f(fs::path(TL_TEST_DATA_DIR).parent_path().parent_path() / "docs" / "project-format.md");
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    std::size_t sec = text.find("## mode \"motionblur\"");
    if (sec == std::string::npos) return "";
    std::size_t next = text.find("\n## ", sec + 5);
    std::size_t a = text.find("```json\n", sec);
    if (a == std::string::npos || (next != std::string::npos && a > next)) return "";
    a += 8;
    std::size_t b = text.find("```", a);
    return text.substr(a, b - a);
}

}  // namespace

TEST(MotionBlurDocument, RoundTripsThroughJson) {
    auto doc = parseDocument(R"({"timelight":1,"mode":"motionblur","photo":{"path":"p.png"},"rect":[1,2,30,40],
        "scribbles":[{"label":"layer2","points":[[3,4],[5,6]]}],
        "objects":[{"id":"a","layer":2,"at":[4,5],"motion":{"type":"path","path":[[0,0],[5,5],[9,2]],"curve":true,"anchor":"end"},
                    "harris":true}],
        "background":{"motion":{"type":"field","segments":[{"from":[1,1],"to":[9,1],"brush":[[2,2],[3,3]]}],"integration":"straight"}},
        "camera":"panning","follow":"a","hdr":[{"rect":[0,0,5,5],"threshold":0.9}],"mirror":{"from":[0,10],"to":[10,10]}})",
                             "shot.json");
    ASSERT_TRUE(doc.ok());
    auto d = readMotionBlurDocument(*doc);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->scribbles[0].label, 2);
    EXPECT_EQ(d->objects[0].motion.anchor, Anchor::End);
    EXPECT_EQ(d->background.motion.integration, Integration::Straight);
    EXPECT_FLOAT_EQ(d->hdr[0].exponent, 2.0f);
    nlohmann::json j = writeFields(*d);
    j["timelight"] = 1;
    j["mode"] = "motionblur";
    auto again = parseDocument(j.dump(), "again.json");
    ASSERT_TRUE(again.ok());
    auto d2 = readMotionBlurDocument(*again);
    ASSERT_TRUE(d2.ok()) << d2.error().message;
    EXPECT_TRUE(*d == *d2);
}

TEST(MotionBlurDocument, MalformedFieldsAreClearErrors) {
    const std::string head = R"({"timelight":1,"mode":"motionblur","photo":{"path":"p.png"},)";
    EXPECT_EQ(readMessage(head + R"("rect":[1,2,3]})"),
              "\"shot.json\": /rect has 3 values; a rectangle is [x0, y0, x1, y1].");
    EXPECT_EQ(readMessage(head + R"("rect":[0,0,9,9],"scribbles":[{"label":"layer5","points":[[1,1],[2,2]]}]})"),
              "\"shot.json\": /scribbles/0/label is \"layer5\"; expected one of \"background\", \"layer1\", \"layer2\", "
              "\"layer3\", \"layer4\".");
    EXPECT_EQ(readMessage(head + R"("rect":[0,0,9,9],"objects":[{"id":"a","motion":{"type":"vector"}}]})"),
              "\"shot.json\": /objects/0/motion is a \"vector\" motion without a \"vector\" [dx, dy].");
    EXPECT_EQ(readMessage(head + R"("rect":[0,0,9,9],"objects":[{"id":"a"},{"id":"a"}]})"),
              "\"shot.json\": /objects/1/id is \"a\", which another object already uses.");
    EXPECT_EQ(readMessage(head + R"("rect":[0,0,9,9],"objects":[{"id":"a"}],"order":["b"]})"),
              "\"shot.json\": /order/0 is \"b\", which names no object.");
    EXPECT_EQ(readMessage(head + R"("psf":{"grow_px":9}})"), "\"shot.json\": /psf/grow_px is 9; expected 0 to 8.");
    EXPECT_EQ(readMessage(head + R"("objects":[{"id":"a","layer":5}]})"),
              "\"shot.json\": /objects/0/layer is 5; expected 1 to 4.");
    EXPECT_EQ(readMessage(head + R"("rect":[0,0,9,9],"objects":[{"id":"a","mirror_of":"b"},{"id":"b"}]})"),
              "\"shot.json\": /objects/0/mirror_of needs a \"mirror\" axis in the document.");
    EXPECT_EQ(readMessage(head + R"("background":{"motion":{"type":"path","path":[[1,1]]}}})"),
              "\"shot.json\": /background/motion/path has 1 points; a path motion needs 2 or more.");
    EXPECT_EQ(readMessage(head + R"("objects":[{"id":"a"}]})"),
              "\"shot.json\": /objects name objects, but nothing defines the layers: give a \"rect\", \"scribbles\" or "
              "\"masks\".");
    EXPECT_EQ(readMessage(R"({"timelight":1,"mode":"motionblur"})"),
              "\"shot.json\": the document has no \"photo\" field, which is required.");
}

TEST(MotionBlurRender, MissingPhotoIsAClearErrorAndWritesNothing) {
    test::ScratchDir dir;
    std::string project = dir.file("shot.json");
    ASSERT_TRUE(saveDocument(project, "motionblur", {{"photo", {{"path", "nowhere.png"}}}}).ok());
    Status s = renderFile(project, dir.file("out.png"));
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::BadInput);
    EXPECT_NE(s.error().message.find("nowhere.png"), std::string::npos) << s.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
}

TEST(MotionBlurRender, AnObjectPointOffItsLayerIsAClearError) {
    test::ScratchDir dir;
    writeSamplePhoto(dir.file("street.png"));
    std::string project = dir.file("shot.json");
    ASSERT_TRUE(saveDocument(project, "motionblur",
                             {{"photo", {{"path", "street.png"}}},
                              {"rect", {130, 150, 420, 310}},
                              {"objects", {{{"id", "car"}, {"layer", 1}, {"at", {20, 20}}}}}})
                    .ok());
    Status s = renderFile(project, dir.file("out.png"));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/objects/0/at"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("is not on layer 1"), std::string::npos) << s.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
}

TEST(MotionBlurRender, AMovieOutputIsAUsageError) {
    test::ScratchDir dir;
    writeSamplePhoto(dir.file("street.png"));
    std::string project = dir.file("shot.json");
    ASSERT_TRUE(saveDocument(project, "motionblur", {{"photo", {{"path", "street.png"}}}}).ok());
    Status s = renderFile(project, dir.file("out.mp4"));
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
}

TEST(MotionBlurRender, TheDocumentedExampleRenders) {
    std::string example = docExample();
    ASSERT_FALSE(example.empty()) << "docs/project-format.md has no json example in its motionblur section";
    test::ScratchDir dir;
    writeSamplePhoto(dir.file("street.png"));
    {
        std::ofstream f(dir.file("example.json"));
        f << example;
    }
    ASSERT_TRUE(renderFile(dir.file("example.json"), dir.file("example.png")).ok());
    auto out = readImage(dir.file("example.png"));
    auto in = readImage(dir.file("street.png"));
    ASSERT_TRUE(out.ok() && in.ok());
    EXPECT_EQ(out->width(), 640);
    EXPECT_EQ(out->height(), 360);
    // The sky far from the objects is untouched; the car's body is smeared.
    Image a = convert(out->view(), PixelType::Float), b = convert(in->view(), PixelType::Float);
    EXPECT_NEAR(a.at<float>(20, 20, 2), b.at<float>(20, 20, 2), 2e-3f);
    double change = 0;
    for (int y = 205; y < 268; ++y)
        for (int x = 140; x < 400; ++x) change += std::abs(a.at<float>(x, y, 0) - b.at<float>(x, y, 0));
    change /= (63.0 * 260.0);
    EXPECT_GT(change, 0.02);
}

TEST(MotionBlurRender, IsRegisteredWithADemoThatRenders) {
    const ModeInfo* m = findMode("motionblur");
    ASSERT_NE(m, nullptr);
    test::ScratchDir dir;
    SilentProgress progress;
    auto projects = m->makeDemo(dir.path(), progress);
    ASSERT_TRUE(projects.ok()) << projects.error().message;
    ASSERT_EQ(projects->size(), 2u);
    for (const DemoProject& p : *projects) {
        Status s = renderFile(p.project, dir.file(p.output));
        ASSERT_TRUE(s.ok()) << s.error().message;
        EXPECT_TRUE(fs::exists(dir.file(p.output)));
        fs::copy_file(dir.file(p.output), std::string(TL_BINARY_DIR) + "/" + p.output, fs::copy_options::overwrite_existing);
    }
}

TEST(Hdr, ExpandsClippedValuesInItsRegionsOnly) {
    EXPECT_FLOAT_EQ(hdrExpand(0.5f, 0.98f, 2.0f), 0.5f);
    EXPECT_FLOAT_EQ(hdrExpand(0.98f, 0.98f, 2.0f), 0.98f);
    EXPECT_NEAR(hdrExpand(0.99f, 0.98f, 2.0f), 0.98f * 1.5f * 1.5f, 1e-5f);
    EXPECT_NEAR(hdrExpand(1.0f, 0.98f, 2.0f), 3.92f, 1e-5f);
    EXPECT_NEAR(hdrExpand(1.0f, 0.9f, 3.0f), 7.2f, 1e-4f);
    Image enc(4, 1, 3, PixelType::Float);
    float vals[4] = {0.5f, 0.99f, 1.0f, 1.0f};
    for (int x = 0; x < 4; ++x)
        for (int c = 0; c < 3; ++c) enc.at<float>(x, 0, c) = vals[x];
    HdrBox box{{0, 0, 3, 1}, 0.98f, 2.0f};
    Image lin = linearizeWithHdr(enc.view(), ColorSpace::linear(), std::span<const HdrBox>(&box, 1));
    EXPECT_FLOAT_EQ(lin.at<float>(0, 0, 0), 0.5f);
    EXPECT_NEAR(lin.at<float>(1, 0, 1), 2.205f, 1e-5f);
    EXPECT_NEAR(lin.at<float>(2, 0, 2), 3.92f, 1e-5f);
    EXPECT_FLOAT_EQ(lin.at<float>(3, 0, 0), 1.0f);  // outside the box
    // sRGB: the threshold applies to the encoded value; the gain to the linear one.
    Image srgb = linearizeWithHdr(enc.view(), ColorSpace::srgb(), std::span<const HdrBox>(&box, 1));
    EXPECT_NEAR(srgb.at<float>(1, 0, 0), srgbToLinear(0.99f) * 2.205f / 0.99f, 1e-5f);
    EXPECT_NEAR(srgb.at<float>(2, 0, 0), 3.92f, 1e-5f);
}

TEST(Hdr, AClippedLightKeepsItsBrightnessThroughTheBlur) {
    // A 3 × 3 clipped light on black moving 30 px: without HDR its trail peaks at about 3/31 of
    // the light; with the expansion the trail carries 3.92× that.
    Image photo(64, 16, 3, PixelType::Float);
    for (int y = 6; y < 9; ++y)
        for (int x = 30; x < 33; ++x)
            for (int c = 0; c < 3; ++c) photo.at<float>(x, y, c) = 1.0f;
    MotionBlurDocument d;
    d.background.motion.type = MotionType::Vector;
    d.background.motion.vector = {30, 0};
    SilentProgress progress;
    JsonLocation at{"t.json", ""};
    auto plain = renderPhoto(d, photo.view(), ColorSpace::linear(), {}, at, progress);
    d.hdr.push_back({{28, 4, 36, 12}});
    auto hdr = renderPhoto(d, photo.view(), ColorSpace::linear(), {}, at, progress);
    ASSERT_TRUE(plain.ok() && hdr.ok());
    EXPECT_NEAR(hdr->at<float>(25, 7, 0) / plain->at<float>(25, 7, 0), 3.92f, 1e-3f);
    EXPECT_NEAR(plain->at<float>(25, 7, 0), 3.0f / 30.0f, 1e-3f);
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST(MotionBlurRender, KeepsTheLayersInTheProjectCacheUntilTheSegmentationChanges) {
    test::ScratchDir dir;
    writeSamplePhoto(dir.file("street.png"));
    nlohmann::json doc = {{"photo", {{"path", "street.png"}}},
                          {"rect", {130, 150, 420, 310}},
                          {"objects", {{{"id", "car"}, {"layer", 1}, {"motion", {{"type", "vector"}, {"vector", {30, 0}}}}}}}};
    std::string project = dir.file("shot.json");
    ASSERT_TRUE(saveDocument(project, "motionblur", doc).ok());
    ASSERT_TRUE(renderFile(project, dir.file("a.png")).ok());
    fs::path entryFolder = dir.path() / "shot.cache" / "motionblur-layers";
    ASSERT_TRUE(fs::exists(entryFolder)) << "no cache entry";
    auto doc1 = loadDocument(project);
    auto d1 = readMotionBlurDocument(*doc1);
    auto entry = findCacheEntry(dir.path() / "shot.cache", "motionblur-layers", labelsCacheKey(*d1, *doc1));
    ASSERT_TRUE(entry.has_value());
    // A cached render is the same render.
    ASSERT_TRUE(renderFile(project, dir.file("b.png")).ok());
    auto a = readImage(dir.file("a.png")), b = readImage(dir.file("b.png"));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(identical(a->view(), b->view()));
    // A motion change keeps the key; a scribble changes it.
    doc["objects"][0]["motion"]["vector"] = {50, 0};
    ASSERT_TRUE(saveDocument(project, "motionblur", doc).ok());
    auto doc2 = loadDocument(project);
    EXPECT_EQ(labelsCacheKey(*readMotionBlurDocument(*doc2), *doc2).hex(), labelsCacheKey(*d1, *doc1).hex());
    doc["scribbles"] = {{{"label", "background"}, {"points", {{140, 160}, {410, 160}}}}};
    ASSERT_TRUE(saveDocument(project, "motionblur", doc).ok());
    auto doc3 = loadDocument(project);
    EXPECT_NE(labelsCacheKey(*readMotionBlurDocument(*doc3), *doc3).hex(), labelsCacheKey(*d1, *doc1).hex());
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST(MotionBlurRender, NonFinitePhotoSamplesDoNotSpread) {
    // One NaN and one +Inf pixel in a float photo: they count as 0 and the blur stays finite.
    Image photo = test::noiseImage(2, 64, 32, 3, PixelType::Float, 0.0f, 1.0f);
    photo.at<float>(20, 10, 0) = std::nanf("");
    photo.at<float>(40, 20, 2) = std::numeric_limits<float>::infinity();
    MotionBlurDocument d;
    d.background.motion.type = MotionType::Vector;
    d.background.motion.vector = {12, 0};
    SilentProgress progress;
    auto out = renderPhoto(d, photo.view(), ColorSpace::linear(), {}, JsonLocation{"t.json", ""}, progress);
    ASSERT_TRUE(out.ok());
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(out->at<float>(x, y, c))) << x << "," << y;
    photo.at<float>(20, 10, 0) = 0.0f;
    photo.at<float>(40, 20, 2) = 0.0f;
    auto clean = renderPhoto(d, photo.view(), ColorSpace::linear(), {}, JsonLocation{"t.json", ""}, progress);
    EXPECT_TRUE(identical(out->view(), clean->view()));
}

}  // namespace tl::motionblur
