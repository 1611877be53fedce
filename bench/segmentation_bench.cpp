// Interactive segmentation at 960x540 with a rectangle over the central half of the frame
// (x 240–720, y 135–405): plain cv::grabCut (5 iterations, GC_INIT_WITH_RECT) at full size and at
// half size, beside timelight's coarse-to-fine GrabCut from scratch, with each refinement, and
// the incremental re-run after one more scribble, all in one run on the same input. The target
// for ours is ≤ 0.5 s from scratch. The image is frame 00030 of ../shared/data/tennis resized to
// 960x540 (area average), or a textured synthetic frame when the data is absent; a path given
// after the benchmark flags replaces it.
//
//   build-seg/bench/segmentation_bench [--benchmark_filter=...] [FRAME]
//
// Run it with nothing else busy and note `uptime` beside the numbers: the plain GrabCut takes
// seconds and is run once (one iteration of the benchmark loop).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/io/image_io.h"
#include "core/progress.h"
#include "vision/segmentation.h"

namespace {

using namespace tl;
namespace fs = std::filesystem;

constexpr int kW = 960, kH = 540;
const cv::Rect kRect(240, 135, 480, 270);

std::string g_framePath;

Image syntheticFrame() {
    Image img(kW, kH, 3, PixelType::U8);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const bool disc = std::hypot(x - 480.0, y - 270.0) < 110.0;
            const unsigned h = (unsigned(x) * 73856093u) ^ (unsigned(y) * 19349663u);
            const int n = int(h % 41) - 20;
            const int s = int(40 * std::sin(0.05 * x + 0.03 * y));
            std::uint8_t* p = &img.at<std::uint8_t>(x, y);
            p[0] = cv::saturate_cast<std::uint8_t>((disc ? 200 : 60) + n + s);
            p[1] = cv::saturate_cast<std::uint8_t>((disc ? 120 : 110) + n - s);
            p[2] = cv::saturate_cast<std::uint8_t>((disc ? 50 : 150) + n);
        }
    return img;
}

/// The 960x540 u8 RGB input, made once.
const Image& frame() {
    static const Image img = [] {
        if (!g_framePath.empty() && fs::exists(g_framePath)) {
            auto read = readImage(g_framePath);
            if (read.ok() && read->channels() == 3 && read->type() == PixelType::U8) {
                Image out(kW, kH, 3, PixelType::U8);
                cv::Mat dst = toMat(out.view());
                cv::resize(toMat(read->view()), dst, dst.size(), 0, 0, cv::INTER_AREA);
                std::printf("input: %s resized to %dx%d\n", g_framePath.c_str(), kW, kH);
                return out;
            }
        }
        std::printf("input: synthetic %dx%d frame\n", kW, kH);
        return syntheticFrame();
    }();
    return img;
}

void BM_PlainGrabCut(benchmark::State& state, double scale) {
    cv::Mat img = toMat(frame().view()).clone();
    cv::Rect rect = kRect;
    if (scale != 1.0) {
        cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_AREA);
        rect = cv::Rect(int(kRect.x * scale), int(kRect.y * scale), int(kRect.width * scale), int(kRect.height * scale));
    }
    for (auto _ : state) {
        cv::Mat mask, bgd, fgd;
        cv::grabCut(img, mask, rect, bgd, fgd, 5, cv::GC_INIT_WITH_RECT);
        benchmark::DoNotOptimize(mask.data);
    }
    state.counters["pixels"] = double(img.total());
}

vision::SegmentationInput input() {
    return {frame().view(), PixelRect{kRect.x, kRect.y, kRect.x + kRect.width, kRect.y + kRect.height}, {}};
}

void BM_Segment(benchmark::State& state, vision::SegmentationRefinement refinement) {
    vision::SegmentationParams p;
    p.refinement = refinement;
    SilentProgress progress;
    vision::SegmentationStats stats;
    for (auto _ : state) {
        auto r = vision::segment(input(), p, progress);
        if (!r.ok()) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        stats = r->stats;
        benchmark::DoNotOptimize(r->mask.view().data());
    }
    state.counters["coarse_iterations"] = stats.coarseIterations;
    state.counters["coarse_nodes"] = stats.coarseFreePixels;
    state.counters["band_nodes"] = stats.bandFreePixels;
}

void BM_SegmentAddScribble(benchmark::State& state) {
    SilentProgress progress;
    // A background stroke across the lower right of the rectangle.
    const vision::Scribble s{{{600, 380}, {700, 300}}, 10.0f, vision::ScribbleLabel::Background};
    vision::SegmentationStats stats;
    for (auto _ : state) {
        state.PauseTiming();
        auto session = vision::InteractiveSegmentation::start(input(), {}, progress);
        if (!session.ok()) {
            state.SkipWithError(session.error().message.c_str());
            return;
        }
        state.ResumeTiming();
        auto r = session->addScribble(s, progress);
        if (!r.ok()) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        stats = r->stats;
        benchmark::DoNotOptimize(r->mask.view().data());
    }
    state.counters["coarse_iterations"] = stats.coarseIterations;
}

}  // namespace

BENCHMARK_CAPTURE(BM_PlainGrabCut, full_960x540, 1.0)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_PlainGrabCut, half_480x270, 0.5)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(BM_Segment, band_graph_cut, vision::SegmentationRefinement::BandGraphCut)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment, guided_filter, vision::SegmentationRefinement::GuidedFilter)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Segment, none, vision::SegmentationRefinement::None)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentAddScribble)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    g_framePath = argc > 1 ? std::string(argv[1])
                           : (fs::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data" /
                              "tennis" / "frames" / "00030.jpg")
                                 .string();
    frame();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
