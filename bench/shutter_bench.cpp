// Shutter mode benchmarks (Tables 4.1/4.2 of the dissertation on this machine): shutter
// interpolation and compositing at full HD and 4K for N = 2, 3, 4 shutters and Τ = 8…64, naive vs
// search-space shrinking vs 2×2 aggregation vs the coefficient LUT, on the CPU and on OSMesa; the
// diffusion of two lines and two lassos; the box shutter as a direct sum and as a running sum
// (compare with bench/shutter_peers.sh, ffmpeg tmix); playback at 960×540.
//
// The studio page's path (BM_Page*): the demo's project on a 960×540, 96-frame EXR clip on disk,
// rendered as the page renders its timeline's frames — one ShutterFrameRenderer kept across
// frames, the document read again whenever it changed — window 16, N = 3 (the sharp default, the
// long exposure lasso, the echo scribble): playback of the output (every 8th frame) with the
// scribble static or keyframed, the first pass decoding the clip ("cold") and the next ones from
// the frame cache; and an edit (a bar of a shutter dragged, a scribble added) to the updated frame.
//
// Frames: RGBA half, a pool of 8 distinct frames cycled over the window (8 × 16.6 MB at full HD is
// far beyond the caches, so the sum stays memory-bound without gigabytes of input).
// The exact methods are timed on a band of rows and scaled to the frame (counter frame_ms); the
// LUT path and the box sums run on whole frames, and report the bytes they read (GBps) so the
// bandwidth bound can be checked against the machine's ~27 GB/s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include <filesystem>
#include <unistd.h>

#include "core/cache/frame_cache.h"
#include "core/document/document.h"
#include "core/image/image.h"
#include "core/io/image_io.h"
#include "core/progress.h"
#include "shutter/frame_renderer.h"
#include "shutter/render.h"
#include "shutter/sample_clip.h"
#include "gpu/select.h"
#include "shutter/coefficients.h"
#include "temporal/gpu_temporal_sum.h"
#include "temporal/lut.h"
#include "temporal/temporal_sum.h"

using namespace tl;
using namespace tl::temporal;

namespace {

struct Res {
    int w, h;
};
Res resolution(int r) { return r == 0 ? Res{1920, 1080} : r == 1 ? Res{3840, 2160} : Res{960, 540}; }

const std::vector<Image>& pool(int r) {
    static std::vector<Image> p[3];
    if (p[r].empty()) {
        Res s = resolution(r);
        for (int k = 0; k < 8; ++k) {
            Image f(s.w, s.h, 4, PixelType::Half);
            for (int y = 0; y < s.h; ++y) {
                half* row = f.row<half>(y);
                for (int x = 0; x < s.w * 4; ++x) row[x] = half(float((x * 7 + y * 13 + k * 31) % 255) / 255.f);
            }
            p[r].push_back(std::move(f));
        }
    }
    return p[r];
}

std::vector<ShutterFunction> shutters(int n, int window) {
    std::vector<ShutterFunction> s = {deltaShutter(0, window), boxShutter(window), deltaShutter(window - 1, window),
                                      boxShutter(window / 2, window)};
    s.resize(static_cast<std::size_t>(n));
    return s;
}

CoefficientMap smoothMap(int w, int h, int n) {
    CoefficientMap c{w, h, n, std::vector<float>(static_cast<std::size_t>(w) * h * n)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = c.at(x, y);
            float s = 0;
            for (int i = 0; i < n; ++i) s += (p[i] = 1.f + std::sin(0.003f * (i + 1) * x + 0.005f * y * (i + 2)));
            for (int i = 0; i < n; ++i) p[i] /= s;
        }
    return c;
}

std::vector<ConstImageView> window(int r, int W, int band) {
    std::vector<ConstImageView> v;
    for (int k = 0; k < W; ++k) {
        ConstImageView f = pool(r)[static_cast<std::size_t>(k % 8)].view();
        v.push_back(band > 0 ? f.crop(0, 0, f.width(), band) : f);
    }
    return v;
}

enum Method { Naive = 0, Shrink = 1, Aggregate = 2, Lut = 3, Static = 4 };  // Static: LUT weights precomputed once

// Args: resolution (0 full HD, 1 4K), N, Τ, method.
void BM_ShutterInterpolation(benchmark::State& state) {
    const int r = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1));
    const int T = static_cast<int>(state.range(2));
    const auto m = static_cast<Method>(state.range(3));
    const int W = T + 1;
    Res s = resolution(r);
    const int band = m >= Lut ? 0 : (m == Aggregate ? 128 : 32);  // rows timed for the exact methods
    const int h = band > 0 ? band : s.h;
    ShutterSet set(shutters(n, W));
    std::unique_ptr<ShutterLut> lut;
    if (m >= Lut) lut = std::make_unique<ShutterLut>(set);
    CoefficientMap c = smoothMap(m == Aggregate ? (s.w + 1) / 2 : s.w, m == Aggregate ? (h + 1) / 2 : h, n);
    auto frames = window(r, W, band);
    Image out = Image::uninitialized({s.w, h, 4, PixelType::Half});
    TemporalSumParams p{m == Naive ? InterpolationMethod::Naive : m >= Lut ? InterpolationMethod::Lut : InterpolationMethod::Exact};
    std::unique_ptr<PixelWeights> pw;
    if (m == Static) pw = std::make_unique<PixelWeights>(std::move(*precomputeWeights(set, c, s.w, h, p, lut.get())));
    double total = 0;
    for (auto _ : state) {
        auto t0 = std::chrono::steady_clock::now();
        if (!(pw ? temporalSum(*pw, frames, out) : temporalSum(set, c, frames, out, p, lut.get()))) state.SkipWithError("temporalSum failed");
        total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    const double scale = double(s.h) / h;
    state.counters["frame_ms"] = total / state.iterations() * scale;
    if (m >= Lut) {
        double bytes = double(W) * s.w * s.h * 8 + double(s.w) * s.h * 8;  // frames read + output written
        if (pw) bytes += double(pw->bytes());                               // + the weights
        state.counters["GBps"] = bytes / (total / state.iterations() * 1e-3) * 1e-9;
        state.counters["bound_ms"] = bytes / 27e9 * 1e3;  // at ~27 GB/s
    }
}

void gridArgs(benchmark::internal::Benchmark* b) {
    for (int r : {0, 1})
        for (int n : {2, 3, 4})
            for (int T : {8, 16, 32, 64})
                for (int m : {Naive, Shrink, Aggregate, Lut, Static})
                    if (m != Static || r == 0) b->Args({r, n, T, m});
}
BENCHMARK(BM_ShutterInterpolation)->Apply(gridArgs)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// OSMesa: the compute pass (exact, shrinking) on a band of 64 rows, scaled to the frame.
void BM_ShutterInterpolationOsmesa(benchmark::State& state) {
    auto ctx = gpu::acquire(gpu::GpuChoice::OSMesa, false);
    if (!ctx || !*ctx) {
        state.SkipWithError("no OSMesa context");
        return;
    }
    const int r = static_cast<int>(state.range(0)), n = static_cast<int>(state.range(1)), T = static_cast<int>(state.range(2));
    const int W = T + 1, band = 64;
    Res s = resolution(r);
    ShutterSet set(shutters(n, W));
    CoefficientMap c = smoothMap(s.w, band, n);
    auto frames = window(r, W, band);
    Image out(s.w, band, 4, PixelType::Half);
    auto g = GpuTemporalSum::create();
    if (!g) {
        state.SkipWithError(g.error().message.c_str());
        return;
    }
    if (!g->run(set, c, frames, 0, out, {InterpolationMethod::Exact})) state.SkipWithError("run failed");  // uploads
    double total = 0;
    for (auto _ : state) {
        auto t0 = std::chrono::steady_clock::now();
        if (!g->run(set, c, frames, 0, out, {InterpolationMethod::Exact})) state.SkipWithError("run failed");
        total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    state.counters["frame_ms"] = total / state.iterations() * double(s.h) / band;
}
BENCHMARK(BM_ShutterInterpolationOsmesa)
    ->ArgsProduct({{0, 1}, {2, 3, 4}, {8, 16, 32, 64}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Diffusion of two lines and two lassos (the Tables' "Diffusion" row), full and 2×2.
void BM_ShutterDiffusion(benchmark::State& state) {
    Res s = resolution(static_cast<int>(state.range(0)));
    const bool agg = state.range(1) != 0;
    const float W = float(s.w), H = float(s.h);
    shutter::ShapeSet shapes(5);
    auto line = [&](float x0, float y0, float x1, float y1) {
        return shutter::AnnotationShape{shutter::AnnotationKind::Scribble, {{x0, y0}, {x1, y1}}, 0.02f * W, 0.15 * std::hypot(W, H)};
    };
    auto lasso = [&](float cx, float cy, float r) {
        shutter::AnnotationShape a{shutter::AnnotationKind::Lasso, {}, 0.f, 0.15 * std::hypot(W, H)};
        for (int k = 0; k < 24; ++k) a.points.push_back({cx + r * std::cos(k * 0.2618f), cy + r * std::sin(k * 0.2618f)});
        return a;
    };
    shapes[1] = {line(0.1f * W, 0.2f * H, 0.4f * W, 0.3f * H)};
    shapes[2] = {line(0.6f * W, 0.8f * H, 0.9f * W, 0.6f * H)};
    shapes[3] = {lasso(0.3f * W, 0.7f * H, 0.1f * H)};
    shapes[4] = {lasso(0.75f * W, 0.25f * H, 0.12f * H)};
    SilentProgress progress;
    for (auto _ : state) {
        auto m = shutter::computeCoefficients(shapes, s.w, s.h, agg, {}, progress);
        if (!m) state.SkipWithError(m.error().message.c_str());
        benchmark::DoNotOptimize(m);
    }
}
BENCHMARK(BM_ShutterDiffusion)->ArgsProduct({{0, 1}, {0, 1}})->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

// Building the LUT (once per frame when shutter weights are keyframed).
void BM_ShutterLutBuild(benchmark::State& state) {
    ShutterSet set(shutters(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)) + 1));
    for (auto _ : state) benchmark::DoNotOptimize(ShutterLut(set));
}
BENCHMARK(BM_ShutterLutBuild)->ArgsProduct({{2, 3, 4}, {8, 64}})->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Box shutter at full HD with every 8th output frame (as `ffmpeg -vf tmix=frames=N` would be used
// for a long exposure at a lower rate): direct sum of N frames vs the running sum (+8 −8 frames).
void BM_ShutterBox(benchmark::State& state) {
    const int N = static_cast<int>(state.range(0));
    const bool running = state.range(1) != 0;
    auto frames = window(0, N + 8, 0);
    Image out = Image::uninitialized({1920, 1080, 4, PixelType::Half});
    BoxRunningSum sum(N);
    if (running && !sum.reset(0, std::span(frames).subspan(0, static_cast<std::size_t>(N)))) state.SkipWithError("reset");
    bool forward = true;
    for (auto _ : state) {
        if (running) {
            // Alternate +8 / −8 so the state stays valid: each step reads 16 frames.
            auto a = std::span(frames).subspan(forward ? 0 : static_cast<std::size_t>(N), 8);
            auto b = std::span(frames).subspan(forward ? static_cast<std::size_t>(N) : 0, 8);
            if (!sum.advance(a, b)) state.SkipWithError("advance");
            forward = !forward;
            if (!sum.write(out, 1.0 / N)) state.SkipWithError("write");
        } else if (!shutterSum(boxShutter(N), std::span(frames).subspan(0, static_cast<std::size_t>(N)), out, true)) {
            state.SkipWithError("sum");
        }
    }
}
BENCHMARK(BM_ShutterBox)->ArgsProduct({{8, 64}, {0, 1}})->Iterations(5)->Unit(benchmark::kMillisecond)->UseRealTime();

// Playback: 960×540 with static annotations: coefficients diffused once and the per-pixel weights
// precomputed once (as the render does from the second frame on); frames per second of the sum.
void BM_ShutterPlayback960(benchmark::State& state) {
    const int n = static_cast<int>(state.range(0)), W = static_cast<int>(state.range(1)) + 1;
    ShutterSet set(shutters(n, W));
    ShutterLut lut(set);
    CoefficientMap c = smoothMap(960, 540, n);
    auto pw = precomputeWeights(set, c, 960, 540, {}, &lut);
    auto frames = window(2, W, 0);
    Image out = Image::uninitialized({960, 540, 4, PixelType::Half});
    for (auto _ : state)
        if (!temporalSum(*pw, frames, out)) state.SkipWithError("temporalSum failed");
    state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ShutterPlayback960)->ArgsProduct({{2, 3, 4}, {8, 16, 32}})->Iterations(10)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The demo's project on a 960×540 clip written once per process; `keyed`: the echo scribble
/// follows the square (diffusion every frame), else it stays where its first key puts it.
struct PageClip {
    std::filesystem::path dir;
    PageClip() {
        dir = std::filesystem::temp_directory_path() / ("timelight-shutter-page-bench-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir / "media");
        shutter::ShutterClipParams p;
        p.width = 960;
        p.height = 540;
        for (int f = 0; f < p.frames; ++f) {
            char name[64];
            std::snprintf(name, sizeof name, "speeds.%04d.exr", 1001 + f);
            Image frame = shutter::renderShutterClipFrame(p, f);
            if (Status st = writeImage((dir / "media" / name).string(), convert(frame.view(), PixelType::Half)); !st) {
                std::fprintf(stderr, "%s\n", st.error().message.c_str());
                std::abort();
            }
        }
    }
    ~PageClip() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    LoadedDocument document(bool keyed) const {
        nlohmann::json f = shutter::demoProjectFields("media/speeds.####.exr", 960, 540);
        auto& keys = f["shutters"][1]["annotations"][0]["keys"];
        if (!keyed) keys.erase(1);
        LoadedDocument d;
        d.path = (dir / "page.json").string();
        d.folder = dir;
        d.mode = "shutter";
        d.root = f;
        d.root["timelight"] = 1;
        d.root["mode"] = "shutter";
        return d;
    }
};
const PageClip& pageClip() {
    static PageClip clip;
    return clip;
}

/// The page's renderer: the document read again when it changed, then the frame.
struct PageRenderer {
    shutter::ShutterFrameRenderer renderer;
    std::string key;
    Image out;
    void frame(const LoadedDocument& doc, int i) {
        SilentProgress p;
        RenderOptions o;
        o.quiet = true;
        o.gpu = "none";
        if (doc.root.dump() != key) {
            if (Status st = renderer.setDocument(doc, o, p); !st) {
                std::fprintf(stderr, "%s\n", st.error().message.c_str());
                std::abort();
            }
            key = doc.root.dump();
        }
        if (Status st = renderer.render(i, out); !st) {
            std::fprintf(stderr, "%s\n", st.error().message.c_str());
            std::abort();
        }
    }
};

void BM_PagePlayback960(benchmark::State& state) {
    const bool keyed = state.range(0) != 0;
    const LoadedDocument doc = pageClip().document(keyed);
    FrameCache::global().clear();
    PageRenderer page;
    page.frame(doc, 0);
    const int n = page.renderer.outputFrames();
    double cold = 0, warm = 0;
    int coldFrames = 0, warmFrames = 0, i = 1;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        page.frame(doc, i % n);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        (i < n ? cold : warm) += s;
        (i < n ? coldFrames : warmFrames) += 1;
        ++i;
    }
    state.counters["cold_fps"] = coldFrames / std::max(cold, 1e-9);
    state.counters["cached_fps"] = warmFrames / std::max(warm, 1e-9);
    state.counters["solves"] = page.renderer.solves();
}
BENCHMARK(BM_PagePlayback960)->Arg(0)->Arg(1)->Iterations(44)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PageEditToFrame960(benchmark::State& state) {
    const bool scribble = state.range(0) != 0;
    LoadedDocument doc = pageClip().document(false);
    PageRenderer page;
    page.frame(doc, 4);
    page.frame(doc, 4);  // the weights of the static annotations, as after a moment of playback
    int i = 0;
    for (auto _ : state) {
        if (scribble) {
            // A short scribble more for the long exposure, somewhere new each time.
            const double x = 100 + 40 * (i % 16);
            doc.root["shutters"][0]["annotations"].push_back(
                {{"kind", "scribble"}, {"width", 24}, {"keys", {{{"t", 0}, {"points", {{x, 60.0}, {x + 30, 70.0}}}}}}});
        } else {
            // A bar of the echo shutter dragged to a new height.
            auto& w = doc.root["shutters"][1]["weights"];
            if (!w.is_array()) w = std::vector<float>(16, 0.0f), w[0] = 1.0;
            w[std::size_t(1 + i % 14)] = 0.05 * (i % 20);
        }
        ++i;
        page.frame(doc, 4);
    }
    state.counters["solves"] = page.renderer.solves();
}
BENCHMARK(BM_PageEditToFrame960)->Arg(0)->Arg(1)->Iterations(12)->Unit(benchmark::kMillisecond)->UseRealTime();

// How far the page's accelerations are from the exact method on the page's frame (keyframed
// scribble, output frame 4): the LUT, 2×2 aggregation, both; max and mean |Δ| over RGB (linear,
// values in [0, 1]) against 1/255, and the time of each frame once its caches are warm.
void BM_PageMethodsAgainstExact960(benchmark::State& state) {
    const int which = static_cast<int>(state.range(0));  // 0 lut, 1 2x2 exact, 2 2x2 lut
    LoadedDocument exactDoc = pageClip().document(true);
    exactDoc.root["interpolation"] = {{"method", "exact"}};
    PageRenderer exact;
    exact.frame(exactDoc, 4);
    LoadedDocument doc = pageClip().document(true);
    doc.root["interpolation"] = {{"method", which == 1 ? "exact" : "lut"}, {"aggregate_2x2", which != 0}};
    PageRenderer page;
    for (auto _ : state) page.frame(doc, 4);
    double worst = 0, sum = 0;
    const Image& a = exact.out;
    const Image& b = page.out;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double d = std::abs(double(sampleAsFloat(a.view(), x, y, c)) - sampleAsFloat(b.view(), x, y, c));
                worst = std::max(worst, d);
                sum += d;
            }
    state.counters["max_diff_x255"] = worst * 255;
    state.counters["mean_diff_x255"] = sum / (3.0 * a.width() * a.height()) * 255;
}
BENCHMARK(BM_PageMethodsAgainstExact960)->DenseRange(0, 2)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
