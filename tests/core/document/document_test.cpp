#include "core/document/document.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/document/mode_registry.h"
#include "support/test_support.h"

namespace tl {

namespace {

struct Blur {
    float growPx = 2.0f;
    int taps = 9;
    bool hdr = false;
    std::string name = "box";
    std::vector<float> weights{1.f, 1.f};
    enum class Anchor { Centre, Leading } anchor = Anchor::Centre;
    bool operator==(const Blur&) const = default;
};
template <class V, FieldsOf<Blur> Self>
void visitFields(V& v, Self& p) {
    v.field("grow_px", p.growPx, Range{0.f, 8.f}, "Kernel margin (px)");
    v.field("taps", p.taps, Range{1, 64});
    v.field("hdr", p.hdr);
    v.field("name", p.name);
    v.field("weights", p.weights, Range{0.f, 1.f});
    v.choice("anchor", p.anchor, {{"centre", Blur::Anchor::Centre}, {"leading", Blur::Anchor::Leading}});
}

struct Project {
    MediaRef input;
    Blur blur;
    std::vector<Blur> extra;
    bool operator==(const Project&) const = default;
};
template <class V, FieldsOf<Project> Self>
void visitFields(V& v, Self& p) {
    v.required("input", p.input);
    v.field("blur", p.blur);
    v.field("extra", p.extra);
}

std::string readError(const std::string& text) {
    auto doc = parseDocument(text, "shot.json");
    if (!doc) return doc.error().message;
    Project p;
    Status s = readFields(doc->root, p, doc->at());
    return s ? "" : s.error().message;
}

}  // namespace

TEST(Fields, RoundTripKeepsEveryValue) {
    Project p;
    p.input.path = "clip.mp4";
    p.input.colorSpace = ColorSpace::power(2.4f);
    p.blur.growPx = 3.5f;
    p.blur.anchor = Blur::Anchor::Leading;
    p.extra.push_back(Blur{});
    p.extra[0].weights = {0.25f};
    nlohmann::json j = writeFields(p);
    Project q;
    ASSERT_TRUE(readFields(j, q, JsonLocation{"x.json", ""}).ok());
    EXPECT_EQ(p, q);
}

TEST(Fields, AbsentOptionalFieldsKeepDefaults) {
    Blur b;
    ASSERT_TRUE(readFields(nlohmann::json::object(), b, JsonLocation{"x.json", ""}).ok());
    EXPECT_EQ(b, Blur{});
}

TEST(Fields, ErrorsNameFilePointerAndExpectation) {
    const std::string head = R"({"timelight": 1, "mode": "test", "input": {"path": "a.png"}, )";
    EXPECT_EQ(readError(head + R"("blur": {"grow_px": 9}})"),
              "\"shot.json\": /blur/grow_px is 9; expected 0 to 8.");
    EXPECT_EQ(readError(head + R"("blur": {"taps": 2.5}})"),
              "\"shot.json\": /blur/taps must be a whole number; found 2.5.");
    EXPECT_EQ(readError(head + R"("blur": {"hdr": "yes"}})"),
              "\"shot.json\": /blur/hdr must be true or false; found a string.");
    EXPECT_EQ(readError(head + R"("extra": [{}, {"weights": [0.5, 2]}]})"),
              "\"shot.json\": /extra/1/weights/1 is 2; expected 0 to 1.");
    EXPECT_EQ(readError(head + R"("blur": {"anchor": "middle"}})"),
              "\"shot.json\": /blur/anchor is \"middle\"; expected one of \"centre\", \"leading\".");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test"})"),
              "\"shot.json\": the document has no \"input\" field, which is required.");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test", "input": {"path": "a.png", "color_space": "adobe"}})"),
              "\"shot.json\": /input/color_space must be a colour space (\"srgb\", \"rec709\", \"linear\", \"gamma2.2\"); found \"adobe\".");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test", "input": 5})"),
              "\"shot.json\": /input must be an object; found a number.");
}

TEST(Document, MalformedJsonGivesLineAndColumn) {
    auto d = parseDocument("{\n  \"timelight\": 1,\n  \"mode\": \"x\",,\n}", "p.json");
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().message.find("\"p.json\": is not valid JSON at line 3"), std::string::npos) << d.error().message;
}

TEST(Document, FormatVersionIsChecked) {
    auto newer = parseDocument(R"({"timelight": 3, "mode": "shutter"})", "shot.json");
    ASSERT_FALSE(newer.ok());
    EXPECT_EQ(newer.error().message, "\"shot.json\" was saved by a newer timelight (format 3); this one reads formats 1–1.");
    auto none = parseDocument(R"({"mode": "shutter"})", "shot.json");
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.error().message.find("not a timelight project"), std::string::npos);
    EXPECT_FALSE(parseDocument(R"({"timelight": "1", "mode": "shutter"})", "s.json").ok());
    EXPECT_FALSE(parseDocument(R"({"timelight": 0, "mode": "shutter"})", "s.json").ok());
    EXPECT_FALSE(parseDocument(R"({"timelight": 1})", "s.json").ok());
    EXPECT_FALSE(parseDocument(R"([1, 2])", "s.json").ok());
}

TEST(Document, SaveIsAtomicAndLoadsBackWithRelativePaths) {
    test::ScratchDir dir;
    std::string path = dir.file("proj.json");
    nlohmann::json fields = {{"input", {{"path", "media/clip.mp4"}}}};
    ASSERT_TRUE(saveDocument(path, "mix", fields).ok());
    auto doc = loadDocument(path);
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    EXPECT_EQ(doc->mode, "mix");
    EXPECT_EQ(doc->resolve("media/clip.mp4"), (dir.path() / "media/clip.mp4").string());
    EXPECT_EQ(doc->resolve("/abs/x.png"), "/abs/x.png");
    EXPECT_EQ(test::listFiles(dir.path()).size(), 1u);
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    std::getline(in, first);
    EXPECT_NE(first.find("\"timelight\": 1"), std::string::npos);  // format first
}

TEST(Document, MissingAndFolderPathsAreClearErrors) {
    test::ScratchDir dir;
    auto missing = loadDocument(dir.file("nope.json"));
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("no such file"), std::string::npos);
    EXPECT_FALSE(loadDocument(dir.path().string()).ok());
}

TEST(Document, RelativeToProjectKeepsNearbyMediaRelative) {
    EXPECT_EQ(relativeToProject("/p/shots/media/a.mp4", "/p/shots/x.json"), "media/a.mp4");
    EXPECT_EQ(relativeToProject("/p/media/a.mp4", "/p/shots/x.json"), "../media/a.mp4");
    EXPECT_EQ(relativeToProject("/q/r/a.mp4", "/p/shots/x.json"), "/q/r/a.mp4");
}

TEST(MediaRef, ColourSpaceDefaultsByKind) {
    EXPECT_EQ((MediaRef{"a.exr", {}}).effectiveColorSpace(), ColorSpace::linear());
    EXPECT_EQ((MediaRef{"a.mov", {}}).effectiveColorSpace(), ColorSpace::rec709());
    EXPECT_EQ((MediaRef{"a.png", {}}).effectiveColorSpace(), ColorSpace::srgb());
    EXPECT_EQ((MediaRef{"a.png", ColorSpace::linear()}).effectiveColorSpace(), ColorSpace::linear());
}

TEST(FrameRangeParse, AcceptsRangesAndSingles) {
    auto r = parseFrameRange("10-20");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->first, 10);
    EXPECT_EQ(r->last, 20);
    EXPECT_EQ(parseFrameRange("7")->last, 7);
    EXPECT_FALSE(parseFrameRange("20-10"));
    EXPECT_FALSE(parseFrameRange("a-b"));
    EXPECT_FALSE(parseFrameRange("-3"));
}

}  // namespace tl
