// Light painting (docs/lightpaint.md): capture preparation per frame at 960x540 and 1920x1080
// (the dissertation's Matlab: 5 s and 20 s per frame; targets here ≤ 0.5 s and ≤ 2 s), adding a
// 200-sample stroke and redisplaying at 960x540 (target ≤ 30 ms on the CPU), a full re-render of
// a 5000-sample painting, the studio's incremental preview during a recorded brush drag and when
// one control point of a 20-stroke painting moves (targets: median ≤ 16 ms, 95th percentile
// ≤ 33 ms per pointer event; ≤ 100 ms per control-point edit), and the peak resident memory of
// preparing 10 s and 30 s 1080p captures (each in a child process, getrusage RUSAGE_CHILDREN
// maxrss; it must not grow with the length).
//
//   build-X/bench/lightpaint_bench [--benchmark_filter=...]
//   TL_LIGHTPAINT_PEAK_SECONDS="10,30" (default) sets the capture lengths of the memory runs.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/document/document.h"
#include "lightpaint/preview.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "lightpaint/strokes.h"

namespace {

using namespace tl;
using namespace tl::lightpaint;
namespace fs = std::filesystem;

const fs::path& benchDir() {
    static const fs::path d = [] {
        fs::path p = fs::temp_directory_path() / ("timelight-lightpaint-bench-" + std::to_string(::getpid()));
        fs::create_directories(p);
        return p;
    }();
    return d;
}

SampleCaptureParams captureParams(int w, int h, int passFrames) {
    SampleCaptureParams p;
    p.width = w;
    p.height = h;
    p.passFrames = passFrames;
    p.ambientFrames = 6;
    p.heightPx = 0.35f * w;
    p.lightRadius = 0.015f * w;
    p.wavePeriod = 40.0f;
    return p;
}

/// A capture video (made once per size).
std::string captureVideo(int w, int h, int passFrames) {
    static std::map<std::string, std::string> made;
    const std::string key = std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(passFrames);
    auto it = made.find(key);
    if (it != made.end()) return it->second;
    const std::string path = (benchDir() / ("capture-" + key + ".mkv")).string();
    Status s = writeSampleCapture(captureParams(w, h, passFrames), path);
    if (!s) std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return made[key] = path;
}

PrepareParams prepareParams() {
    PrepareParams p;
    p.colorSpace = ColorSpace::power(2.2f);
    return p;
}

void BM_PreparePerFrame(benchmark::State& state) {
    const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
    const int passFrames = 60;  // 2 s per pass at 30 fps: 15 px/frame at 960, 30 at 1080p
    const std::string video = captureVideo(w, h, passFrames);
    const int frames = sampleFrameCount(captureParams(w, h, passFrames));
    double wall = 0;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        const fs::path out = benchDir() / "prepared";
        SilentProgress progress;
        Status s = exportCapture({video}, prepareParams(), out, progress);
        if (!s) {
            std::fprintf(stderr, "prepare: %s\n", s.error().message.c_str());
            state.SkipWithError("prepare failed");
            break;
        }
        wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        state.PauseTiming();
        fs::remove_all(out);
        state.ResumeTiming();
    }
    state.counters["frames"] = frames;
    state.counters["wall_s_per_frame"] = wall / (static_cast<double>(frames) * state.iterations());
    state.counters["s_per_frame"] = benchmark::Counter(static_cast<double>(frames) * state.iterations(),
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PreparePerFrame)->Args({960, 540})->Args({1920, 1080})->Unit(benchmark::kMillisecond)->Iterations(1);

/// A prepared 960x540 capture (60 frames per pass), opened.
std::shared_ptr<Relighter> relighter960(bool personAware) {
    static std::shared_ptr<CaptureBundle> bundle = [] {
        const std::string video = captureVideo(960, 540, 60);
        const fs::path out = benchDir() / "bundle960";
        SilentProgress progress;
        if (!fs::exists(out)) {
            Status s = exportCapture({video}, prepareParams(), out, progress);
            if (!s) std::fprintf(stderr, "%s\n", s.error().message.c_str());
        }
        auto b = CaptureBundle::open(out);
        return b ? *b : nullptr;
    }();
    if (!bundle) return nullptr;
    RelightParams rp;
    rp.personAware = personAware;
    auto r = Relighter::create(bundle, rp);
    return r ? *r : nullptr;
}

Stroke strokeOf(int samples, float y0, float seed) {
    Stroke s;
    s.spacingPx = 2.0f;
    for (int k = 0; k <= 4; ++k) {
        ControlPoint p;
        p.x = 100.0f + k * (2.0f * samples / 4.0f) * 0.97f;
        p.y = y0 + 40.0f * std::sin(seed + k);
        p.intensity = 0.01f;
        s.points.push_back(p);
    }
    s.kind = StrokeKind::Spline;
    return s;
}

void BM_AddStrokeAndRedisplay960(benchmark::State& state) {
    auto r = relighter960(state.range(0) != 0);
    if (!r) { state.SkipWithError("no bundle"); return; }
    Painting painting(r);
    std::vector<LightSample> samples = sampleStroke(strokeOf(200, 270.0f, 0.3f));
    samples.resize(std::min<std::size_t>(samples.size(), 200));
    for (auto _ : state) {
        if (!painting.add(samples).ok()) state.SkipWithError("add failed");
        Image shown = painting.compose(1.0f, 1.0f, Starburst{});
        benchmark::DoNotOptimize(shown.view().data());
    }
    state.counters["samples"] = static_cast<double>(samples.size());
    state.counters["images_touched"] = static_cast<double>(painting.coefficients(samples).terms().size());
}
BENCHMARK(BM_AddStrokeAndRedisplay960)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FullRerender5000Samples960(benchmark::State& state) {
    auto r = relighter960(true);
    if (!r) { state.SkipWithError("no bundle"); return; }
    std::vector<std::vector<LightSample>> strokes;
    std::size_t n = 0;
    for (int k = 0; n < 5000; ++k) {
        auto v = sampleStroke(strokeOf(200, 120.0f + (k % 12) * 25.0f, 0.7f * k));
        v.resize(std::min<std::size_t>(v.size(), 5000 - n));
        n += v.size();
        strokes.push_back(std::move(v));
    }
    for (auto _ : state) {
        Painting painting(r);
        if (!painting.add(strokes).ok()) state.SkipWithError("add failed");
        Image shown = painting.compose(1.0f, 1.0f, Starburst{});
        benchmark::DoNotOptimize(shown.view().data());
    }
    state.counters["samples"] = static_cast<double>(n);
}
BENCHMARK(BM_FullRerender5000Samples960)->Unit(benchmark::kMillisecond)->Iterations(3);

/// A light painting document on the 960x540 bundle with `strokes` (JSON), as the studio hands it
/// to its preview: the project's path and its root.
LoadedDocument paintingOn960(const nlohmann::json& strokes) {
    static const bool made = relighter960(true) != nullptr;  // makes the bundle, once
    if (!made) return {};
    static const std::string project = (benchDir() / "painting.json").string();
    nlohmann::json root = {{"capture", {{"bundle", (benchDir() / "bundle960").string()}}}, {"strokes", strokes}};
    if (!fs::exists(project) && !saveDocument(project, "lightpaint", root).ok()) std::fprintf(stderr, "could not save\n");
    auto doc = loadDocument(project);
    if (!doc) return {};
    doc->root = root;
    doc->root["timelight"] = 1;
    doc->root["mode"] = "lightpaint";
    return *doc;
}

nlohmann::json pointJson(float x, float y) { return {{"x", x}, {"y", y}, {"intensity", 0.05}, {"thickness", 3}}; }

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

/// The page's preview path for a brush drag: a 2-second freehand drag (120 pointer events at
/// 60 Hz, 5 px apart, over a painting of 20 strokes), each event's document (the strokes and the
/// stroke so far) through LightpaintPreview::update to the composed image B shows. Reports the
/// median and 95th percentile per event (the studio's texture upload and paint come on top).
void BM_PreviewBrushDrag960(benchmark::State& state) {
    nlohmann::json strokes = nlohmann::json::array();
    for (int k = 0; k < 20; ++k) {
        nlohmann::json pts = nlohmann::json::array();
        for (int i = 0; i <= 4; ++i) pts.push_back(pointJson(100.0f + 180.0f * i, 60.0f + 20.0f * k + 15.0f * std::sin(float(k + i))));
        strokes.push_back({{"kind", "spline"}, {"points", pts}});
    }
    std::vector<double> perEvent;
    for (auto _ : state) {
        LightpaintPreview preview;
        SilentProgress progress;
        RenderOptions o;
        o.gpu = "none";
        o.quiet = true;
        if (!preview.update(paintingOn960(strokes), o, progress).ok()) { state.SkipWithError("first update failed"); return; }
        nlohmann::json drag = nlohmann::json::array();
        for (int e = 0; e < 120; ++e) {
            drag.push_back(pointJson(120.0f + 5.0f * e, 270.0f + 60.0f * std::sin(e / 12.0f)));
            if (drag.size() < 2) continue;
            nlohmann::json all = strokes;
            all.push_back({{"kind", "polyline"}, {"points", drag}});
            const auto t0 = std::chrono::steady_clock::now();
            auto img = preview.update(paintingOn960(all), o, progress);
            perEvent.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            if (!img) { state.SkipWithError("update failed"); return; }
            benchmark::DoNotOptimize(img->view().data());
        }
    }
    state.counters["median_ms"] = percentile(perEvent, 0.5);
    state.counters["p95_ms"] = percentile(perEvent, 0.95);
    state.counters["events"] = static_cast<double>(perEvent.size());
}
BENCHMARK(BM_PreviewBrushDrag960)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Moving one control point of a 20-stroke painting, through the preview (the stroke changes
/// from its first light that moves; the rest is kept).
void BM_PreviewMoveAControlPoint960(benchmark::State& state) {
    auto strokesWith = [](float dy) {
        nlohmann::json strokes = nlohmann::json::array();
        for (int k = 0; k < 20; ++k) {
            nlohmann::json pts = nlohmann::json::array();
            for (int i = 0; i <= 4; ++i)
                pts.push_back(pointJson(100.0f + 180.0f * i, 60.0f + 20.0f * k + (k == 10 && i == 2 ? dy : 0.0f)));
            strokes.push_back({{"kind", "spline"}, {"points", pts}});
        }
        return strokes;
    };
    LightpaintPreview preview;
    SilentProgress progress;
    RenderOptions o;
    o.gpu = "none";
    o.quiet = true;
    if (!preview.update(paintingOn960(strokesWith(0)), o, progress).ok()) { state.SkipWithError("first update failed"); return; }
    float dy = 0;
    for (auto _ : state) {
        dy = dy == 0 ? 12.0f : 0.0f;
        auto img = preview.update(paintingOn960(strokesWith(dy)), o, progress);
        if (!img) { state.SkipWithError("update failed"); return; }
        benchmark::DoNotOptimize(img->view().data());
    }
}
BENCHMARK(BM_PreviewMoveAControlPoint960)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// Peak RSS (MiB) of preparing a 1080p capture of `seconds` at 30 fps, in a child process.
double peakPrepareMiB(int seconds) {
    const int passFrames = (seconds * 30 - 6) / 2;
    const std::string video = captureVideo(1920, 1080, passFrames);
    int fds[2];
    if (::pipe(fds) != 0) return -1;
    const pid_t pid = ::fork();
    if (pid == 0) {
        // The child's own peak (RUSAGE_SELF), reported through the pipe: each length measured alone.
        ::close(fds[0]);
        const fs::path out = benchDir() / ("peak-" + std::to_string(seconds));
        SilentProgress progress;
        Status s = exportCapture({video}, prepareParams(), out, progress);
        if (!s) std::fprintf(stderr, "prepare: %s\n", s.error().message.c_str());
        struct rusage ru {};
        ::getrusage(RUSAGE_SELF, &ru);
        const long kb = s ? ru.ru_maxrss : -1;
        [[maybe_unused]] auto n = ::write(fds[1], &kb, sizeof kb);
        std::error_code ec;
        fs::remove_all(out, ec);
        std::_Exit(s ? 0 : 1);
    }
    ::close(fds[1]);
    long kb = -1;
    [[maybe_unused]] auto n = ::read(fds[0], &kb, sizeof kb);
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return kb / 1024.0;
}

void BM_PeakMemoryPrepare1080(benchmark::State& state) {
    const int seconds = static_cast<int>(state.range(0));
    double mib = 0;
    for (auto _ : state) mib = peakPrepareMiB(seconds);
    state.counters["capture_s"] = seconds;
    state.counters["peak_MiB"] = mib;
}

void registerPeak() {
    const char* env = std::getenv("TL_LIGHTPAINT_PEAK_SECONDS");
    std::stringstream ss(env ? env : "10,30");
    std::string item;
    auto* b = benchmark::RegisterBenchmark("BM_PeakMemoryPrepare1080", BM_PeakMemoryPrepare1080);
    while (std::getline(ss, item, ',')) b->Arg(std::stoi(item));
    b->Unit(benchmark::kSecond)->Iterations(1);
}

}  // namespace

int main(int argc, char** argv) {
    registerPeak();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::error_code ec;
    fs::remove_all(benchDir(), ec);
    return 0;
}
