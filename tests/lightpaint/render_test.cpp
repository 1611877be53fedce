// Strokes, drawings, the starburst, incremental painting, the document, the render and its
// errors, the prepare command and the GPU twin of the accumulation.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>

#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "core/io/svg.h"
#include "gpu/select.h"
#include "lightpaint/accumulate.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "lightpaint/starburst.h"
#include "lightpaint/strokes.h"
#include "support/test_support.h"
#include "gpu/gpu_fixture.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

namespace {

ControlPoint cp(float x, float y, std::vector<float> color = {1, 1, 1}, float intensity = 1.0f) {
    ControlPoint p;
    p.x = x;
    p.y = y;
    p.color = std::move(color);
    p.intensity = intensity;
    return p;
}

/// A small capture (160x90) and its bundle, made once per test program.
struct Small {
    tl::test::ScratchDir dir;
    SampleCaptureParams params;
    std::string video;
    std::shared_ptr<CaptureBundle> bundle;
};

const Small& small() {
    static Small* s = [] {
        auto* x = new Small();
        x->params.width = 160;
        x->params.height = 90;
        x->params.passFrames = 30;
        x->params.heightPx = 60.0f;
        x->video = x->dir.file("capture.mkv");
        EXPECT_TRUE(writeSampleCapture(x->params, x->video).ok());
        PrepareParams pp;
        pp.colorSpace = ColorSpace::power(2.2f);
        SilentProgress progress;
        Status st = exportCapture({x->video}, pp, x->dir.file("bundle"), progress);
        EXPECT_TRUE(st.ok()) << (st ? "" : st.error().message);
        auto b = CaptureBundle::open(x->dir.file("bundle"));
        if (b) x->bundle = *b;
        return x;
    }();
    return *s;
}

Status renderProject(const std::string& project, const std::string& out, RenderOptions o = {}) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    SilentProgress progress;
    if (o.gpu == "auto") o.gpu = "none";
    return renderLightpaint(RenderJob{*doc, out, o}, progress);
}

std::string docExample() {
    // tests/data may not exist: go up lexically.
    std::ifstream f(fs::path(TL_TEST_DATA_DIR).parent_path().parent_path() / "docs" / "project-format.md");
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    std::size_t sec = text.find("## mode \"lightpaint\"");
    if (sec == std::string::npos) return "";
    std::size_t next = text.find("\n## ", sec + 5);
    std::size_t a = text.find("```json\n", sec);
    if (a == std::string::npos || (next != std::string::npos && a > next)) return "";
    a += 8;
    return text.substr(a, text.find("```", a) - a);
}

}  // namespace

// ---- strokes ------------------------------------------------------------------------------

TEST(Strokes, SamplesAreEquallySpacedWithInterpolatedColour) {
    Stroke s;
    s.points = {cp(10, 10, {1, 0, 0}), cp(50, 10, {0, 0, 1})};
    s.spacingPx = 2.0f;
    auto v = sampleStroke(s);
    ASSERT_EQ(v.size(), 21u);
    EXPECT_NEAR(v[10].position.x, 30.0f, 1e-4f);
    EXPECT_NEAR(v[10].emission.x, 0.5f, 1e-5f);  // half way: half red, half blue
    EXPECT_NEAR(v[10].emission.z, 0.5f, 1e-5f);
    EXPECT_NEAR(v[20].emission.z, 1.0f, 1e-5f);
}

TEST(Strokes, ASplinePassesThroughItsControlPoints) {
    Stroke s;
    s.kind = StrokeKind::Spline;
    s.points = {cp(10, 40), cp(40, 10), cp(70, 40), cp(100, 10)};
    std::vector<float> len;
    Polyline path = strokePath(s, &len);
    ASSERT_EQ(len.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k)
        EXPECT_NEAR(glm::length(pointAtLength(path, len[k]) - glm::vec2(s.points[k].x, s.points[k].y)), 0.0f, 1e-3f);
    EXPECT_GT(polylineLength(path), 3 * std::sqrt(2.0f) * 30.0f);  // curved: longer than the control polygon
}

TEST(Strokes, SpeedSensitiveStrokesAreBrighterWhereDrawnSlowly) {
    Stroke s;
    s.speedSensitive = true;
    s.points = {cp(0, 0), cp(20, 0), cp(40, 0)};
    s.points[0].t = 0.0;
    s.points[1].t = 0.1;  // fast half
    s.points[2].t = 0.5;  // slow half: 4× the time over the same length
    s.spacingPx = 2.0f;
    auto v = sampleStroke(s);
    ASSERT_EQ(v.size(), 21u);
    EXPECT_NEAR(v[15].emission.x / v[5].emission.x, 4.0f, 1e-3f);
    EXPECT_NEAR(v[5].emission.x, 0.01f * 30.0f, 1e-4f);  // 0.01 s of dwell at 30 frames per second
}

TEST(Svg, RasterizesADrawingAtTheFramesResolution) {
    auto img = rasterizeSvgData(
        "<svg xmlns='http://www.w3.org/2000/svg' width='100' height='50' viewBox='0 0 100 50'>"
        "<rect x='10' y='10' width='30' height='20' fill='#ff0000'/></svg>",
        200, 100, "drawing.svg");
    ASSERT_TRUE(img.ok()) << img.error().message;
    ASSERT_EQ(img->width(), 200);
    EXPECT_FLOAT_EQ(img->at<float>(50, 40, 3), 1.0f);  // inside (x 20–80, y 20–60 at 2×)
    EXPECT_FLOAT_EQ(img->at<float>(50, 40, 0), 1.0f);
    EXPECT_FLOAT_EQ(img->at<float>(50, 40, 1), 0.0f);
    EXPECT_FLOAT_EQ(img->at<float>(100, 80, 3), 0.0f);  // outside
    EXPECT_FALSE(rasterizeSvgData("<svg", 10, 10, "broken.svg").ok());
}

TEST(Drawings, PixelsBecomeLightsEveryStep) {
    tl::test::ScratchDir dir;
    std::ofstream(dir.file("d.svg")) << "<svg xmlns='http://www.w3.org/2000/svg' width='40' height='40'>"
                                        "<rect x='0' y='0' width='20' height='40' fill='#ffffff'/></svg>";
    Drawing d;
    d.path = "d.svg";
    d.rect = {10, 10, 40, 40};
    d.stepPx = 4;
    Image trail(80, 60, 3, PixelType::Float);
    auto lights = sampleDrawing(d, dir.file("d.svg"), 80, 60, trail.view());
    ASSERT_TRUE(lights.ok()) << lights.error().message;
    EXPECT_EQ(lights->size(), 5u * 10u);  // 20x40 white pixels, one light per 4x4
    EXPECT_NEAR((*lights)[0].emission.x, 16.0f, 1e-4f);  // stands for its 4x4 block
    EXPECT_FLOAT_EQ(trail.at<float>(15, 15, 0), 1.0f);
    EXPECT_FLOAT_EQ(trail.at<float>(40, 15, 0), 0.0f);
}

TEST(Drawings, ABitmapsPixelsAreLightsToo) {
    tl::test::ScratchDir dir;
    Image png(20, 10, 3, PixelType::U8);
    for (int y = 2; y < 6; ++y)
        for (int x = 4; x < 8; ++x) png.at<std::uint8_t>(x, y, 1) = 255;  // a green 4x4 block
    ASSERT_TRUE(writeImage(dir.file("b.png"), png).ok());
    Drawing d;
    d.path = "b.png";
    d.rect = {0, 0, 20, 10};
    d.stepPx = 1;
    d.intensity = 0.5f;
    Image trail(40, 20, 3, PixelType::Float);
    auto lights = sampleDrawing(d, dir.file("b.png"), 40, 20, trail.view());
    ASSERT_TRUE(lights.ok()) << lights.error().message;
    ASSERT_EQ(lights->size(), 16u);
    EXPECT_FLOAT_EQ((*lights)[0].emission.y, 0.5f);
    EXPECT_FLOAT_EQ((*lights)[0].emission.x, 0.0f);
    EXPECT_FLOAT_EQ((*lights)[0].position.x, 4.5f);
}

TEST(Starburst, TheKernelSumsToOneAndHasTheAperturesSymmetry) {
    Starburst s;
    s.enabled = true;
    s.blades = 6;
    s.sizePx = 30;
    Image k = starburstKernel(s);
    ASSERT_EQ(k.width(), 61);
    double sum = 0;
    for (int y = 0; y < 61; ++y)
        for (int x = 0; x < 61; ++x) sum += k.at<float>(x, y);
    EXPECT_NEAR(sum, 1.0, 1e-4);
    // Point symmetry (|F|² of a real aperture) and spikes: along a spike vs. between two.
    EXPECT_NEAR(k.at<float>(30, 30 + 12), k.at<float>(30, 30 - 12), 1e-3f * k.at<float>(30, 30 + 12));
    // Spikes perpendicular to the hexagon's edges (90°), none along a vertex direction (0°).
    const float spike = k.at<float>(30, 30 + 12), between = k.at<float>(30 + 12, 30);
    EXPECT_GT(spike, 3.0f * between);
}

// ---- painting -----------------------------------------------------------------------------

TEST(Painting, AddingStrokesOneByOneEqualsAddingThemTogether) {
    const auto& s = small();
    ASSERT_TRUE(s.bundle);
    auto r = Relighter::create(s.bundle, RelightParams{});
    ASSERT_TRUE(r.ok());
    Stroke a, b;
    a.points = {cp(20, 30, {1, 0.5f, 0.2f}, 0.05f), cp(140, 40, {1, 0.5f, 0.2f}, 0.05f)};
    b.points = {cp(40, 60, {0.2f, 0.4f, 1}, 0.05f), cp(120, 20, {0.2f, 0.4f, 1}, 0.05f)};
    auto sa = sampleStroke(a), sb = sampleStroke(b);
    Painting one(*r), two(*r);
    ASSERT_TRUE(one.add(sa).ok());
    ASSERT_TRUE(one.add(sb).ok());
    std::vector<LightSample> both = sa;
    both.insert(both.end(), sb.begin(), sb.end());
    ASSERT_TRUE(two.add(both).ok());
    EXPECT_IMAGES_NEAR(one.lighting().view(), two.lighting().view(), 1e-5f);
    // Removing a stroke takes exactly its light away again.
    Painting onlyA(*r);
    ASSERT_TRUE(onlyA.add(sa).ok());
    ASSERT_TRUE(one.remove(sb).ok());
    EXPECT_IMAGES_NEAR(one.lighting().view(), onlyA.lighting().view(), 1e-5f);
    // Only the stroke's own images are touched.
    Coefficients ca = one.coefficients(sa);
    EXPECT_LT(ca.terms().size(), s.bundle->lights().size() / 2);
}

TEST(Painting, ExposureScalesAmbientAndLights) {
    const auto& s = small();
    ASSERT_TRUE(s.bundle);
    auto r = Relighter::create(s.bundle, RelightParams{});
    ASSERT_TRUE(r.ok());
    Painting p(*r);
    Stroke a;
    a.points = {cp(30, 30, {1, 1, 1}, 0.1f), cp(130, 50, {1, 1, 1}, 0.1f)};
    ASSERT_TRUE(p.add(sampleStroke(a)).ok());
    Image one = p.compose(1.0f, 1.0f, {}), two = p.compose(2.0f, 1.0f, {});
    for (int y = 0; y < 90; y += 9)
        for (int x = 0; x < 160; x += 9) EXPECT_NEAR(two.at<float>(x, y, 1), 2.0f * one.at<float>(x, y, 1), 1e-5f);
}

using LightpaintGpu = gpu::test::GpuFixture;

TEST_F(LightpaintGpu, AccumulationMatchesTheCpu) {
    const auto& s = small();
    ASSERT_TRUE(s.bundle);
    auto r = Relighter::create(s.bundle, RelightParams{});
    ASSERT_TRUE(r.ok());
    Stroke a;
    a.points = {cp(20, 30, {1, 0.6f, 0.3f}, 0.05f), cp(140, 50, {0.3f, 0.6f, 1}, 0.05f)};
    Painting cpu(*r), gpuPainting(*r, &context());
    ASSERT_TRUE(cpu.add(sampleStroke(a)).ok());
    Status st = gpuPainting.add(sampleStroke(a));
    ASSERT_TRUE(st.ok()) << st.error().message;
    // Plain multiply-adds in float on both sides; the order of images is the same.
    EXPECT_IMAGES_NEAR(gpuPainting.lighting().view(), cpu.lighting().view(), 1e-5f);
}

TEST_F(LightpaintGpu, ARenderWithOsmesaMatchesTheCpuRender) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    nlohmann::json fields = {
        {"capture", {{"bundle", fs::absolute(s.dir.file("bundle")).string()}}},
        {"strokes", {{{"id", "a"}, {"points", {{{"x", 20}, {"y", 40}, {"intensity", 0.05}, {"color", {1, 0.5, 0.2}}},
                                              {{"x", 140}, {"y", 45}, {"intensity", 0.05}, {"color", {0.2, 0.5, 1}}}}}}}}};
    ASSERT_TRUE(saveDocument(dir.file("p.json"), "lightpaint", fields).ok());
    RenderOptions gpuOpt;
    gpuOpt.gpu = "osmesa";
    Status st = renderProject(dir.file("p.json"), dir.file("gpu.exr"), gpuOpt);
    ASSERT_TRUE(st.ok()) << st.error().message;
    ASSERT_TRUE(renderProject(dir.file("p.json"), dir.file("cpu.exr")).ok());
    auto a = readImage(dir.file("gpu.exr")), b = readImage(dir.file("cpu.exr"));
    ASSERT_TRUE(a.ok() && b.ok());
    // Half-float files: the two float sums agree to 1e-5, the files to half's rounding.
    EXPECT_IMAGES_NEAR(convert(a->view(), PixelType::Float).view(), convert(b->view(), PixelType::Float).view(), 2e-3f);
}

// ---- document, render, errors -------------------------------------------------------------

TEST(LightpaintRender, TheDocumentationsExampleRenders) {
    const auto& s = small();
    const std::string example = docExample();
    ASSERT_FALSE(example.empty()) << "docs/project-format.md has no json example in its lightpaint section";
    tl::test::ScratchDir dir;
    fs::copy_file(s.video, dir.file("capture.mkv"));
    std::ofstream(dir.file("star.svg")) << "<svg xmlns='http://www.w3.org/2000/svg' width='10' height='10'>"
                                           "<circle cx='5' cy='5' r='3' fill='#ffffff'/></svg>";
    std::ofstream(dir.file("painting.json")) << example;
    Status st = renderProject(dir.file("painting.json"), dir.file("out.png"));
    ASSERT_TRUE(st.ok()) << st.error().message;
    EXPECT_TRUE(fs::exists(dir.file("out.png")));
    auto doc = loadDocument(dir.file("painting.json"));
    ASSERT_TRUE(doc.ok());
    auto d = readLightpaintDocument(*doc);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_FALSE(d->strokes.empty());
    // The document round-trips through JSON.
    ASSERT_TRUE(saveDocument(dir.file("again.json"), "lightpaint", writeLightpaintDocument(*d)).ok());
    auto again = loadDocument(dir.file("again.json"));
    ASSERT_TRUE(again.ok());
    auto d2 = readLightpaintDocument(*again);
    ASSERT_TRUE(d2.ok());
    EXPECT_TRUE(*d == *d2);
}

TEST(LightpaintRender, PreparesIntoTheCacheOnceAndNoPrepareNamesTheCommand) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    fs::copy_file(s.video, dir.file("capture.mkv"));
    nlohmann::json fields = {
        {"capture", {{"videos", {{{"path", "capture.mkv"}, {"color_space", "gamma2.2"}}}}}},
        {"strokes", {{{"id", "a"}, {"points", {{{"x", 20}, {"y", 40}, {"intensity", 0.05}}, {{"x", 140}, {"y", 45}, {"intensity", 0.05}}}}}}}};
    ASSERT_TRUE(saveDocument(dir.file("p.json"), "lightpaint", fields).ok());
    RenderOptions np;
    np.noPrepare = true;
    Status st = renderProject(dir.file("p.json"), dir.file("out.exr"), np);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("timelight lightpaint prepare"), std::string::npos) << st.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out.exr")));
    ASSERT_TRUE(renderProject(dir.file("p.json"), dir.file("out.exr")).ok());
    EXPECT_TRUE(fs::exists(dir.file("p.cache")));
    // Now prepared: --no-prepare renders from the cache, the same image.
    ASSERT_TRUE(renderProject(dir.file("p.json"), dir.file("again.exr"), np).ok());
    auto a = readImage(dir.file("out.exr")), b = readImage(dir.file("again.exr"));
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(identical(a->view(), b->view()));
}

TEST(LightpaintRender, AnAccumulatingAnimationsLastFrameHoldsTheWholePath) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    nlohmann::json fields = {
        {"capture", {{"bundle", fs::absolute(s.dir.file("bundle")).string()}}},
        {"strokes", {{{"id", "path"}, {"trail", 0}, {"points", {{{"x", 20}, {"y", 40}, {"intensity", 1}}, {{"x", 140}, {"y", 45}, {"intensity", 1}}}}}}},
        {"animation", {{"stroke", "path"}, {"frames", 6}, {"output", "accumulate"}, {"samples_per_frame", 4}}}};
    ASSERT_TRUE(saveDocument(dir.file("a.json"), "lightpaint", fields).ok());
    Status st = renderProject(dir.file("a.json"), dir.file("f_%03d.exr"));
    ASSERT_TRUE(st.ok()) << st.error().message;
    fields["animation"]["output"] = "short";
    ASSERT_TRUE(saveDocument(dir.file("s.json"), "lightpaint", fields).ok());
    ASSERT_TRUE(renderProject(dir.file("s.json"), dir.file("s_%03d.exr")).ok());
    // Accumulating frame 5 − ambient = Σ of the six short frames − 6 ambients.
    Image sum(160, 90, 3, PixelType::Float);
    for (int f = 0; f < 6; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "s_%03d.exr", f);
        auto img = readImage(dir.file(name));
        ASSERT_TRUE(img.ok());
        Image fl = convert(img->view(), PixelType::Float);
        for (int y = 0; y < 90; ++y)
            for (int x = 0; x < 160 * 3; ++x)
                sum.row<float>(y)[x] += fl.row<float>(y)[x] - s.bundle->ambient().row<float>(y)[x];
    }
    auto last = readImage(dir.file("f_005.exr"));
    ASSERT_TRUE(last.ok());
    Image fl = convert(last->view(), PixelType::Float);
    for (int y = 0; y < 90; ++y)
        for (int x = 0; x < 160 * 3; ++x) fl.row<float>(y)[x] -= s.bundle->ambient().row<float>(y)[x];
    EXPECT_IMAGES_NEAR(fl.view(), sum.view(), 0.01f);  // half-float files
    // A chunk of the accumulating render is bit-identical to the same frames of the full one.
    RenderOptions chunk;
    chunk.frames = FrameRange{3, 4};
    ASSERT_TRUE(renderProject(dir.file("a.json"), dir.file("c_%03d.exr"), chunk).ok());
    auto c = readImage(dir.file("c_004.exr")), full = readImage(dir.file("f_004.exr"));
    ASSERT_TRUE(c.ok() && full.ok());
    EXPECT_TRUE(identical(c->view(), full->view()));
    EXPECT_FALSE(fs::exists(dir.file("c_002.exr")));
}

TEST(LightpaintErrors, AStrokeOutsideTheFrameIsNamed) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    nlohmann::json fields = {{"capture", {{"bundle", fs::absolute(s.dir.file("bundle")).string()}}},
                             {"strokes", {{{"points", {{{"x", 20}, {"y", 40}}, {{"x", 400}, {"y", 45}}}}}}}};
    ASSERT_TRUE(saveDocument(dir.file("p.json"), "lightpaint", fields).ok());
    Status st = renderProject(dir.file("p.json"), dir.file("out.png"));
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("/strokes/0/points/1"), std::string::npos) << st.error().message;
    EXPECT_NE(st.error().message.find("outside the 160x90 frame"), std::string::npos) << st.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
}

TEST(LightpaintErrors, MalformedDocumentsNameThePointer) {
    tl::test::ScratchDir dir;
    auto check = [&](nlohmann::json fields, const std::string& pointer) {
        ASSERT_TRUE(saveDocument(dir.file("p.json"), "lightpaint", fields).ok());
        auto doc = loadDocument(dir.file("p.json"));
        ASSERT_TRUE(doc.ok());
        auto d = readLightpaintDocument(*doc);
        ASSERT_FALSE(d.ok()) << pointer;
        EXPECT_NE(d.error().message.find(pointer), std::string::npos) << d.error().message;
    };
    nlohmann::json cap = {{"bundle", "b"}};
    check({{"exposure", 1}}, "capture");
    check({{"capture", cap}, {"strokes", {{{"points", {{{"x", 1}, {"y", 2}, {"color", {1, 1}}}}}}}}}, "/strokes/0/points/0/color");
    check({{"capture", cap}, {"exposure", -1}}, "/exposure");
    check({{"capture", cap}, {"strokes", {{{"points", nlohmann::json::array()}}}}}, "/strokes/0/points");
    check({{"capture", cap}, {"relight", {{"method", "nearest"}}}}, "/relight/method");
    check({{"capture", cap}, {"strokes", {{{"id", "a"}, {"points", {{{"x", 1}, {"y", 2}}}}}}}, {"animation", {{"stroke", "b"}}}},
          "/animation/stroke");
}

TEST(LightpaintErrors, CorruptAndTooShortCapturesAreRefusedAndLeaveNothing) {
    tl::test::ScratchDir dir;
    std::ofstream(dir.file("corrupt.mkv")) << "this is not a video at all, just text pretending to be one";
    SilentProgress progress;
    Status st = exportCapture({dir.file("corrupt.mkv")}, {}, dir.file("out"), progress);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("corrupt.mkv"), std::string::npos) << st.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out")));

    SampleCaptureParams p;
    p.width = 64;
    p.height = 36;
    p.ambientFrames = 2;
    p.passFrames = 1;  // 4 frames
    ASSERT_TRUE(writeSampleCapture(p, dir.file("short.mkv")).ok());
    st = exportCapture({dir.file("short.mkv")}, {}, dir.file("out"), progress);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("has 4 frames"), std::string::npos) << st.error().message;
    EXPECT_FALSE(fs::exists(dir.file("out")));
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();

    // A capture whose light is there from the first frame has no ambient frames.
    p.ambientFrames = 0;
    p.passFrames = 12;
    ASSERT_TRUE(writeSampleCapture(p, dir.file("lit.mkv")).ok());
    PrepareParams pp;
    st = exportCapture({dir.file("lit.mkv")}, pp, dir.file("out"), progress);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("--ambient-frames"), std::string::npos) << st.error().message;
}

TEST(LightpaintErrors, ABundleOfAnotherVersionSaysToPrepareAgain) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    fs::copy(s.dir.file("bundle"), dir.file("old"), fs::copy_options::recursive);
    std::ifstream in(dir.file("old/bundle.json"));
    nlohmann::json j = nlohmann::json::parse(in);
    in.close();
    j["version"] = 0;
    std::ofstream(dir.file("old/bundle.json")) << j.dump();
    auto b = CaptureBundle::open(dir.file("old"));
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("version 0"), std::string::npos) << b.error().message;
    EXPECT_NE(b.error().message.find("prepare"), std::string::npos);
    // A truncated lighting image is found too.
    j["version"] = 2;
    std::ofstream(dir.file("old/bundle.json")) << j.dump();
    fs::resize_file(dir.file("old/L/000003.tll"), 100);
    b = CaptureBundle::open(dir.file("old"));
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("000003.tll"), std::string::npos) << b.error().message;
    // A manifest naming a file outside its folder, or a FIFO in place of a lighting image, is
    // refused (the open does not wait for a writer).
    fs::copy(s.dir.file("bundle/L/000003.tll"), dir.file("old/L/000003.tll"), fs::copy_options::overwrite_existing);
    ASSERT_TRUE(CaptureBundle::open(dir.file("old")).ok());
    nlohmann::json outside = j;
    outside["lights"][0]["file"] = "../../etc/passwd";
    std::ofstream(dir.file("old/bundle.json")) << outside.dump();
    b = CaptureBundle::open(dir.file("old"));
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("outside its folder"), std::string::npos) << b.error().message;
    std::ofstream(dir.file("old/bundle.json")) << j.dump();
    fs::remove(dir.file("old/L/000003.tll"));
    ASSERT_EQ(::mkfifo(dir.file("old/L/000003.tll").c_str(), 0600), 0);
    b = CaptureBundle::open(dir.file("old"));
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("000003.tll"), std::string::npos) << b.error().message;
}

TEST(LightpaintCommand, PrepareIsRegisteredAndChecksItsArguments) {
    const ModeInfo* mode = findMode("lightpaint");
    ASSERT_NE(mode, nullptr);
    ASSERT_EQ(mode->commands.size(), 1u);
    const ModeCommand& c = mode->commands[0];
    EXPECT_EQ(c.name, "prepare");
    SilentProgress progress;
    auto st = c.run({"video.mkv"}, progress);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().kind, ErrorKind::Usage);
    st = c.run({"-o", "x", "--ambient-frames", "zero", "v.mkv"}, progress);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().kind, ErrorKind::Usage);
    st = c.run({"-o", "x", "--bogus"}, progress);
    EXPECT_EQ(st.error().kind, ErrorKind::Usage);
    // A real run exports a bundle that opens, with the ambient frames given.
    const auto& s = small();
    tl::test::ScratchDir dir;
    st = c.run({s.video, "-o", dir.file("cap"), "--ambient-frames", "4", "--color-space", "gamma2.2", "--quiet"}, progress);
    ASSERT_TRUE(st.ok()) << st.error().message;
    auto b = CaptureBundle::open(dir.file("cap"));
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ((*b)->layers()[0].ambientFrames, 4);
}

TEST(Sculpting, TwoVideosMakeTwoDepthLayers) {
    const auto& s = small();
    tl::test::ScratchDir dir;
    SampleCaptureParams far = s.params;
    far.lightRadius = 2.5f;  // the light appears smaller: farther away
    ASSERT_TRUE(writeSampleCapture(far, dir.file("far.mkv")).ok());
    PrepareParams pp;
    pp.colorSpace = ColorSpace::power(2.2f);
    SilentProgress progress;
    ASSERT_TRUE(exportCapture({s.video, dir.file("far.mkv")}, pp, dir.file("b"), progress).ok());
    auto b = CaptureBundle::open(dir.file("b"));
    ASSERT_TRUE(b.ok());
    ASSERT_EQ((*b)->layers().size(), 2u);
    auto r = Relighter::create(*b, RelightParams{});
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE((*r)->sculpting());
    auto depths = (*r)->sculpt()->layerDepths();
    ASSERT_EQ(depths.size(), 2u);
    EXPECT_NEAR(depths[0], 1.0f, 0.1f);
    EXPECT_GT(depths[1], 1.4f);  // radius 2.5 vs 4.5: about 1.8
    // A light at a far layer's captured position and depth uses that layer's images.
    int far0 = -1;
    for (int i = 0; i < static_cast<int>((*b)->lights().size()); ++i)
        if ((*b)->lights()[i].layer == 1 && far0 < 0 && i > 0 && (*b)->lights()[i].firstFrame > 20) far0 = i;
    ASSERT_GE(far0, 0);
    auto cw = (*r)->columnWeights((*b)->lights()[far0].position, depths[1]);
    float onFar = 0;
    for (const auto& [light, v] : cw)
        if ((*b)->lights()[light].layer == 1) onFar += v[0];
    EXPECT_GT(onFar, 0.5f);
}

}  // namespace tl::lightpaint
