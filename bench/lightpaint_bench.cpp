// Light painting (docs/lightpaint.md): capture preparation per frame at 960x540 and 1920x1080
// (the dissertation's Matlab: 5 s and 20 s per frame; targets here ≤ 0.5 s and ≤ 2 s), adding a
// 200-sample stroke and redisplaying at 960x540 (target ≤ 30 ms on the CPU), a full re-render of
// a 5000-sample painting, the studio's incremental preview during a recorded brush drag and when
// one control point of a 20-stroke painting moves (targets: median ≤ 16 ms, 95th percentile
// ≤ 33 ms per pointer event; ≤ 100 ms per control-point edit), and the peak resident memory of
// preparing 10 s and 30 s 1080p captures (each in a child process, getrusage RUSAGE_CHILDREN
// maxrss; it must not grow with the length), and the lighting images' storage at 1080p (bytes per
// image and per minute at 30 fps, encode and decode time, the relit strokes' PSNR against raw
// halves). The 960x540 painting benchmarks run on both storages side by side: the compressed
// bundle (version 2, what prepare writes) and raw halves (version 1).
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
#include <fstream>
#include <sstream>
#include <string>

#include "core/document/document.h"
#include "lightpaint/capture/light_codec.h"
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

const char* storageName(LightStorage s) { return s == LightStorage::Raw ? "bundle960-raw" : "bundle960"; }

/// A prepared 960x540 capture (60 frames per pass), opened: its lighting images compressed
/// (bundle version 2, the default) or raw halves (version 1), so the same run times both.
std::shared_ptr<Relighter> relighter960(bool personAware, LightStorage storage = LightStorage::Compressed) {
    static std::map<LightStorage, std::shared_ptr<CaptureBundle>> bundles;
    auto& bundle = bundles[storage];
    if (!bundle) {
        const std::string video = captureVideo(960, 540, 60);
        const fs::path out = benchDir() / storageName(storage);
        SilentProgress progress;
        if (!fs::exists(out)) {
            Status s = exportCapture({video}, prepareParams(), out, progress, storage);
            if (!s) std::fprintf(stderr, "%s\n", s.error().message.c_str());
        }
        auto b = CaptureBundle::open(out);
        if (b) bundle = *b;
    }
    if (!bundle) return nullptr;
    RelightParams rp;
    rp.personAware = personAware;
    auto r = Relighter::create(bundle, rp);
    return r ? *r : nullptr;
}

LightStorage storageArg(std::int64_t a) { return a ? LightStorage::Raw : LightStorage::Compressed; }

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
    auto r = relighter960(state.range(0) != 0, storageArg(state.range(1)));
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
// Args: person-aware, raw storage (1: version 1's halves, 0: compressed).
BENCHMARK(BM_AddStrokeAndRedisplay960)->Args({1, 0})->Args({1, 1})->Args({0, 0})->Args({0, 1})->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FullRerender5000Samples960(benchmark::State& state) {
    auto r = relighter960(true, storageArg(state.range(0)));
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
// Arg: raw storage. The first iteration of the compressed bundle decodes the images it touches.
BENCHMARK(BM_FullRerender5000Samples960)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

/// A light painting document on the 960x540 bundle with `strokes` (JSON), as the studio hands it
/// to its preview: the project's path and its root.
LoadedDocument paintingOn960(const nlohmann::json& strokes, LightStorage storage = LightStorage::Compressed) {
    static std::map<LightStorage, bool> made;  // the bundle, made once (not timed in the events)
    if (!made.count(storage)) made[storage] = relighter960(true, storage) != nullptr;
    if (!made[storage]) return {};
    static const std::string project = (benchDir() / "painting.json").string();
    nlohmann::json root = {{"capture", {{"bundle", (benchDir() / storageName(storage)).string()}}}, {"strokes", strokes}};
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
    const LightStorage storage = storageArg(state.range(0));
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
        if (!preview.update(paintingOn960(strokes, storage), o, progress).ok()) { state.SkipWithError("first update failed"); return; }
        nlohmann::json drag = nlohmann::json::array();
        for (int e = 0; e < 120; ++e) {
            drag.push_back(pointJson(120.0f + 5.0f * e, 270.0f + 60.0f * std::sin(e / 12.0f)));
            if (drag.size() < 2) continue;
            nlohmann::json all = strokes;
            all.push_back({{"kind", "polyline"}, {"points", drag}});
            const auto t0 = std::chrono::steady_clock::now();
            auto img = preview.update(paintingOn960(all, storage), o, progress);
            perEvent.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            if (!img) { state.SkipWithError("update failed"); return; }
            benchmark::DoNotOptimize(img->view().data());
        }
    }
    state.counters["median_ms"] = percentile(perEvent, 0.5);
    state.counters["p95_ms"] = percentile(perEvent, 0.95);
    state.counters["events"] = static_cast<double>(perEvent.size());
}
// Arg: raw storage (each iteration opens the bundle anew: the compressed one decodes what the
// first update's 20 strokes touch, then the drag's new images as it reaches them).
BENCHMARK(BM_PreviewBrushDrag960)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Moving one control point of a 20-stroke painting, through the preview (the stroke changes
/// from its first light that moves; the rest is kept).
void BM_PreviewMoveAControlPoint960(benchmark::State& state) {
    const LightStorage storage = storageArg(state.range(0));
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
    if (!preview.update(paintingOn960(strokesWith(0), storage), o, progress).ok()) { state.SkipWithError("first update failed"); return; }
    float dy = 0;
    for (auto _ : state) {
        dy = dy == 0 ? 12.0f : 0.0f;
        auto img = preview.update(paintingOn960(strokesWith(dy), storage), o, progress);
        if (!img) { state.SkipWithError("update failed"); return; }
        benchmark::DoNotOptimize(img->view().data());
    }
}
BENCHMARK(BM_PreviewMoveAControlPoint960)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// The lighting images' storage at 1080p: a short 1080p capture (46 frames, the light moving
/// 96 px a frame) prepared with raw halves; each image encoded as prepare does (timed), decoded
/// (timed), and a compressed copy of the bundle made from them, so that the relit strokes can be
/// compared (PSNR where the light reaches: the raw relit lighting above 1 % of its maximum, peak
/// that maximum). Arg: the capture's sensor noise in 8-bit code values × 10.
void BM_LightingStorage1080(benchmark::State& state) {
    const float noise = static_cast<float>(state.range(0)) / 10.0f;
    SampleCaptureParams cp = captureParams(1920, 1080, 20);
    cp.noise = noise;
    const std::string key = "storage1080-" + std::to_string(state.range(0));
    const std::string video = (benchDir() / (key + ".mkv")).string();
    const fs::path raw = benchDir() / (key + "-raw"), packed = benchDir() / (key + "-packed");
    SilentProgress progress;
    Status made = writeSampleCapture(cp, video);
    if (made) made = exportCapture({video}, prepareParams(), raw, progress, LightStorage::Raw);
    if (!made) {
        std::fprintf(stderr, "%s\n", made.error().message.c_str());
        state.SkipWithError("prepare failed");
        return;
    }
    auto rawBundle = CaptureBundle::open(raw);
    if (!rawBundle) { state.SkipWithError("open failed"); return; }
    const int n = static_cast<int>((*rawBundle)->lights().size());
    double bytes = 0, encodeMs = 0, decodeMs = 0;
    fs::create_directories(packed / "L");
    fs::copy_file(raw / "ambient_0.exr", packed / "ambient_0.exr");
    for (auto _ : state) {
        bytes = encodeMs = decodeMs = 0;
        for (int i = 0; i < n; ++i) {
            auto L = (*rawBundle)->light(i);
            if (!L) { state.SkipWithError("read failed"); return; }
            const auto t0 = std::chrono::steady_clock::now();
            const std::vector<std::uint8_t> file = encodeLightImage(L->view);
            const auto t1 = std::chrono::steady_clock::now();
            auto layout = readLightLayout(file, 1920, 1080, "x");
            Image out = Image::uninitialized({1920, 1080, 3, PixelType::Half});
            if (!layout || !decodeLightImage(file, *layout, out.view(), "x").ok()) { state.SkipWithError("decode failed"); return; }
            const auto t2 = std::chrono::steady_clock::now();
            encodeMs += std::chrono::duration<double, std::milli>(t1 - t0).count();
            decodeMs += std::chrono::duration<double, std::milli>(t2 - t1).count();
            bytes += static_cast<double>(file.size());
            std::FILE* f = std::fopen((packed / lightFileName(i, LightStorage::Compressed)).c_str(), "wb");
            if (f) {
                std::fwrite(file.data(), 1, file.size(), f);
                std::fclose(f);
            }
        }
    }
    // The compressed copy's manifest: the raw one's, version 2, the new file names.
    std::ifstream in(raw / "bundle.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["version"] = kBundleVersion;
    for (std::size_t i = 0; i < j["lights"].size(); ++i) j["lights"][i]["file"] = lightFileName(static_cast<int>(i), LightStorage::Compressed);
    std::ofstream(packed / "bundle.json") << j.dump();
    auto packedBundle = CaptureBundle::open(packed);
    if (!packedBundle) { state.SkipWithError(packedBundle.error().message.c_str()); return; }
    std::vector<LightSample> samples;
    for (int k = 0; k < 4; ++k) {
        auto v = sampleStroke(strokeOf(900, 300.0f + 150.0f * k, 0.5f * k));
        samples.insert(samples.end(), v.begin(), v.end());
    }
    auto relit = [&](const std::shared_ptr<CaptureBundle>& b) {
        auto r = Relighter::create(b, RelightParams{});
        Painting p(*r);
        if (!p.add(samples, false).ok()) std::fprintf(stderr, "add failed\n");
        return p.lighting().clone();
    };
    const Image a = relit(*rawBundle), b = relit(*packedBundle);
    double peak = 0, se = 0, count = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const float* r = a.row<float>(y) + 3 * x;
            peak = std::max(peak, (r[0] + r[1] + r[2]) / 3.0);
        }
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const float* r = a.row<float>(y) + 3 * x;
            const float* t = b.row<float>(y) + 3 * x;
            if ((r[0] + r[1] + r[2]) / 3.0 < 0.01 * peak) continue;
            for (int c = 0; c < 3; ++c) se += (double(r[c]) - t[c]) * (double(r[c]) - t[c]);
            count += 3;
        }
    const double perImage = bytes / n;
    state.counters["noise_codes"] = noise;
    state.counters["images"] = n;
    state.counters["raw_MB_per_image"] = 1920.0 * 1080 * 6 / 1e6;
    state.counters["MB_per_image"] = perImage / 1e6;
    state.counters["bytes_per_px"] = perImage / (1920.0 * 1080);
    state.counters["GB_per_min_30fps"] = perImage * 1800 / 1e9;
    state.counters["encode_ms"] = encodeMs / n;
    state.counters["decode_ms"] = decodeMs / n;
    state.counters["psnr_lit_dB"] = 10.0 * std::log10(peak * peak / (se / count));
    state.counters["lit_fraction"] = count / 3 / (1920.0 * 1080);
}
BENCHMARK(BM_LightingStorage1080)->Arg(0)->Arg(15)->Unit(benchmark::kSecond)->Iterations(1);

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
