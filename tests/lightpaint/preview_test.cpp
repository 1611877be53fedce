// The studio's incremental preview of a light painting: each edit changes only the strokes it
// touched, and the image is the render's, whatever the order of the edits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/io/image_io.h"
#include "lightpaint/preview.h"
#include "lightpaint_fixture.h"

namespace tl::lightpaint {

namespace {

using nlohmann::json;

json stroke(const std::string& id, std::vector<std::array<float, 2>> points, float thickness = 3.0f,
            const char* kind = "polyline") {
    json p = json::array();
    for (auto& q : points) p.push_back({{"x", q[0]}, {"y", q[1]}, {"thickness", thickness}, {"intensity", 0.6}});
    return {{"id", id}, {"kind", kind}, {"points", p}};
}

/// A document painting with the ground-truth bundle, saved into `dir` (where its render goes).
LoadedDocument documentWith(const tl::test::ScratchDir& dir, json strokes, float exposure = 1.0f) {
    json root = {{"capture", {{"bundle", test::groundTruth().bundleDir}}}, {"exposure", exposure},
                 {"strokes", std::move(strokes)}};
    EXPECT_TRUE(saveDocument(dir.file("painting.json"), "lightpaint", root).ok());
    auto doc = loadDocument(dir.file("painting.json"));
    EXPECT_TRUE(doc.ok()) << (doc ? "" : doc.error().message);
    return *doc;
}

RenderOptions cpu() {
    RenderOptions o;
    o.gpu = "none";
    o.quiet = true;
    return o;
}

/// The largest difference between two float images, relative to the larger's peak.
double relativeDifference(const Image& a, const Image& b) {
    EXPECT_EQ(a.width(), b.width());
    EXPECT_EQ(a.height(), b.height());
    double peak = 1e-6, worst = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width() * 3; ++x) {
            const double u = a.row<float>(y)[x], v = b.row<float>(y)[x];
            peak = std::max({peak, std::abs(u), std::abs(v)});
            worst = std::max(worst, std::abs(u - v));
        }
    return worst / peak;
}

/// The same document through a preview made now: every stroke summed in one go.
Image fromScratch(const LoadedDocument& doc) {
    LightpaintPreview fresh;
    SilentProgress p;
    auto img = fresh.update(doc, cpu(), p);
    EXPECT_TRUE(img.ok()) << (img ? "" : img.error().message);
    EXPECT_EQ(fresh.lastUpdate().rfind("rebuilt", 0), 0u);
    return img ? std::move(*img) : Image();
}

}  // namespace

TEST(LightpaintPreview, EachEditChangesOnlyItsStrokesAndGivesTheImageOfAFreshSum) {
    tl::test::ScratchDir dir;
    LightpaintPreview preview;
    SilentProgress progress;
    const json a = stroke("a", {{60, 60}, {200, 70}});
    const json b = stroke("b", {{80, 120}, {150, 100}, {240, 130}}, 5.0f, "spline");
    const json bMoved = stroke("b", {{90, 125}, {160, 105}, {250, 135}}, 5.0f, "spline");
    const json c = stroke("c", {{40, 150}, {280, 40}}, 0.0f);
    struct Step {
        json strokes;
        float exposure;
        std::string expected;
    };
    const std::vector<Step> steps = {
        {json::array({a}), 1.0f, "rebuilt: 1 strokes"},
        {json::array({a, b}), 1.0f, "1 stroke added, 0 removed"},
        {json::array({a, bMoved}), 1.0f, "1 stroke added, 1 removed"},
        {json::array({bMoved, a}), 1.0f, "composed again"},  // reordered: the same light
        {json::array({bMoved}), 1.0f, "0 strokes added, 1 removed"},
        {json::array({bMoved}), 2.5f, "composed again"},
        {json::array({bMoved, c, a}), 2.5f, "2 strokes added, 0 removed"},
        {json::array(), 2.5f, "0 strokes added, 3 removed"},
    };
    for (std::size_t i = 0; i < steps.size(); ++i) {
        SCOPED_TRACE("step " + std::to_string(i));
        LoadedDocument doc = documentWith(dir, steps[i].strokes, steps[i].exposure);
        auto img = preview.update(doc, cpu(), progress);
        ASSERT_TRUE(img.ok()) << img.error().message;
        EXPECT_EQ(preview.lastUpdate(), steps[i].expected);
        // Summed in another order than a fresh painting: equal to float rounding.
        const double allowed = steps[i].strokes.empty() ? 0.0 : 2e-5;  // no stroke left: exactly the ambient
        EXPECT_LE(relativeDifference(*img, fromScratch(doc)), allowed);
    }
}

TEST(LightpaintPreview, AStrokeGrowingUnderTheBrushAddsOnlyItsNewLights) {
    tl::test::ScratchDir dir;
    LightpaintPreview preview;
    SilentProgress progress;
    std::vector<std::array<float, 2>> path = {{40, 60}, {60, 62}};
    ASSERT_TRUE(preview.update(documentWith(dir, json::array({stroke("", path)})), cpu(), progress).ok());
    for (int i = 0; i < 6; ++i) {
        SCOPED_TRACE("point " + std::to_string(i));
        path.push_back({80.0f + 20.0f * float(i), 62.0f + 3.0f * float(i % 2)});
        LoadedDocument doc = documentWith(dir, json::array({stroke("", path)}));
        auto img = preview.update(doc, cpu(), progress);
        ASSERT_TRUE(img.ok()) << img.error().message;
        // 20 px more at 2 px spacing: about 10 lights, not the whole stroke's.
        int lights = -1;
        ASSERT_EQ(std::sscanf(preview.lastUpdate().c_str(), "1 stroke changed in place, %d lights added", &lights), 1)
            << preview.lastUpdate();
        EXPECT_GE(lights, 9);
        EXPECT_LE(lights, 12);
        EXPECT_LE(relativeDifference(*img, fromScratch(doc)), 2e-5);
    }
    // The finished stroke given its id (as the studio adds it) lights nothing new.
    json named = stroke("stroke-1", path);
    ASSERT_TRUE(preview.update(documentWith(dir, json::array({named})), cpu(), progress).ok());
    EXPECT_EQ(preview.lastUpdate(), "1 stroke changed in place, 0 lights added");
}

TEST(LightpaintPreview, TakingTheLastNewStrokeAwayGivesBackTheExactPaintingBeforeIt) {
    tl::test::ScratchDir dir;
    LightpaintPreview preview;
    SilentProgress progress;
    const json a = stroke("a", {{60, 60}, {200, 70}}), b = stroke("b", {{80, 120}, {240, 130}});
    auto before = preview.update(documentWith(dir, json::array({a})), cpu(), progress);
    ASSERT_TRUE(before.ok());
    // b drawn point by point (the brush), then undone.
    ASSERT_TRUE(preview.update(documentWith(dir, json::array({a, stroke("b", {{80, 120}, {160, 125}})})), cpu(), progress).ok());
    ASSERT_TRUE(preview.update(documentWith(dir, json::array({a, b})), cpu(), progress).ok());
    EXPECT_EQ(preview.lastUpdate(), "1 stroke changed in place, 40 lights added");
    auto undone = preview.update(documentWith(dir, json::array({a})), cpu(), progress);
    ASSERT_TRUE(undone.ok());
    EXPECT_EQ(preview.lastUpdate(), "restored the painting before the last new stroke");
    EXPECT_TRUE(identical(undone->view(), before->view()));
    // Redo lights it again, as a new stroke.
    auto redone = preview.update(documentWith(dir, json::array({a, b})), cpu(), progress);
    ASSERT_TRUE(redone.ok());
    EXPECT_EQ(preview.lastUpdate(), "1 stroke added, 0 removed");
}

TEST(LightpaintPreview, TheFirstUpdateIsTheRendersStill) {
    tl::test::ScratchDir dir;
    LoadedDocument doc = documentWith(dir, json::array({stroke("a", {{60, 60}, {200, 70}}),
                                                        stroke("b", {{80, 120}, {240, 130}}, 6.0f, "spline")}),
                                      1.5f);
    LightpaintPreview preview;
    SilentProgress progress;
    auto img = preview.update(doc, cpu(), progress);
    ASSERT_TRUE(img.ok()) << img.error().message;
    ASSERT_TRUE(renderLightpaint(RenderJob{doc, dir.file("out.exr"), cpu()}, progress).ok());
    auto rendered = readImage(dir.file("out.exr"));
    ASSERT_TRUE(rendered.ok());
    // The file holds half floats: compare the preview rounded the same way.
    const Image half = convert(convert(img->view(), PixelType::Half).view(), PixelType::Float);
    EXPECT_TRUE(tl::test::imagesNear(half.view(), convert(rendered->view(), PixelType::Float).view(), 0.0f));
}

TEST(LightpaintPreview, AnErrorNamesThePointAndTheNextGoodEditPaintsAgain) {
    tl::test::ScratchDir dir;
    LightpaintPreview preview;
    SilentProgress progress;
    ASSERT_TRUE(preview.update(documentWith(dir, json::array({stroke("a", {{60, 60}, {200, 70}})})), cpu(), progress).ok());
    auto bad = preview.update(documentWith(dir, json::array({stroke("a", {{60, 60}, {9000, 70}})})), cpu(), progress);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("/strokes/0/points/1"), std::string::npos) << bad.error().message;
    LoadedDocument good = documentWith(dir, json::array({stroke("a", {{60, 60}, {210, 80}})}));
    auto img = preview.update(good, cpu(), progress);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_LT(relativeDifference(*img, fromScratch(good)), 2e-5);
}

TEST(LightpaintPreview, ManyRemovalsRebuildThePainting) {
    tl::test::ScratchDir dir;
    LightpaintPreview preview;
    SilentProgress progress;
    int rebuilds = 0;
    for (int i = 0; i <= LightpaintPreview::kRebuildAfterRemovals + 1; ++i) {
        const float y = 40.0f + static_cast<float>(i % 50);
        auto img = preview.update(documentWith(dir, json::array({stroke("a", {{60, y}, {200, y}})})), cpu(), progress);
        ASSERT_TRUE(img.ok()) << img.error().message;
        rebuilds += preview.lastUpdate().rfind("rebuilt", 0) == 0;
    }
    EXPECT_EQ(rebuilds, 2);  // the first update, and once the removals reached the limit
}

}  // namespace tl::lightpaint
