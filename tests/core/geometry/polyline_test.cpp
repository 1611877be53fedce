#include "core/geometry/polyline.h"

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

namespace tl {
namespace {

TEST(Polyline, LengthIsExact) {
    Polyline p{{0, 0}, {3, 4}, {3, 10}, {0, 14}};  // 5 + 6 + 5
    EXPECT_FLOAT_EQ(polylineLength(p), 16.0f);
    auto cum = cumulativeLengths(p);
    ASSERT_EQ(cum.size(), 4u);
    EXPECT_FLOAT_EQ(cum[0], 0.0f);
    EXPECT_FLOAT_EQ(cum[1], 5.0f);
    EXPECT_FLOAT_EQ(cum[2], 11.0f);
    EXPECT_FLOAT_EQ(cum[3], 16.0f);
}

TEST(Polyline, LengthOfManyTinySegmentsStaysExact) {
    Polyline p;
    for (int i = 0; i <= 100000; ++i) p.push_back({i * 0.01f, 0.0f});
    EXPECT_NEAR(polylineLength(p), 1000.0f, 1e-2f);
}

TEST(Polyline, DegenerateLengthsAreZero) {
    EXPECT_EQ(polylineLength(Polyline{}), 0.0f);
    EXPECT_EQ(polylineLength(Polyline{{2, 3}}), 0.0f);
    EXPECT_EQ(pointAtLength(Polyline{}, 1.0f), glm::vec2(0.0f));
    EXPECT_EQ(pointAtLength(Polyline{{2, 3}}, 1.0f), glm::vec2(2, 3));
}

TEST(Polyline, PointAtLengthInterpolatesAndClamps) {
    Polyline p{{0, 0}, {3, 4}, {3, 10}};
    EXPECT_EQ(pointAtLength(p, -1.0f), glm::vec2(0, 0));
    EXPECT_NEAR(glm::distance(pointAtLength(p, 2.5f), glm::vec2(1.5f, 2.0f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::distance(pointAtLength(p, 5.0f), glm::vec2(3, 4)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::distance(pointAtLength(p, 8.0f), glm::vec2(3, 7)), 0.0f, 1e-6f);
    EXPECT_EQ(pointAtLength(p, 100.0f), glm::vec2(3, 10));
    EXPECT_NEAR(glm::distance(tangentAtLength(p, 8.0f), glm::vec2(0, 1)), 0.0f, 1e-6f);
}

TEST(Polyline, ResamplingByLengthSpacesPointsEvenlyAlongTheCurve) {
    Polyline p{{0, 0}, {10, 0}, {10, 10}};  // length 20
    Polyline r = resampleByLength(p, 3.0f);
    // 0, 3, …, 18 and the end: 8 points.
    ASSERT_EQ(r.size(), 8u);
    EXPECT_EQ(r.front(), glm::vec2(0, 0));
    EXPECT_EQ(r.back(), glm::vec2(10, 10));
    EXPECT_NEAR(glm::distance(r[3], glm::vec2(9, 0)), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::distance(r[4], glm::vec2(10, 2)), 0.0f, 1e-5f);
    // Arc-length spacing (not chord): all intervals 3 but the last, which is 2.
    EXPECT_NEAR(polylineLength(Polyline(r.begin() + 4, r.end())), 8.0f, 1e-5f);
}

TEST(Polyline, ResamplingAnExactMultipleEndsOnTheLastPointOnce) {
    Polyline p{{0, 0}, {10, 0}};
    Polyline r = resampleByLength(p, 2.5f);
    ASSERT_EQ(r.size(), 5u);
    EXPECT_NEAR(r[3].x, 7.5f, 1e-6f);
    EXPECT_EQ(r[4], glm::vec2(10, 0));
}

TEST(Polyline, ResampleCountGivesEqualArcLengths) {
    Polyline p{{0, 0}, {1, 0}, {1, 9}};  // length 10
    Polyline r = resampleCount(p, 11);
    ASSERT_EQ(r.size(), 11u);
    for (int i = 0; i < 11; ++i)
        EXPECT_NEAR(glm::distance(r[i], pointAtLength(p, float(i))), 0.0f, 1e-5f) << i;
    EXPECT_TRUE(resampleCount(p, 0).empty());
}

TEST(Polyline, DistanceToSegmentAndPolyline) {
    EXPECT_FLOAT_EQ(distanceToSegment({5, 3}, {0, 0}, {10, 0}), 3.0f);
    EXPECT_FLOAT_EQ(distanceToSegment({13, 4}, {0, 0}, {10, 0}), 5.0f);
    EXPECT_FLOAT_EQ(distanceToSegment({3, 4}, {0, 0}, {0, 0}), 5.0f);
    Polyline p{{0, 0}, {10, 0}, {10, 10}};
    EXPECT_FLOAT_EQ(distanceToPolyline({8, 5}, p), 2.0f);
    EXPECT_TRUE(std::isinf(distanceToPolyline({0, 0}, Polyline{})));
}

TEST(Polyline, RemoveDuplicatesKeepsEnds) {
    Polyline p{{0, 0}, {0, 0}, {1, 0}, {1, 0}, {2, 0}, {2, 0}};
    Polyline r = removeDuplicates(p);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_EQ(r.back(), glm::vec2(2, 0));
}

TEST(SubPolyline, KeepsTheVerticesBetweenTheTwoArcLengths) {
    const Polyline p{{0, 0}, {10, 0}, {10, 10}};
    const Polyline s = subPolyline(p, 5.0f, 15.0f);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0], glm::vec2(5, 0));
    EXPECT_EQ(s[1], glm::vec2(10, 0));
    EXPECT_EQ(s[2], glm::vec2(10, 5));
    EXPECT_FLOAT_EQ(polylineLength(s), 10.0f);
    const Polyline whole = subPolyline(p, 0.0f, 20.0f);
    EXPECT_EQ(whole, p);
}

}  // namespace
}  // namespace tl
