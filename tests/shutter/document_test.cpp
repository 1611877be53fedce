// The shutter document: fields, validation errors, presets, keyframed annotations.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <glm/geometric.hpp>

#include "core/geometry/polyline.h"
#include "shutter/document.h"
#include "shutter/presets.h"
#include "support/test_support.h"

namespace tl::shutter {
namespace {

nlohmann::json minimal() { return {{"input", {{"path", "clip.####.exr"}}}, {"window", 4}}; }

Expected<ShutterDocument> parse(const nlohmann::json& j) { return parseShutterDocument(j, JsonLocation{"shot.json", ""}); }

std::string errorOf(const nlohmann::json& j) {
    auto d = parse(j);
    return d ? std::string("(no error)") : d.error().message;
}

TEST(ShutterDocument, DefaultsAndRoundTrip) {
    auto d = parse(minimal());
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_EQ(d->window, 4);
    EXPECT_EQ(d->defaultShutter.weights, (std::vector<float>{1, 1, 1, 1}));  // a box by default
    EXPECT_TRUE(d->normalize);
    EXPECT_EQ(d->interpolation.iterations, 9);
    EXPECT_EQ(d->interpolation.method, temporal::InterpolationMethod::Lut);
    EXPECT_TRUE(d->source.fullyExposed);
    nlohmann::json j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"name": "a", "weights": [1, 0, 0, 0], "annotations": [
        {"kind": "lasso", "influence_radius": "infinite", "keys": [{"t": 0, "points": [[0, 0], [10, 0], [10, 10]]}]}]}])");
    auto a = parse(j);
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_TRUE(a->shutters[0].annotations[0].infinite());
    nlohmann::json saved = shutterDocumentJson(*a);
    EXPECT_EQ(saved["shutters"][0]["annotations"][0]["influence_radius"], "infinite");
    auto b = parse(saved);
    ASSERT_TRUE(b) << b.error().message;
    EXPECT_EQ(shutterDocumentJson(*b), saved);
}

TEST(ShutterDocument, MalformedFieldsNameTheirPointer) {
    auto j = minimal();
    j["default_shutter"] = {{"weights", {1, 0, 0}}};
    EXPECT_EQ(errorOf(j), "\"shot.json\": /default_shutter/weights has 3 values; the window holds 4 frames.");
    j = minimal();
    j["default_shutter"] = {{"weights", {1, 0, 2, 0}}};
    EXPECT_EQ(errorOf(j), "\"shot.json\": /default_shutter/weights/2 is 2; expected 0 to 1.");
    j = minimal();
    j["window"] = 0;
    EXPECT_EQ(errorOf(j), "\"shot.json\": /window is 0; expected 1 to 1024.");
    j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"weights": [1, 1, 1, 1], "annotations": [
        {"kind": "lasso", "keys": [{"t": 0, "points": [[0, 0], [1, 1]]}]}]}])");
    EXPECT_EQ(errorOf(j), "\"shot.json\": /shutters/0/annotations/0/keys/0/points must hold at least 3 points for a lasso.");
    j["shutters"][0]["annotations"][0]["influence_radius"] = "wide";
    EXPECT_NE(errorOf(j).find("/shutters/0/annotations/0/influence_radius is \"wide\""), std::string::npos) << errorOf(j);
    j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"weights": [1, 1, 1, 1], "annotations": [
        {"kind": "spray", "keys": [{"t": 0, "points": [[0, 0]]}]}]}])");
    EXPECT_NE(errorOf(j).find("/shutters/0/annotations/0/kind is \"spray\""), std::string::npos) << errorOf(j);
    j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"weights": [1, 1, 1, 1], "annotations": [
        {"keys": [{"t": 5, "points": [[0, 0]]}, {"t": 5}]}]}])");
    EXPECT_EQ(errorOf(j), "\"shot.json\": /shutters/0/annotations/0/keys/1/t must be later than the previous key's.");
    j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"preset": "no-such-preset"}])");
    EXPECT_NE(errorOf(j).find("/shutters/0/preset names no preset"), std::string::npos) << errorOf(j);
    j = minimal();
    j["shutters"] = nlohmann::json::parse(R"([{"name": "x"}])");
    EXPECT_EQ(errorOf(j), "\"shot.json\": /shutters/0/weights has 0 values; the window holds 4 frames.");
    j = minimal();
    j["output"] = nlohmann::json::parse(R"({"frames": [0, 8, 4]})");
    EXPECT_EQ(errorOf(j), "\"shot.json\": /output/frames/2 must be larger than the previous frame (M is increasing).");
    j = minimal();
    j["default_shutter"] = nlohmann::json::parse(R"({"annotations": [{"keys": [{"t": 0, "points": [[0, 0]]}]}]})");
    EXPECT_NE(errorOf(j).find("/default_shutter/annotations must be empty"), std::string::npos);
    j = minimal();
    j.erase("input");
    EXPECT_EQ(errorOf(j), "\"shot.json\": the document has no \"input\" field, which is required.");
}

TEST(ShutterDocument, OutputMapping) {
    auto j = minimal();
    j["window"] = 8;
    j["output"] = {{"first", 2}, {"step", 8}};
    auto d = parse(j);
    ASSERT_TRUE(d);
    EXPECT_EQ(outputFrameCount(*d, 48), 5);  // t = 2, 10, 18, 26, 34 (34 + 8 ≤ 48)
    EXPECT_EQ(outputToInput(*d, 3), 26);
    d->output.count = 2;
    EXPECT_EQ(outputFrameCount(*d, 48), 2);
    d->output.frames = {0, 5, 40, 41};
    EXPECT_EQ(outputFrameCount(*d, 48), 3);
    EXPECT_EQ(outputToInput(*d, 1), 5);
    EXPECT_EQ(outputFrameCount(*d, 7), 0);
}

TEST(Presets, EveryPresetLoadsAndFitsAnyWindow) {
    auto all = listPresets();
    ASSERT_TRUE(all) << all.error().message;
    std::set<std::string> names;
    for (const auto& p : *all) names.insert(p.name);
    for (const char* n : {"delta-first", "delta-middle", "delta-last", "box", "box-8", "cinema-180", "cinema-45", "ramp-open",
                          "ramp-close", "triangle", "stutter", "echo", "strobe", "rolling-shutter"})
        EXPECT_TRUE(names.count(n)) << n;
    for (const auto& p : *all) {
        if (p.generator == "setup") continue;
        for (int W : {1, 8, 16, 64}) {
            auto s = generateShutter(p, W);
            ASSERT_TRUE(s) << p.name << ": " << s.error().message;
            ASSERT_EQ(s->window(), W);
            EXPECT_GT(s->exposure(), 0.0) << p.name;
            for (float w : s->weights) EXPECT_TRUE(w >= 0.f && w <= 1.f) << p.name;
            EXPECT_FALSE(p.label.empty());
        }
    }
    auto get = [](const char* n, int W) { return generateShutter(*findPreset(n), W)->weights; };
    EXPECT_EQ(get("cinema-180", 16), temporal::boxShutter(8, 16).weights);
    EXPECT_EQ(get("cinema-45", 16), temporal::boxShutter(2, 16).weights);
    EXPECT_EQ(get("delta-last", 16), temporal::deltaShutter(15, 16).weights);
    EXPECT_EQ(get("stutter", 9), (std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
    EXPECT_EQ(get("echo", 9), (std::vector<float>{1, 0, 0, 0, 0.5f, 0, 0, 0, 0.25f}));
    EXPECT_EQ(get("strobe", 8), (std::vector<float>{1, 1, 0, 0, 1, 1, 0, 0}));
    EXPECT_EQ(get("ramp-open", 4), (std::vector<float>{0.25f, 0.5f, 0.75f, 1.f}));
    EXPECT_EQ(get("ramp-close", 4), (std::vector<float>{1.f, 0.75f, 0.5f, 0.25f}));
    auto rolling = presetSetup(*findPreset("rolling-shutter"), 64, 32, 8);
    ASSERT_TRUE(rolling) << rolling.error().message;
    auto doc = minimal();
    doc["window"] = 8;
    doc.update(*rolling);
    auto d = parse(doc);
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_EQ(d->shutters.size(), 2u);
    EXPECT_EQ(d->shutters[1].weights, temporal::deltaShutter(7, 8).weights);
    EXPECT_FLOAT_EQ(d->shutters[1].annotations[0].keys[0].points[0][1], 32.f);
}

TEST(Presets, ASetUpAppliesToADocumentAndIsNotAShuttersWeights) {
    auto rolling = findPreset("rolling-shutter");
    ASSERT_TRUE(rolling) << rolling.error().message;
    // Applied: the default and two shutters, points in pixels of the frame, weights for the window.
    nlohmann::json fields = minimal();
    fields["window"] = 16;
    fields["shutters"] = {{{"preset", "box"}}};  // replaced
    ASSERT_TRUE(applySetup(fields, *rolling, 480, 270));
    auto d = parse(fields);
    ASSERT_TRUE(d) << d.error().message;
    ASSERT_EQ(d->shutters.size(), 2u);
    EXPECT_EQ(d->shutters[0].weights, temporal::deltaShutter(0, 16).weights);
    EXPECT_EQ(d->shutters[1].weights, temporal::deltaShutter(15, 16).weights);
    EXPECT_EQ(d->shutters[1].annotations[0].keys[0].points, (std::vector<std::vector<float>>{{0.f, 270.f}, {480.f, 270.f}}));
    EXPECT_TRUE(d->shutters[0].annotations[0].infinite());
    EXPECT_TRUE(d->diffusion.converged);  // the document's default: what the rolling shutter needs
    // Named as one shutter's preset it is refused, saying what it is and what to do.
    nlohmann::json wrong = minimal();
    wrong["default_shutter"] = {{"preset", "rolling-shutter"}};
    const std::string e = errorOf(wrong);
    EXPECT_NE(e.find("/default_shutter/preset"), std::string::npos) << e;
    EXPECT_NE(e.find("is a set-up"), std::string::npos) << e;
    EXPECT_NE(e.find("timelight shutter setup rolling-shutter"), std::string::npos) << e;
    EXPECT_FALSE(generateShutter(*rolling, 8));
    // A weights preset is not a set-up.
    auto box = presetSetup(*findPreset("box"), 64, 32, 8);
    ASSERT_FALSE(box);
    EXPECT_NE(box.error().message.find("not a set-up"), std::string::npos) << box.error().message;
    // Malformed set-ups name the field.
    auto bad = [&](nlohmann::json setup) {
        Preset p = *rolling;
        p.setup = std::move(setup);
        auto r = presetSetup(p, 64, 32, 8);
        return r ? std::string("(no error)") : r.error().message;
    };
    nlohmann::json s = rolling->setup;
    s["shutters"][1]["annotations"][0]["keys"][0]["points"][1] = {1.0};
    EXPECT_NE(bad(s).find("setup.shutters[1].annotations[0].keys[0].points[1] must be a pair [u, v]"), std::string::npos) << bad(s);
    s = rolling->setup;
    s["shutters"][0]["annotations"][0]["keys"][0]["points"][0] = {0.5, 1e9};
    EXPECT_NE(bad(s).find("fractions of the frame lie within"), std::string::npos) << bad(s);
    s = rolling->setup;
    s["shutters"][0]["preset"] = "no-such-preset";
    EXPECT_NE(bad(s).find("setup.shutters[0].preset"), std::string::npos) << bad(s);
    s = rolling->setup;
    s["shutters"][0]["preset"] = "rolling-shutter";
    EXPECT_NE(bad(s).find("names the set-up"), std::string::npos) << bad(s);
    s = rolling->setup;
    s["default_shutter"]["annotations"] = s["shutters"][0]["annotations"];
    EXPECT_NE(bad(s).find("the default shutter applies away from them"), std::string::npos) << bad(s);
    s = rolling->setup;
    s["window"] = 3;
    EXPECT_NE(bad(s).find("setup.window is not a set-up field"), std::string::npos) << bad(s);
    EXPECT_NE(bad(nlohmann::json::array()).find("must be an object"), std::string::npos);
    EXPECT_FALSE(presetSetup(*rolling, 0, 32, 8));
    nlohmann::json noWindow = {{"window", "sixteen"}};
    EXPECT_FALSE(applySetup(noWindow, *rolling, 64, 32));
}

TEST(Annotations, KeyframesInterpolateShapesOfDifferentCounts) {
    Annotation a;
    a.kind = AnnotationKind::Scribble;
    a.width = 10;
    AnnotationKey k0, k1;
    k0.t = 0;
    k0.points = {{0, 0}, {100, 0}};                       // two points
    k1.t = 10;
    k1.points = {{0, 50}, {50, 50}, {100, 50}, {100, 100}};  // four, length 150
    k1.width = 30;
    a.keys = {k0, k1};
    auto s = evaluateAnnotation(a, 5, 200, 200);
    ASSERT_EQ(s.points.size(), 4u);  // both resampled by arc length to four points
    // Key 0 resampled: x = 0, 33.3, 66.7, 100 at y 0; key 1: (0,50), (50,50), (100,50), (100,100).
    EXPECT_NEAR(s.points[0].x, 0, 1e-4);
    EXPECT_NEAR(s.points[0].y, 25, 1e-4);
    EXPECT_NEAR(s.points[1].x, (100.0 / 3 + 50) / 2, 1e-3);
    EXPECT_NEAR(s.points[3].y, 50, 1e-4);
    EXPECT_NEAR(s.width, 20, 1e-5);
    EXPECT_EQ(evaluateAnnotation(a, -3, 200, 200).points.size(), 2u);  // clamped before the first key
    EXPECT_NEAR(evaluateAnnotation(a, 99, 200, 200).points[3].y, 100, 1e-4);
    // Position, size and orientation keys.
    AnnotationKey m0, m1;
    m0.t = 0;
    m0.points = {{10, 10}, {30, 10}};
    m1.t = 4;
    m1.position = {40, 0};
    m1.scale = 2;
    m1.rotation = 90;
    Annotation b;
    b.keys = {m0, m1};
    auto e = evaluateAnnotation(b, 4, 200, 200);  // at the key: centre (20,10)+(40,0), half-length 20, vertical
    ASSERT_EQ(e.points.size(), 2u);
    EXPECT_NEAR(e.points[0].x, 60, 1e-4);
    EXPECT_NEAR(e.points[0].y, -10, 1e-4);
    EXPECT_NEAR(e.points[1].y, 30, 1e-4);
    auto mid = evaluateAnnotation(b, 2, 200, 200);  // halfway: scale 1.5, 45°, offset 20
    EXPECT_NEAR(glm::length(mid.points[1] - mid.points[0]), 30, 1e-3);
    EXPECT_NEAR(mid.points[1].x - mid.points[0].x, mid.points[1].y - mid.points[0].y, 1e-3);
    b.keys[0].interp = KeyInterp::Step;
    EXPECT_NEAR(evaluateAnnotation(b, 3.9, 200, 200).points[0].x, 10, 1e-4);
    // Radius: 15 % of the diagonal by default.
    EXPECT_NEAR(evaluateAnnotation(b, 0, 300, 400).radiusPx, 75, 1e-9);
    // Closed shapes resample around the ring.
    std::vector<glm::vec2> tri = {{0, 0}, {10, 0}, {0, 10}}, sq = {{0, 0}, {10, 0}, {10, 10}, {0, 10}, {0, 5}};
    resampleToCommonCount(tri, sq, true);
    EXPECT_EQ(tri.size(), 5u);
    EXPECT_EQ(sq.size(), 5u);
    EXPECT_NEAR(glm::length(tri[1] - tri[0]), (20 + std::sqrt(200.0)) / 5, 1e-3);
    // Active range.
    b.start = 2;
    b.end = 3;
    EXPECT_FALSE(annotationActive(b, 1));
    EXPECT_TRUE(annotationActive(b, 2.5));
    EXPECT_FALSE(annotationActive(b, 3.5));
}

TEST(Shutters, KeyframedWeightsInterpolateByDisplacement) {
    Shutter s;
    s.weights = temporal::deltaShutter(0, 9).weights;
    s.keys = {{0, temporal::deltaShutter(0, 9).weights}, {10, temporal::deltaShutter(8, 9).weights}};
    EXPECT_EQ(evaluateShutter(s, 0).weights, temporal::deltaShutter(0, 9).weights);
    EXPECT_EQ(evaluateShutter(s, 20).weights, temporal::deltaShutter(8, 9).weights);
    auto m = evaluateShutter(s, 5);
    EXPECT_NEAR(m.weights[4], 1.0, 2e-3);
}

}  // namespace
}  // namespace tl::shutter
