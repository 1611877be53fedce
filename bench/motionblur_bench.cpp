// The motion blur mode at 960x540 and 1920x1080 on the demo's street photo (sample_photo.h,
// scaled): segmentation (rectangle around the car and the ball, 5 GrabCut iterations, the
// two-layer recursion from the demo's scribbles), the uniform object blur with occlusion
// handling (composite of the car and the ball with their masks given), segmentation and blur
// together (the issue's ≤ 1 s target at 960x540), a whole-image 40 px blur at 30° (compare
// with bench/motionblur_peers.sh, GEGL's motion-blur-linear), and the multi-directional blur
// including the diffusion of eight spin annotations (≤ 2 s target at 1080p).
//
// The studio page's path (BM_Page*): a project on disk rendered as the page renders its
// preview (the mode's render into an EXR read back, a half-size proxy first, the labels from
// the project's cache or the incremental segmentation session): an added scribble until the
// selection overlay has its new labels, and a changed motion vector until the full-size preview.
//
//   build-motionblur/bench/motionblur_bench [--benchmark_filter=...]
//
// Run it with nothing else busy and note `uptime` beside the numbers.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include <chrono>
#include <filesystem>

#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "core/progress.h"
#include "motionblur/selection_session.h"
#include "motionblur/composite.h"
#include "motionblur/fields.h"
#include "motionblur/kernels.h"
#include "motionblur/render.h"
#include "motionblur/sample_photo.h"

namespace {

using namespace tl;
using namespace tl::motionblur;

const JsonLocation kAt{"bench.json", ""};

struct Input {
    Image linear, encoded;
};

const Input& photo(int w) {
    static Input small, large;
    Input& in = w == 960 ? small : large;
    if (in.linear.empty()) {
        in.linear = renderSamplePhoto(w, w * 9 / 16);
        Image e = in.linear.clone();
        encodeInPlace(e.view(), ColorSpace::srgb());
        in.encoded = convert(e.view(), PixelType::U8);
    }
    return in;
}

/// The demo's street document, scaled from 640 × 360 to width w.
MotionBlurDocument streetDocument(int w) {
    float s = w / 640.0f;
    auto P = [s](float x, float y) { return std::vector<float>{x * s, y * s}; };
    MotionBlurDocument d;
    d.rect = {130 * s, 150 * s, 420 * s, 310 * s};
    d.scribbles.push_back({0, {P(140, 160), P(410, 160)}, 10 * s});
    d.scribbles.push_back({0, {P(140, 300), P(300, 300)}, 10 * s});
    d.scribbles.push_back({1, {P(160, 235), P(250, 235), P(320, 215)}, 8 * s});
    d.scribbles.push_back({1, {P(190, 262), P(190, 274)}, 6 * s});
    d.scribbles.push_back({1, {P(250, 185), P(300, 185)}, 6 * s});
    d.scribbles.push_back({2, {P(350, 255), P(395, 270)}, 10 * s});
    ObjectSpec car;
    car.id = "car";
    car.layer = 1;
    car.at = P(240, 240);
    car.motion.type = MotionType::Vector;
    car.motion.vector = {40.0f * s, 0.0f};
    ObjectSpec ball;
    ball.id = "ball";
    ball.layer = 2;
    ball.at = P(372, 262);
    ball.motion.type = MotionType::Vector;
    ball.motion.vector = {-20.0f * s, 10.0f * s};
    d.objects = {car, ball};
    return d;
}

void BM_Segmentation(benchmark::State& state) {
    int w = static_cast<int>(state.range(0));
    const Input& in = photo(w);
    MotionBlurDocument d = streetDocument(w);
    SilentProgress progress;
    for (auto _ : state) {
        auto scene = buildScene(d, in.encoded.view(), {}, kAt, progress);
        if (!scene) state.SkipWithError(scene.error().message.c_str());
        benchmark::DoNotOptimize(scene);
    }
}
BENCHMARK(BM_Segmentation)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_UniformObjectBlur(benchmark::State& state) {
    int w = static_cast<int>(state.range(0));
    const Input& in = photo(w);
    MotionBlurDocument d = streetDocument(w);
    SilentProgress progress;
    auto scene = buildScene(d, in.encoded.view(), {}, kAt, progress);
    if (!scene) return state.SkipWithError(scene.error().message.c_str());
    for (auto _ : state) {
        auto objects = buildLayerObjects(d, *scene, kAt, progress);
        CompositeInput ci;
        ci.photo = in.linear.view();
        ci.depth = &scene->depth;
        ci.objects = std::move(*objects);
        ci.fill = state.range(1) == 0 ? RevealedFill::Patch : RevealedFill::Mirror;
        auto out = compositeLayers(ci, progress);
        benchmark::DoNotOptimize(out);
    }
}
// Arg 1: the revealed background's fill, 0 = patch (the default), 1 = mirror (side by side).
BENCHMARK(BM_UniformObjectBlur)->Args({960, 0})->Args({960, 1})->Args({1920, 0})->Args({1920, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SegmentationAndUniformBlur(benchmark::State& state) {
    int w = static_cast<int>(state.range(0));
    const Input& in = photo(w);
    MotionBlurDocument d = streetDocument(w);
    SilentProgress progress;
    for (auto _ : state) {
        auto out = renderPhoto(d, in.encoded.view(), ColorSpace::srgb(), {}, kAt, progress);
        if (!out) state.SkipWithError(out.error().message.c_str());
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_SegmentationAndUniformBlur)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WholeImageBlur40px30deg(benchmark::State& state) {
    int w = static_cast<int>(state.range(0));
    const Input& in = photo(w);
    float t = 30.0f * std::numbers::pi_v<float> / 180.0f;
    glm::vec2 v = 40.0f * glm::vec2(std::cos(t), -std::sin(t));
    Kernel k = psfFromSegment(-0.5f * v, 0.5f * v);
    Image out(in.linear.width(), in.linear.height(), 3, PixelType::Float);
    for (auto _ : state) {
        convolve(in.linear.view(), k, out.view());
        benchmark::ClobberMemory();
    }
}
BENCHMARK(BM_WholeImageBlur40px30deg)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MultiDirectional(benchmark::State& state) {
    int w = static_cast<int>(state.range(0));
    const Input& in = photo(w);
    int h = in.linear.height();
    MotionBlurDocument d;
    d.background.motion.type = MotionType::Field;
    glm::vec2 c(w * 0.5f, h * 0.5f);
    float R = h * 0.3f, L = h * 0.06f;
    for (int i = 0; i < 8; ++i) {
        float th = i * std::numbers::pi_v<float> / 4;
        glm::vec2 p = c + R * glm::vec2(std::cos(th), std::sin(th)), tg(-std::sin(th), std::cos(th));
        glm::vec2 a = p - 0.5f * L * tg, b = p + 0.5f * L * tg;
        d.background.motion.segments.push_back(FieldSegment{{a.x, a.y}, {b.x, b.y}});
    }
    SilentProgress progress;
    for (auto _ : state) {
        auto out = renderPhoto(d, in.linear.view(), ColorSpace::linear(), {}, kAt, progress);
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_MultiDirectional)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

/// The street document as a project file beside its photo (a PNG), in a fresh folder.
struct PageProject {
    std::filesystem::path folder;
    nlohmann::json root;
    explicit PageProject(int w) {
        folder = std::filesystem::temp_directory_path() / ("timelight-page-bench-" + std::to_string(w));
        std::filesystem::remove_all(folder);
        std::filesystem::create_directories(folder);
        (void)writeImage((folder / "street.png").string(), photo(w).encoded.view());
        root = writeFields(streetDocument(w));
        root["photo"] = {{"path", "street.png"}};
    }
    ~PageProject() { std::filesystem::remove_all(folder); }
    /// Render as the page does (scale 1 or its proxy), reading the preview back.
    double render(double scale) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::string path = (folder / "page.json").string();
        LoadedDocument doc;
        doc.path = path;
        doc.folder = folder;
        doc.mode = "motionblur";
        doc.root = root;
        RenderOptions o;
        o.quiet = true;
        o.gpu = "none";
        o.scale = scale;
        SilentProgress p;
        const std::string out = (folder / "preview.exr").string();
        if (Status s = findMode("motionblur")->render(RenderJob{doc, out, o}, p); !s) throw std::runtime_error(s.error().message);
        auto back = readImage(out);
        benchmark::DoNotOptimize(back);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
};

void BM_PageScribbleToSelectionOverlay(benchmark::State& state) {
    const int w = static_cast<int>(state.range(0));
    const float s = w / 640.0f;
    PageProject page(w);
    std::chrono::steady_clock::time_point kept;
    static bool listening = false;
    static std::chrono::steady_clock::time_point* keptAt = nullptr;
    keptAt = &kept;
    if (!listening) motionblur::addSelectionListener([] { if (keptAt) *keptAt = std::chrono::steady_clock::now(); });
    listening = true;
    page.render(0.5);  // the session holds the document
    double proxy = 0;
    int i = 0;
    for (auto _ : state) {
        // Short scribbles the user adds one by one, on the car (layer 1) and the road (background).
        const float x = 170.0f + float(i % 12) * 10.0f;
        nlohmann::json sc = i % 2 ? nlohmann::json{{"label", "background"}, {"points", {{x * s, 300 * s}, {(x + 8) * s, 300 * s}}}, {"width_px", 6 * s}}
                                  : nlohmann::json{{"label", "layer1"}, {"points", {{x * s, 232 * s}, {(x + 8) * s, 232 * s}}}, {"width_px", 6 * s}};
        page.root["scribbles"].push_back(sc);
        ++i;
        const auto t0 = std::chrono::steady_clock::now();
        proxy += page.render(0.5);
        state.SetIterationTime(std::chrono::duration<double>(kept - t0).count());
    }
    keptAt = nullptr;
    state.counters["proxy_shown_ms"] = benchmark::Counter(1e3 * proxy / double(state.iterations()));
    const motionblur::SessionCounts c = motionblur::sessionCounts();
    state.counters["incremental_scribbles"] = c.scribblesAdded;
}
BENCHMARK(BM_PageScribbleToSelectionOverlay)->Arg(960)->Arg(1920)->Iterations(12)->Unit(benchmark::kMillisecond)->UseManualTime();

void BM_PageVectorToFullPreview(benchmark::State& state) {
    const int w = static_cast<int>(state.range(0));
    const float s = w / 640.0f;
    PageProject page(w);
    page.render(1.0);  // segmented once, into the project's cache
    double proxy = 0;
    int i = 0;
    for (auto _ : state) {
        page.root["objects"][0]["motion"]["vector"] = {(30.0f + float(i++ % 20)) * s, 4.0f * s};
        const double p = page.render(0.5);
        proxy += p;
        state.SetIterationTime(p + page.render(1.0));
    }
    state.counters["proxy_shown_ms"] = benchmark::Counter(1e3 * proxy / double(state.iterations()));
}
BENCHMARK(BM_PageVectorToFullPreview)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseManualTime();

BENCHMARK_MAIN();
