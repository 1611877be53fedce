#include "core/geometry/spline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace tl {
namespace {

bool hasVertex(const Polyline& p, glm::vec2 q) {
    return std::any_of(p.begin(), p.end(), [&](glm::vec2 v) { return v == q; });
}

// The largest distance from a densely sampled curve to the flattened polyline.
float worstDeviation(const Polyline& ctrl, bool closed, const Polyline& flat) {
    float worst = 0.0f;
    int spans = catmullRomSpanCount(static_cast<int>(ctrl.size()), closed);
    for (int k = 0; k < spans; ++k)
        for (int i = 0; i <= 2000; ++i)
            worst = std::max(worst, distanceToPolyline(catmullRomPoint(ctrl, closed, k, i / 2000.0f), flat));
    return worst;
}

const Polyline kZigzag{{10, 10}, {60, 80}, {70, 12}, {140, 40}, {150, 120}};

TEST(CatmullRom, PassesThroughItsControlPoints) {
    Polyline flat = sampleCatmullRom(kZigzag, {.maxDeviationPx = 0.1f});
    EXPECT_EQ(flat.front(), kZigzag.front());
    EXPECT_EQ(flat.back(), kZigzag.back());
    for (glm::vec2 c : kZigzag) EXPECT_TRUE(hasVertex(flat, c)) << c.x << "," << c.y;
    for (int k = 0; k + 1 < int(kZigzag.size()); ++k) {
        EXPECT_EQ(catmullRomPoint(kZigzag, false, k, 0.0f), kZigzag[k]);
        EXPECT_EQ(catmullRomPoint(kZigzag, false, k, 1.0f), kZigzag[k + 1]);
    }
}

TEST(CatmullRom, FlatteningStaysWithinTheMaxDeviation) {
    for (float tol : {1.0f, 0.25f, 0.05f}) {
        Polyline flat = sampleCatmullRom(kZigzag, {.maxDeviationPx = tol});
        EXPECT_LE(worstDeviation(kZigzag, false, flat), tol * 1.05f) << tol;
    }
    // A looser tolerance needs fewer points.
    EXPECT_LT(sampleCatmullRom(kZigzag, {.maxDeviationPx = 1.0f}).size(),
              sampleCatmullRom(kZigzag, {.maxDeviationPx = 0.05f}).size());
}

TEST(CatmullRom, StepSamplingKeepsControlPointsAndSpacing) {
    Polyline flat = sampleCatmullRom(kZigzag, {.stepPx = 4.0f});
    for (glm::vec2 c : kZigzag) EXPECT_TRUE(hasVertex(flat, c));
    for (std::size_t i = 1; i < flat.size(); ++i) EXPECT_LE(glm::distance(flat[i - 1], flat[i]), 4.0f + 1e-3f);
    EXPECT_LE(worstDeviation(kZigzag, false, flat), 0.5f);
}

TEST(CatmullRom, ClosedCurveWrapsAndEndsWhereItStarts) {
    Polyline square{{0, 0}, {100, 0}, {100, 100}, {0, 100}};
    Polyline flat = sampleCatmullRom(square, {.maxDeviationPx = 0.1f, .closed = true});
    EXPECT_EQ(flat.front(), square.front());
    EXPECT_EQ(flat.back(), square.front());
    for (glm::vec2 c : square) EXPECT_TRUE(hasVertex(flat, c));
    EXPECT_LE(worstDeviation(square, true, flat), 0.105f);
    // Symmetric: the curve bulges out equally on every side.
    float minX = 1e9f, maxX = -1e9f, minY = 1e9f, maxY = -1e9f;
    for (glm::vec2 q : flat) {
        minX = std::min(minX, q.x), maxX = std::max(maxX, q.x);
        minY = std::min(minY, q.y), maxY = std::max(maxY, q.y);
    }
    EXPECT_NEAR(-minX, maxX - 100.0f, 0.05f);
    EXPECT_NEAR(-minY, maxY - 100.0f, 0.05f);
}

TEST(CatmullRom, CollinearPointsGiveTheLine) {
    Polyline line{{0, 0}, {10, 0}, {30, 0}, {35, 0}};
    Polyline flat = sampleCatmullRom(line);
    for (glm::vec2 q : flat) EXPECT_NEAR(q.y, 0.0f, 1e-5f);
    EXPECT_NEAR(polylineLength(flat), 35.0f, 1e-3f);
}

TEST(CatmullRom, DegenerateInputs) {
    EXPECT_TRUE(sampleCatmullRom(Polyline{}).empty());
    EXPECT_EQ(sampleCatmullRom(Polyline{{3, 4}}), Polyline({{3, 4}}));
    Polyline two = sampleCatmullRom(Polyline{{0, 0}, {10, 0}});
    EXPECT_EQ(two.front(), glm::vec2(0, 0));
    EXPECT_EQ(two.back(), glm::vec2(10, 0));
    for (glm::vec2 q : two) EXPECT_NEAR(q.y, 0.0f, 1e-6f);
    // Repeated clicks on one spot are merged, not turned into NaNs.
    Polyline dup = sampleCatmullRom(Polyline{{0, 0}, {0, 0}, {10, 5}, {10, 5}, {20, 0}});
    for (glm::vec2 q : dup) EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y));
    EXPECT_EQ(sampleCatmullRom(Polyline{{1, 1}, {1, 1}}).size(), 1u);
}

TEST(CatmullRomAt, WithNoCurvedPointIsTheControlPolygon) {
    EXPECT_EQ(sampleCatmullRomAt(kZigzag, {}), kZigzag);
}

TEST(CatmullRomAt, BendsOnlyTheSpansBesideACurvedPoint) {
    const int curved[] = {2};
    const Polyline flat = sampleCatmullRomAt(kZigzag, curved, {.maxDeviationPx = 0.1f});
    for (glm::vec2 q : kZigzag) EXPECT_TRUE(hasVertex(flat, q));
    // Spans 0 (corner to corner) and 3 (corner to corner) stay single segments: their end points
    // are neighbours in the result.
    auto at = [&](glm::vec2 q) { return std::find(flat.begin(), flat.end(), q) - flat.begin(); };
    EXPECT_EQ(at(kZigzag[1]) - at(kZigzag[0]), 1);
    EXPECT_EQ(at(kZigzag[4]) - at(kZigzag[3]), 1);
    // Spans 1 and 2 (beside the curved point) follow the whole curve within the tolerance.
    EXPECT_GT(at(kZigzag[2]) - at(kZigzag[1]), 2);
    EXPECT_GT(at(kZigzag[3]) - at(kZigzag[2]), 2);
    float worst = 0.0f;
    for (int k : {1, 2})
        for (int i = 0; i <= 2000; ++i)
            worst = std::max(worst, distanceToPolyline(catmullRomPoint(kZigzag, false, k, i / 2000.0f), flat));
    EXPECT_LE(worst, 0.1f + 1e-3f);
}

TEST(CatmullRomAt, MergesDuplicatesKeepingTheirFlag) {
    const Polyline ctrl{{0, 0}, {40, 0}, {40, 0}, {40, 40}, {80, 40}};
    const int curved[] = {2};  // the duplicate carries the flag
    const Polyline flat = sampleCatmullRomAt(ctrl, curved);
    EXPECT_GT(flat.size(), 4u);
    for (std::size_t i = 1; i < flat.size(); ++i) EXPECT_NE(flat[i], flat[i - 1]);
}

}  // namespace
}  // namespace tl
