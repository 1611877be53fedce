#include "core/document/document.h"
#include "core/document/pointer_text.h"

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
    // A value quoted in a message keeps it one line (found by the motionblur_project fuzz target).
    EXPECT_EQ(readError(head + R"("blur": {"anchor": "mid\ndle"}})"),
              "\"shot.json\": /blur/anchor is \"mid\\ndle\"; expected one of \"centre\", \"leading\".");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test"})"),
              "\"shot.json\": the document has no \"input\" field, which is required.");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test", "input": {"path": "a.png", "color_space": "adobe"}})"),
              "\"shot.json\": /input/color_space must be a colour space (\"srgb\", \"rec709\", \"linear\", \"gamma2.2\"); found \"adobe\".");
    EXPECT_EQ(readError(R"({"timelight": 1, "mode": "test", "input": 5})"),
              "\"shot.json\": /input must be an object; found a number.");
}

namespace {
struct Timing {
    std::optional<double> fps;
    std::optional<int> count;
    int frames = 1;
    float gain = 1.0f;
    bool operator==(const Timing&) const = default;
};
template <class V, FieldsOf<Timing> Self>
void visitFields(V& v, Self& t) {
    v.field("fps", t.fps, Range{0.001, 1000.0});
    v.field("count", t.count, Range{1, 1000});
    v.field("frames", t.frames);
    v.field("gain", t.gain);
}
std::string timingError(const std::string& fields) {
    auto doc = parseDocument(R"({"timelight": 1, "mode": "x", )" + fields + "}", "t.json");
    if (!doc) return doc.error().message;
    Timing t;
    Status s = readFields(doc->root, t, doc->at());
    return s ? "" : s.error().message;
}
}  // namespace

TEST(Fields, OptionalFieldsKeepTheirRange) {
    EXPECT_EQ(timingError(R"("fps": 24, "count": 3)"), "");
    EXPECT_EQ(timingError(R"("fps": 0)"), "\"t.json\": /fps is 0; expected 0.001 to 1000.");
    EXPECT_EQ(timingError(R"("fps": -24)"), "\"t.json\": /fps is -24; expected 0.001 to 1000.");
    EXPECT_EQ(timingError(R"("count": -1)"), "\"t.json\": /count is -1; expected 1 to 1000.");
    EXPECT_EQ(timingError(R"("fps": null)"), "");  // null: the default
}

TEST(Fields, AValueWithoutARangeMustFitItsType) {
    EXPECT_NE(timingError(R"("frames": 4294967297)").find("/frames is 4294967297; expected -2147483648 to 2147483647"),
              std::string::npos);
    EXPECT_NE(timingError(R"("gain": 1e300)").find("/gain is 1e+300"), std::string::npos) << timingError(R"("gain": 1e300)");
}

TEST(Document, StrictParsingRefusesDuplicatesDepthAndOverflowWithTheirPointer) {
    auto err = [](const std::string& text) {
        auto doc = parseDocument(text, "s.json");
        return doc ? std::string() : doc.error().message;
    };
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "a": {"b": 1, "b": 2}})"),
              "\"s.json\": /a/b is given twice; a key may appear once in an object.");
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "a/b": [0, {"~k": 1, "~k": 1}]})"),
              "\"s.json\": /a~1b/1/~0k is given twice; a key may appear once in an object.");
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "w": [1, 2, 1e309]})"),
              "\"s.json\": /w/2 is 1e309, beyond the range of numbers a project may hold (about ±1.8e308).");
    const std::string deep = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
    EXPECT_NE(err(R"({"timelight": 1, "mode": "x", "d": )" + deep + "}").find("deeper than 256 levels"), std::string::npos);
    const std::string fits = std::string(kMaxJsonDepth - 1, '[') + std::string(kMaxJsonDepth - 1, ']');
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "d": )" + fits.substr(1, fits.size() - 2) + "}"), "");
    // The same key in two objects is no duplicate.
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "a": {"k": 1}, "b": {"k": 1}})"), "");
}

TEST(Document, QuotedValuesAreShortWhateverTheirSize) {
    EXPECT_EQ(jsonExcerpt(nlohmann::json::parse("[[[[1]]]]")), "[[[...]]]");
    EXPECT_LE(jsonExcerpt(nlohmann::json(std::string(100000, 'x'))).size(), 80u);
    nlohmann::json many = nlohmann::json::array();
    for (int i = 0; i < 10000; ++i) many.push_back(i);
    const std::string e = jsonExcerpt(many);
    EXPECT_LE(e.size(), 80u);
    EXPECT_EQ(e.rfind("[0,1,2", 0), 0u) << e;
    // A cut never splits a UTF-8 character, which made dump() throw (the shutter_project fuzz
    // target): U+AAAA is 3 bytes, from byte 59 to 61.
    const std::string wide = std::string(59, 'x') + "\uAAAA" + std::string(20, 'y');
    const std::string cut = jsonExcerpt(nlohmann::json::parse("\"" + wide + "\""));
    EXPECT_EQ(cut, "\"" + std::string(59, 'x') + "\"...");
    EXPECT_EQ(pointerInMessage("/" + std::string(59, 'k') + "\u00e9\u00e9"), "/" + std::string(59, 'k') + "\u00e9...");
}

TEST(Document, AKeyWithANewlineOrOfAnyLengthKeepsTheMessageOneShortLine) {
    // Found by the mix_project fuzz target (tests/corpus/mix_project/): a key "s\nput" split the
    // one-line error in two.
    auto err = [](const std::string& text) { return parseDocument(text, "s.json").error().message; };
    EXPECT_EQ(err(R"({"timelight": 1, "mode": "x", "s\nput": {"a\u0001": 1e309}})"),
              "\"s.json\": /s\\nput/a\\u0001 is 1e309, beyond the range of numbers a project may hold (about ±1.8e308).");
    const std::string key(5000, 'k');
    const std::string longKey = err(R"({"timelight": 1, "mode": "x", ")" + key + R"(": 1, ")" + key + R"(": 2})");
    EXPECT_EQ(longKey, "\"s.json\": /" + key.substr(0, 60) + "... is given twice; a key may appear once in an object.");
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
