// Retime benchmarks: mask propagation frames/s (tennis footage when ../shared/data is present,
// 960x512 and upscaled 2x to 1920x1024; else the synthetic scene at 960x540 and 1920x1080), the
// preview composite of 3 objects with masks and frames already cached (960x540, 1920x1080), and
// one frame's temporal fill + Poisson blend.
//
// The studio page's path (BM_Page*, two objects with their masks given, as after tracking): one
// scene kept across frames as the page keeps it (its Renderer in app/editors/retime/spec.cpp) —
// playback of the early preview (the composite, holes black, converted to half floats as the
// page shows it), and a time-map key dragged (the document read again, its scene made again)
// to the updated early preview and to the complete frame (every fill and the Poisson blend).
//
// BM_PageCorrection: an object tracked over 24 frames of the synthetic scene, then a correction
// stroke on frame 12, fed back as the page's Track job does it (retime::propagateObject resuming
// from the older entry): the time to the corrected frame's mask on disk (what the page then
// shows), and to the whole re-track; beside them the re-track from the object's start frame.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "core/color/transfer.h"
#include "core/document/document.h"
#include "core/io/image_io.h"
#include "retime/composite.h"
#include "retime/masks/mask_store.h"
#include "retime/masks/propagator.h"
#include "retime/reconstruct/fill.h"
#include "retime/sample_scene.h"

namespace fs = std::filesystem;
using namespace tl;
using namespace tl::retime;

namespace {

fs::path tennisDir() { return fs::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data" / "tennis"; }

std::vector<Image> tennisFrames(int scale, int count) {
    std::vector<Image> out;
    for (int i = 0; i < count; ++i) {
        char b[32];
        std::snprintf(b, sizeof b, "%05d.jpg", i);
        auto im = readImage((tennisDir() / "frames" / b).string());
        if (!im) return {};
        Image lin = toLinearFloat(im->view(), ColorSpace::srgb());
        if (scale != 1) {
            cv::Mat up;
            cv::resize(toMat(lin.view()), up, cv::Size(), scale, scale, cv::INTER_LINEAR);
            lin = Image::copyOf(viewOf(static_cast<const cv::Mat&>(up)));
        }
        out.push_back(std::move(lin));
    }
    return out;
}

// Arg 0: scale of the tennis frames (1: 960x512, 2: 1920x1024). Arg 1: 1 = the defaults, 0 = the
// band cut alone with the earlier defaults (no strips, no movement evidence, no reach, band 6,
// motion-boundary refinement 8 px), as a baseline run side by side.
void BM_Propagation(benchmark::State& state) {
    const int scale = int(state.range(0));
    PropagationParams params;
    if (state.range(1) == 0) {
        params.colourStrips = 1;
        params.motionWeight = 0;
        params.photoWeight = 0;
        params.reachPx = 0;
        params.priorDecayPx = 0;
        params.bandPx = 6;
        params.flowBoundaryPx = 8;
        params.edgeSpreadPx = 0;
    }
    const int count = 24;
    std::vector<Image> frames = fs::exists(tennisDir()) ? tennisFrames(scale, count) : std::vector<Image>{};
    Image mask0;
    if (!frames.empty()) {
        SilentProgress p;
        const PixelRect r{337 * scale, 101 * scale, (337 + 196) * scale, (101 + 270) * scale};
        auto m = segmentFirstFrame(frames[0].view(), r, {}, {}, p);
        if (!m) { state.SkipWithError(m.error().message.c_str()); return; }
        mask0 = std::move(*m);
        state.SetLabel("tennis " + std::to_string(frames[0].width()) + "x" + std::to_string(frames[0].height()));
    } else {
        SampleSceneParams sp;
        sp.width = 960 * scale;
        sp.height = 540 * scale;
        sp.frames = count;
        for (int i = 0; i < count; ++i) {
            SampleFrame f = renderSampleScene(sp, i, i, i);
            if (i == 0) mask0 = std::move(f.maskA);
            frames.push_back(std::move(f.colour));
        }
        state.SetLabel("synthetic " + std::to_string(sp.width) + "x" + std::to_string(sp.height));
    }
    SilentProgress progress;
    int frameCount = 0;
    for (auto _ : state) {
        auto prop = makeFlowPropagator(params);
        (void)prop->start(frames[0].view(), mask0.view());
        for (int i = 1; i < count; ++i) {
            auto m = prop->next(frames[i].view(), progress);
            benchmark::DoNotOptimize(m);
        }
        frameCount += count - 1;
    }
    state.counters["fps"] = benchmark::Counter(frameCount, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Propagation)->Args({1, 1})->Args({1, 0})->Args({2, 1})->Args({2, 0})->Unit(benchmark::kMillisecond)->Iterations(1);

struct Project {
    fs::path dir;
    LoadedDocument doc;
    RetimeDocument d;
    std::unique_ptr<RetimeClip> clip;
    std::optional<MaskSet> masks;
    std::unique_ptr<RetimeScene> scene;
};

std::unique_ptr<Project> makeProject(int w, int h, bool threeObjects) {
    auto p = std::make_unique<Project>();
    p->dir = fs::temp_directory_path() / ("tl_retime_bench_" + std::to_string(w));
    fs::create_directories(p->dir);
    SampleSceneParams sp;
    sp.width = w;
    sp.height = h;
    sp.frames = 24;
    for (int f = 0; f < sp.frames; ++f) {
        SampleFrame s = renderSampleScene(sp, f, f, f);
        char b[64];
        std::snprintf(b, sizeof b, "clip.%04d.exr", 1001 + f);
        (void)writeImage((p->dir / b).string(), convert(s.colour.view(), PixelType::Half));
        std::snprintf(b, sizeof b, "a.%04d.png", 1001 + f);
        (void)writeImage((p->dir / b).string(), s.maskA);
        std::snprintf(b, sizeof b, "b.%04d.png", 1001 + f);
        (void)writeImage((p->dir / b).string(), s.maskB);
    }
    nlohmann::json objects = {
        {{"id", "a"}, {"masks", {{"path", "a.####.png"}}}, {"time_map", {{{"t", 0}, {"shift", -6}}}}},
        {{"id", "b"}, {"masks", {{"path", "b.####.png"}}}, {"time_map", {{{"t", 0}, {"speed", 0.5}}}}}};
    if (threeObjects) objects.push_back({{"id", "a2"}, {"source", "a"}, {"shift", {{{"t", 0}, {"x", 0}, {"y", 60}}}}});
    nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                             {"static_camera", true},
                             {"objects", objects}};
    const std::string path = (p->dir / "bench.json").string();
    (void)saveDocument(path, "retime", fields);
    p->doc = *loadDocument(path);
    p->d = *readRetimeDocument(p->doc);
    p->clip = RetimeClip::open(p->doc, p->d).value();
    SilentProgress progress;
    p->masks.emplace(MaskSet::open(p->doc, p->d, *p->clip, true, progress).value());
    p->scene = std::make_unique<RetimeScene>(p->d, *p->clip, *p->masks);
    return p;
}

void BM_PreviewComposite3Objects(benchmark::State& state) {
    auto p = makeProject(int(state.range(0)), int(state.range(1)), true);
    SilentProgress progress;
    for (int t = 0; t < 24; ++t) (void)p->scene->composite(t, progress);  // frames and masks into the cache
    int t = 12;
    for (auto _ : state) {
        auto c = p->scene->composite(t, progress);
        benchmark::DoNotOptimize(c);
    }
}
BENCHMARK(BM_PreviewComposite3Objects)->Args({960, 540})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

void BM_TemporalFillAndPoisson(benchmark::State& state) {
    auto p = makeProject(int(state.range(0)), int(state.range(1)), false);
    SilentProgress progress;
    BackgroundAligner aligner(*p->scene, true);
    for (int t = 0; t < 24; ++t) (void)p->scene->composite(t, progress);
    for (auto _ : state) {
        auto f = renderFrame(*p->scene, aligner, 12, progress);
        benchmark::DoNotOptimize(f);
    }
}
BENCHMARK(BM_TemporalFillAndPoisson)->Args({960, 540})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

/// The page's renderer: the scene made again when the document changes.
struct PageScene {
    std::string key;
    std::optional<RetimeDocument> d;
    std::unique_ptr<RetimeClip> clip;
    std::optional<MaskSet> masks;
    std::unique_ptr<RetimeScene> scene;
    std::unique_ptr<BackgroundAligner> aligner;
    void open(const LoadedDocument& doc) {
        const std::string k = doc.root.dump();
        if (k == key) return;
        aligner.reset();
        scene.reset();
        masks.reset();
        d = readRetimeDocument(doc).value();
        clip = RetimeClip::open(doc, *d).value();
        SilentProgress progress;
        masks.emplace(MaskSet::open(doc, *d, *clip, true, progress).value());
        scene = std::make_unique<RetimeScene>(*d, *clip, *masks);
        aligner = std::make_unique<BackgroundAligner>(*scene, d->staticCamera);
        key = k;
    }
    Image early(int t) {
        SilentProgress progress;
        auto c = scene->composite(t, progress);
        return convert(convert(c.value().preview.view(), PixelType::Half).view(), PixelType::Float);
    }
    Image complete(int t) {
        SilentProgress progress;
        return convert(convert(renderFrame(*scene, *aligner, t, progress).value().view(), PixelType::Half).view(), PixelType::Float);
    }
};

void BM_PagePlaybackEarlyPreview(benchmark::State& state) {
    auto p = makeProject(int(state.range(0)), int(state.range(1)), false);
    PageScene page;
    page.open(p->doc);
    for (int t = 0; t < 24; ++t) benchmark::DoNotOptimize(page.early(t));  // frames and masks into the cache
    int t = 0;
    for (auto _ : state) benchmark::DoNotOptimize(page.early(t++ % 24));
    state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PagePlaybackEarlyPreview)->Args({960, 540})->Args({1920, 1080})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PageTimeMapKeyToFrame(benchmark::State& state) {
    const bool complete = state.range(2) != 0;
    auto p = makeProject(int(state.range(0)), int(state.range(1)), false);
    PageScene page;
    page.open(p->doc);
    for (int t = 0; t < 24; ++t) benchmark::DoNotOptimize(page.early(t));
    LoadedDocument doc = p->doc;
    int i = 0;
    for (auto _ : state) {
        // The key dragged to a new shift: the page reads the document again and shows frame 12.
        doc.root["objects"][0]["time_map"][0]["shift"] = -6 + (i++ % 5) - 2;
        page.open(doc);
        benchmark::DoNotOptimize(complete ? page.complete(12) : page.early(12));
    }
}
BENCHMARK(BM_PageTimeMapKeyToFrame)->Args({960, 540, 0})->Args({960, 540, 1})->Args({1920, 1080, 0})->Args({1920, 1080, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg 2: 0 = a correction on frame 12 → that frame's mask; 1 = → the whole re-track (frames
// 12–23); 2 = the same correction propagated from the start frame (no older masks: baseline).
void BM_PageCorrection(benchmark::State& state) {
    const int w = int(state.range(0)), h = int(state.range(1)), what = int(state.range(2));
    const fs::path dir = fs::temp_directory_path() / ("tl_retime_bench_correction_" + std::to_string(w));
    fs::remove_all(dir);
    fs::create_directories(dir);
    SampleSceneParams sp;
    sp.width = w;
    sp.height = h;
    sp.frames = 24;
    for (int f = 0; f < sp.frames; ++f) {
        char b[64];
        std::snprintf(b, sizeof b, "clip.%04d.exr", 1001 + f);
        (void)writeImage((dir / b).string(), convert(renderSampleScene(sp, f, f, f).colour.view(), PixelType::Half));
    }
    const glm::vec2 a = sampleObjectA(sp, 0);
    const int r = int(kSampleDiscRadius) + 8;
    nlohmann::json fields = {{"input", {{"path", "clip.####.exr"}, {"color_space", "linear"}}},
                             {"static_camera", true},
                             {"objects", {{{"id", "a"}, {"rect", {int(a.x) - r, int(a.y) - r, 2 * r, 2 * r}}}}}};
    const std::string path = (dir / "bench.json").string();
    (void)saveDocument(path, "retime", fields);
    SilentProgress quiet;
    {
        LoadedDocument doc = *loadDocument(path);
        RetimeDocument d = *readRetimeDocument(doc);
        auto clip = RetimeClip::open(doc, d).value();
        if (Status s = propagateObject(*clip, d, d.objects[0], documentCacheFolder(doc), quiet); !s) {
            state.SkipWithError(s.error().message.c_str());
            return;
        }
    }
    int i = 0;
    for (auto _ : state) {
        LoadedDocument doc = *loadDocument(path);
        doc.root["objects"][0]["corrections"] = {
            {{"frame", 12}, {"stroke", {{"points", {{20, 12 + i % 8}, {w / 2, 12 + i % 8}}}, {"width", 6}}}}};
        ++i;
        const auto start = std::chrono::steady_clock::now();
        RetimeDocument d = *readRetimeDocument(doc);
        auto clip = RetimeClip::open(doc, d).value();
        SilentProgress progress;
        // Arg 0 stops the job once the corrected frame is written (the older entry stays).
        const auto ready = [&](const fs::path&, int f) {
            if (what == 0 && f == 12) progress.cancel();
        };
        Status s = propagateObject(*clip, d, d.objects[0], documentCacheFolder(doc), progress,
                                   what == 2 ? Reuse::Nothing : Reuse::EarlierFrames, ready);
        if (!s && s.error().kind != ErrorKind::Cancelled) {
            state.SkipWithError(s.error().message.c_str());
            return;
        }
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (what != 0) {  // back to the masks without the correction, for the next run
            LoadedDocument plain = *loadDocument(path);
            RetimeDocument pd = *readRetimeDocument(plain);
            (void)propagateObject(*clip, pd, pd.objects[0], documentCacheFolder(plain), quiet);
        }
    }
    fs::remove_all(dir);
}
BENCHMARK(BM_PageCorrection)->Args({960, 540, 0})->Args({960, 540, 1})->Args({960, 540, 2})->Args({1920, 1080, 0})
    ->Args({1920, 1080, 1})->Args({1920, 1080, 2})->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
