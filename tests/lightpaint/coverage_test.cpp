// The capture's coverage the studio draws under a painting: the lights, the person's side, the
// covered region (where relighting interpolates) and finding a prepared capture without preparing.
#include <gtest/gtest.h>

#include "core/cache/disk_cache.h"
#include "lightpaint/coverage.h"
#include "lightpaint_fixture.h"

namespace tl::lightpaint {

TEST(CaptureCoverage, HoldsEveryLightAndTellsInsideFromOutside) {
    const auto& gt = test::groundTruth();
    ASSERT_TRUE(gt.bundle);
    const CaptureCoverage c = captureCoverage(*gt.bundle);
    ASSERT_EQ(c.positions.size(), gt.bundle->lights().size());
    ASSERT_EQ(c.person.size(), c.positions.size());
    ASSERT_GE(c.hull.size(), 3u);
    glm::vec2 centre(0.0f);
    for (const glm::vec2& p : c.positions) {
        EXPECT_TRUE(c.inside(p)) << p.x << ", " << p.y;
        centre += p / float(c.positions.size());
    }
    EXPECT_TRUE(c.inside(centre));
    EXPECT_FALSE(c.inside({-20.0f, -20.0f}));
    EXPECT_FALSE(c.inside({float(gt.bundle->width()) + 20.0f, centre.y}));
    // Both sides of the person appear in a capture of two passes.
    int left = 0;
    for (Side s : c.person) left += s == Side::Left;
    EXPECT_GT(left, 0);
    EXPECT_LT(left, int(c.person.size()));
}

TEST(CaptureCoverage, TheRunsOfAStrokeOutsideTheRegionAreFoundAlongItsPath) {
    const auto& gt = test::groundTruth();
    ASSERT_TRUE(gt.bundle);
    const CaptureCoverage c = captureCoverage(*gt.bundle);
    glm::vec2 centre(0.0f);
    for (const glm::vec2& p : c.positions) centre += p / float(c.positions.size());
    auto strokeThrough = [](std::vector<glm::vec2> pts, StrokeKind kind) {
        Stroke s;
        s.kind = kind;
        for (glm::vec2 q : pts) s.points.push_back(ControlPoint{q.x, q.y});
        return s;
    };
    // Wholly inside: no run.
    EXPECT_TRUE(runsOutside(c, strokeThrough({centre, centre + glm::vec2(2, 1)}, StrokeKind::Polyline)).empty());
    // From the centre out past the frame's left edge: one run, every point of it outside, ending there.
    const glm::vec2 far(-30.0f, centre.y);
    for (StrokeKind kind : {StrokeKind::Polyline, StrokeKind::Spline}) {
        const auto runs = runsOutside(c, strokeThrough({centre, 0.5f * (centre + far), far}, kind));
        ASSERT_EQ(runs.size(), 1u);
        for (const glm::vec2& q : runs[0]) EXPECT_FALSE(c.inside(q));
        EXPECT_NEAR(runs[0].back().x, far.x, 1e-3);
        EXPECT_GT(runs[0].size(), 3u);
    }
}

TEST(CaptureCoverage, APreparedCaptureIsFoundAndAnUnpreparedOneIsNotPrepared) {
    tl::test::ScratchDir dir;
    const auto& gt = test::groundTruth();
    ASSERT_TRUE(saveDocument(dir.file("a.json"), "lightpaint", {{"capture", {{"bundle", gt.bundleDir}}}}).ok());
    auto a = loadDocument(dir.file("a.json"));
    ASSERT_TRUE(a.ok());
    auto found = preparedCapture(*a);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ((*found)->lights().size(), gt.bundle->lights().size());
    // Videos never prepared: nothing found, and nothing made (no cache folder appears).
    ASSERT_TRUE(saveDocument(dir.file("b.json"), "lightpaint", {{"capture", {{"videos", {{{"path", gt.video}}}}}}}).ok());
    auto b = loadDocument(dir.file("b.json"));
    ASSERT_TRUE(b.ok());
    EXPECT_FALSE(preparedCapture(*b).has_value());
    EXPECT_FALSE(std::filesystem::exists(documentCacheFolder(*b)));
}

}  // namespace tl::lightpaint
