#include "core/keyframes/track.h"

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

namespace tl {
namespace {

using nlohmann::json;

FloatTrack floats(std::initializer_list<std::pair<double, float>> keys, Interp interp) {
    FloatTrack t;
    for (auto [time, v] : keys) t.setKey(time, v, interp);
    return t;
}

// Second-order one-sided derivatives at t, from the left and from the right.
template <class F>
std::pair<double, double> sidedSlopes(F f, double t, double e = 1e-2) {
    double left = (3 * f(t) - 4 * f(t - e) + f(t - 2 * e)) / (2 * e);
    double right = (-3 * f(t) + 4 * f(t + e) - f(t + 2 * e)) / (2 * e);
    return {left, right};
}

TEST(Track, EmptyTrackGivesTheDefaultValue) {
    EXPECT_EQ(FloatTrack{}.evaluate(3.0), 0.0f);
    EXPECT_TRUE(ShapeTrack{}.evaluate(3.0).empty());
}

TEST(Track, OneKeyHoldsEverywhere) {
    Vec2Track t;
    t.setKey(5.0, {1, 2});
    EXPECT_EQ(t.evaluate(-100.0), glm::vec2(1, 2));
    EXPECT_EQ(t.evaluate(5.0), glm::vec2(1, 2));
    EXPECT_EQ(t.evaluate(100.0), glm::vec2(1, 2));
}

TEST(Track, ClampedOutsideTheKeys) {
    FloatTrack t = floats({{10, 1.0f}, {20, 3.0f}}, Interp::Smooth);
    EXPECT_EQ(t.evaluate(0.0), 1.0f);
    EXPECT_EQ(t.evaluate(10.0), 1.0f);
    EXPECT_EQ(t.evaluate(20.0), 3.0f);
    EXPECT_EQ(t.evaluate(1e9), 3.0f);
}

TEST(Track, StepHoldsValuesUntilTheNextKey) {
    FloatTrack t = floats({{0, 1.0f}, {10, 5.0f}, {20, -2.0f}}, Interp::Step);
    EXPECT_EQ(t.evaluate(0.0), 1.0f);
    EXPECT_EQ(t.evaluate(9.999), 1.0f);
    EXPECT_EQ(t.evaluate(10.0), 5.0f);
    EXPECT_EQ(t.evaluate(15.0), 5.0f);
    EXPECT_EQ(t.evaluate(20.0), -2.0f);
}

TEST(Track, LinearHalfwayIsTheMean) {
    FloatTrack t = floats({{0, 1.0f}, {10, 5.0f}, {30, -3.0f}}, Interp::Linear);
    EXPECT_FLOAT_EQ(t.evaluate(5.0), 3.0f);
    EXPECT_FLOAT_EQ(t.evaluate(20.0), 1.0f);
    EXPECT_FLOAT_EQ(t.evaluate(2.5), 2.0f);
    Vec4Track v;
    v.setKey(0.0, {0, 2, 4, 6});
    v.setKey(2.0, {2, 4, 8, 0});
    EXPECT_EQ(v.evaluate(1.0), glm::vec4(1, 3, 6, 3));
}

TEST(Track, SmoothPassesThroughTheKeys) {
    FloatTrack t = floats({{0, 0.0f}, {10, 4.0f}, {25, 10.0f}, {30, 11.0f}, {50, 20.0f}}, Interp::Smooth);
    for (const auto& k : t.keys()) EXPECT_FLOAT_EQ(t.evaluate(k.time), k.value) << k.time;
}

TEST(Track, SmoothIsC1AtItsKeys) {
    // Unevenly spaced, monotone keys: the tangents are the Catmull-Rom ones, not zero.
    FloatTrack t = floats({{0, 0.0f}, {10, 4.0f}, {25, 10.0f}, {30, 11.0f}, {50, 20.0f}}, Interp::Smooth);
    auto f = [&](double x) { return double(t.evaluate(x)); };
    for (double key : {10.0, 25.0, 30.0}) {
        auto [l, r] = sidedSlopes(f, key);
        EXPECT_NEAR(l, r, 2e-3) << "at t = " << key;
        EXPECT_GT(l, 0.05) << "at t = " << key;
    }
    // Non-uniform Catmull-Rom tangent at t = 10: (10 − 0) / (25 − 0) = 0.4.
    auto [l, r] = sidedSlopes(f, 10.0);
    EXPECT_NEAR(r, 0.4, 2e-3);
    // The same check tells a linear track's kink.
    FloatTrack lin = floats({{0, 0.0f}, {10, 4.0f}, {25, 10.0f}}, Interp::Linear);
    auto g = [&](double x) { return double(lin.evaluate(x)); };
    auto [gl, gr] = sidedSlopes(g, 10.0);
    EXPECT_NEAR(gl, 0.4, 1e-3);
    EXPECT_NEAR(gr, 0.4, 1e-3);  // same slope both sides here; now a real kink:
    FloatTrack kink = floats({{0, 0.0f}, {10, 4.0f}, {20, 5.0f}}, Interp::Linear);
    auto h = [&](double x) { return double(kink.evaluate(x)); };
    auto [hl, hr] = sidedSlopes(h, 10.0);
    EXPECT_GT(std::abs(hl - hr), 0.2);
}

TEST(Track, SmoothEasesIntoTheEndsAndTheClamp) {
    FloatTrack t = floats({{0, 0.0f}, {10, 4.0f}, {20, 6.0f}}, Interp::Smooth);
    auto f = [&](double x) { return double(t.evaluate(x)); };
    for (double key : {0.0, 20.0}) {
        auto [l, r] = sidedSlopes(f, key);
        EXPECT_NEAR(l, 0.0, 2e-3);
        EXPECT_NEAR(r, 0.0, 2e-3);
    }
}

TEST(Track, SmoothDoesNotOvershootTheKeys) {
    // A sharp step up then a plateau: Catmull-Rom alone would overshoot past 10 after t = 1.
    FloatTrack t = floats({{0, 0.0f}, {1, 10.0f}, {2, 10.0f}, {3, 10.5f}, {10, 0.0f}}, Interp::Smooth);
    for (int i = 0; i <= 1000; ++i) {
        double x = i * 0.01;
        float v = t.evaluate(x);
        // Between consecutive keys the value stays between their values.
        std::size_t k = 0;
        while (k + 2 < t.size() && t[k + 1].time <= x) ++k;
        float lo = std::min(t[k].value, t[k + 1].value), hi = std::max(t[k].value, t[k + 1].value);
        ASSERT_GE(v, lo - 1e-5f) << "t = " << x;
        ASSERT_LE(v, hi + 1e-5f) << "t = " << x;
    }
    // A local extremum (the key at t = 3) has a flat tangent.
    auto f = [&](double x) { return double(t.evaluate(x)); };
    auto [l, r] = sidedSlopes(f, 3.0);
    EXPECT_NEAR(l, 0.0, 2e-3);
    EXPECT_NEAR(r, 0.0, 2e-3);
}

TEST(Track, SmoothMeetsALinearNeighbourWithItsSlope) {
    FloatTrack t;
    t.setKey(0, 0.0f, Interp::Linear);
    t.setKey(10, 5.0f, Interp::Smooth);  // linear slope 0.5 arrives here
    t.setKey(20, 12.0f, Interp::Smooth);
    t.setKey(30, 14.0f, Interp::Smooth);
    auto f = [&](double x) { return double(t.evaluate(x)); };
    auto [l, r] = sidedSlopes(f, 10.0);
    EXPECT_NEAR(l, 0.5, 2e-3);
    EXPECT_NEAR(r, 0.5, 2e-3);
}

TEST(Track, ShapeTracksInterpolateEveryPoint) {
    ShapeTrack t;
    t.setKey(0.0, Shape{{0, 0}, {10, 0}, {10, 10}});
    t.setKey(4.0, Shape{{2, 4}, {14, 0}, {10, 30}});
    Shape mid = t.evaluate(2.0);
    ASSERT_EQ(mid.size(), 3u);
    EXPECT_EQ(mid[0], glm::vec2(1, 2));
    EXPECT_EQ(mid[1], glm::vec2(12, 0));
    EXPECT_EQ(mid[2], glm::vec2(10, 20));
    EXPECT_TRUE(t.accepts(Shape{{0, 0}, {1, 1}, {2, 2}}));
    EXPECT_FALSE(t.accepts(Shape{{0, 0}}));
    // Smooth shapes: every point follows its own smooth curve through its keys.
    t.setKey(8.0, Shape{{4, 4}, {20, 2}, {0, 30}}, Interp::Smooth);
    t.setInterp(0, Interp::Smooth);
    t.setInterp(1, Interp::Smooth);
    FloatTrack y2;  // point 2's y alone
    for (const auto& k : t.keys()) y2.setKey(k.time, k.value[2].y, Interp::Smooth);
    for (double x : {1.0, 3.0, 5.5, 7.0}) EXPECT_FLOAT_EQ(t.evaluate(x)[2].y, y2.evaluate(x)) << x;
}

TEST(Track, KeysStaySortedWhenAddedRemovedAndMoved) {
    FloatTrack t;
    EXPECT_EQ(t.setKey(10, 1.0f), 0u);
    EXPECT_EQ(t.setKey(0, 2.0f), 0u);
    EXPECT_EQ(t.setKey(5, 3.0f), 1u);
    EXPECT_EQ(t.setKey(5, 4.0f, Interp::Step), 1u);  // replaces
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t[1].value, 4.0f);
    EXPECT_EQ(t[1].interp, Interp::Step);
    EXPECT_EQ(t.moveKey(0, 20.0), 2u);
    EXPECT_EQ(t[0].time, 5.0);
    EXPECT_EQ(t[1].time, 10.0);
    EXPECT_EQ(t[2].time, 20.0);
    EXPECT_EQ(t[2].value, 2.0f);
    EXPECT_EQ(t.moveKey(2, 10.0), 1u);  // onto an existing key: replaces it
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[1].value, 2.0f);
    t.removeKey(0);
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t.findKey(10.0), std::optional<std::size_t>(0));
    EXPECT_EQ(t.findKey(10.4), std::nullopt);
    EXPECT_EQ(t.findKey(10.4, 0.5), std::optional<std::size_t>(0));
}

TEST(TrackJson, RoundTripsEqual) {
    FloatTrack f = floats({{0, 0.1f}, {10.5, 4.3f}, {25, -10.0f}}, Interp::Smooth);
    f.setInterp(1, Interp::Step);
    auto f2 = trackFromJson<float>(trackToJson(f));
    ASSERT_TRUE(f2) << f2.error().message;
    EXPECT_EQ(*f2, f);

    Vec3Track v;
    v.setKey(1, {0.1f, 0.2f, 0.3f}, Interp::Smooth);
    v.setKey(2, {1e-7f, -3.5f, 1e7f});
    auto v2 = trackFromJson<glm::vec3>(json::parse(trackToJson(v).dump()));
    ASSERT_TRUE(v2) << v2.error().message;
    EXPECT_EQ(*v2, v);

    ShapeTrack s;
    s.setKey(0, Shape{{0.5f, 1}, {2, 3}}, Interp::Step);
    s.setKey(3, Shape{{1.25f, 1}, {2, 7}});
    auto s2 = trackFromJson<Shape>(json::parse(trackToJson(s).dump()));
    ASSERT_TRUE(s2) << s2.error().message;
    EXPECT_EQ(*s2, s);

    auto e = trackFromJson<glm::vec2>(trackToJson(Vec2Track{}));
    ASSERT_TRUE(e);
    EXPECT_TRUE(e->empty());
}

TEST(TrackJson, InterpolationDefaultsToLinear) {
    auto t = trackFromJson<float>(json::parse(R"({"keys": [{"t": 0, "v": 1}, {"t": 2, "v": 3}]})"));
    ASSERT_TRUE(t);
    EXPECT_EQ((*t)[0].interp, Interp::Linear);
    EXPECT_FLOAT_EQ(t->evaluate(1.0), 2.0f);
}

std::string errorOf(const char* text, const std::string& pointer = "/opacity") {
    auto t = trackFromJson<float>(json::parse(text), pointer);
    return t ? "(no error)" : t.error().message;
}

TEST(TrackJson, MalformedInputNamesThePointerAndWhatWasExpected) {
    EXPECT_EQ(errorOf("[1, 2]"), "/opacity: expected a track object {\"keys\": [...]}, got [1,2].");
    EXPECT_EQ(errorOf("[1, 2]", ""), "(root): expected a track object {\"keys\": [...]}, got [1,2].");
    EXPECT_EQ(errorOf("{}"), "/opacity/keys: missing; expected an array of keys.");
    EXPECT_EQ(errorOf(R"({"keys": 3})"), "/opacity/keys: expected an array of keys, got 3.");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 0, "v": 1}, 7]})"),
              "/opacity/keys/1: expected a key object {\"t\": time, \"v\": value}, got 7.");
    EXPECT_EQ(errorOf(R"({"keys": [{"v": 1}]})"), "/opacity/keys/0/t: missing; expected a number (the key's time).");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": "now", "v": 1}]})"),
              "/opacity/keys/0/t: expected a number (the key's time), got \"now\".");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 0}]})"), "/opacity/keys/0/v: missing; expected the key's value.");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 0, "v": "high"}]})"), "/opacity/keys/0/v: expected a number, got \"high\".");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 0, "v": 1, "interp": "cubic"}]})"),
              "/opacity/keys/0/interp: expected \"step\", \"linear\" or \"smooth\", got \"cubic\".");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 5, "v": 1}, {"t": 2, "v": 1}]})"),
              "/opacity/keys/1/t: 2.0 is not after the previous key's time 5.0 (keys are sorted by time, each time once).");
    EXPECT_EQ(errorOf(R"({"keys": [{"t": 5, "v": 1}, {"t": 5, "v": 2}]})"),
              "/opacity/keys/1/t: 5.0 is not after the previous key's time 5.0 (keys are sorted by time, each time once).");
}

TEST(TrackJson, MalformedVectorsAndShapesNameTheElement) {
    auto v = trackFromJson<glm::vec2>(json::parse(R"({"keys": [{"t": 0, "v": [1, "x"]}]})"), "/pos");
    ASSERT_FALSE(v);
    EXPECT_EQ(v.error().message, "/pos/keys/0/v/1: expected a number, got \"x\".");
    auto w = trackFromJson<glm::vec2>(json::parse(R"({"keys": [{"t": 0, "v": [1, 2, 3]}]})"), "/pos");
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().message, "/pos/keys/0/v: expected an array of 2 numbers [x, y], got [1,2,3].");
    auto s = trackFromJson<Shape>(json::parse(R"({"keys": [{"t": 0, "v": [[0, 0], [1, 1]]},
                                                           {"t": 1, "v": [[0, 0], [1, 1], [2, 2]]}]})"),
                                  "/roto");
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().message,
              "/roto/keys/1/v: has 3 points; /roto/keys/0/v has 2 (every key of a shape track needs the same point count).");
    auto p = trackFromJson<Shape>(json::parse(R"({"keys": [{"t": 0, "v": [[0, 0], [1]]}]})"), "/roto");
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().message, "/roto/keys/0/v/1: expected an array of 2 numbers [x, y], got [1].");
    EXPECT_EQ(p.error().kind, ErrorKind::BadInput);
}

TEST(Interp, NamesRoundTrip) {
    for (Interp i : {Interp::Step, Interp::Linear, Interp::Smooth}) EXPECT_EQ(interpFromName(interpName(i)), i);
    EXPECT_EQ(interpFromName("Smooth"), std::nullopt);
}

}  // namespace
}  // namespace tl
