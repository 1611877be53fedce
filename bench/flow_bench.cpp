// Optical flow and frame interpolation per frame at 960x540 and 1920x1080: one DIS direction
// per preset, the full pair timelight computes (both directions, boundary refinement, occlusion
// fill, both checks), the 8-bit grey conversion, and one in-between frame. Frames are linear
// RGB float: blurred noise and a copy moved by (5.3, −2.7) px.
//
//   build/bench/flow_bench [--benchmark_filter=...] [--benchmark_repetitions=3]
//
// The paper's figure for comparison (chapter 5.4): its optical flow ran at 6 frames per second
// at 1080p on an i7-7700 laptop.
#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel.h"
#include "vision/flow.h"
#include "vision/interpolate.h"

namespace {

using namespace tl;
using namespace tl::vision;

struct Pair {
    Image a, b;
    FlowPair flow;
};

const Pair& frames(int width) {
    static std::map<int, Pair> cache;
    auto it = cache.find(width);
    if (it != cache.end()) return it->second;
    const int height = width * 9 / 16;
    Pair p;
    p.a = Image(width, height, 3, PixelType::Float);
    p.b = Image(width, height, 3, PixelType::Float);
    cv::Mat a = toMat(p.a.view()), b = toMat(p.b.view());
    cv::RNG rng(7);
    cv::Mat noise(height, width, CV_32FC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0.02), cv::Scalar::all(0.9));
    cv::GaussianBlur(noise, a, {0, 0}, 2.0);
    const cv::Matx23d shift(1, 0, 5.3, 0, 1, -2.7);
    cv::warpAffine(a, b, shift, a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    SilentProgress progress;
    p.flow = std::move(computeFlowPair(p.a, p.b, DisFlowParams{}, progress).value());
    return cache.emplace(width, std::move(p)).first->second;
}

const char* presetName(int i) { return i == 0 ? "ultrafast" : i == 1 ? "fast" : "medium"; }

// Args: width, preset (0 ultrafast, 1 fast, 2 medium). One direction, DIS alone (no refinement).
void BM_DisOneDirection(benchmark::State& state) {
    setThreadCount(2);
    const Pair& p = frames(int(state.range(0)));
    Image ga = std::move(flowGrey(p.a).value()), gb = std::move(flowGrey(p.b).value());
    DisFlowParams params;
    params.preset = DisPreset(state.range(1));
    params.boundaryRadiusPx = 0;
    for (auto _ : state) {
        auto f = computeFlow(ga, gb, params);
        if (!f) state.SkipWithError(f.error().message.c_str());
        benchmark::DoNotOptimize(f);
    }
    state.SetLabel(std::to_string(p.a.width()) + "x" + std::to_string(p.a.height()) + " " + presetName(int(state.range(1))));
}
BENCHMARK(BM_DisOneDirection)
    ->ArgsProduct({{960, 1920}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Args: width, boundary radius. What FlowCache computes per frame pair: both directions, the
// refinement and occlusion fill (radius > 0), both checks; from linear RGB.
void BM_FlowPair(benchmark::State& state) {
    setThreadCount(2);
    const Pair& p = frames(int(state.range(0)));
    DisFlowParams params;
    params.boundaryRadiusPx = int(state.range(1));
    SilentProgress progress;
    for (auto _ : state) {
        auto f = computeFlowPair(p.a, p.b, params, progress);
        if (!f) state.SkipWithError(f.error().message.c_str());
        benchmark::DoNotOptimize(f);
    }
    state.SetLabel(std::to_string(p.a.width()) + "x" + std::to_string(p.a.height()) + " medium, boundary radius " +
                   std::to_string(state.range(1)));
}
BENCHMARK(BM_FlowPair)->ArgsProduct({{960, 1920}, {0, 8}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FlowGrey(benchmark::State& state) {
    setThreadCount(2);
    const Pair& p = frames(int(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(flowGrey(p.a));
    state.SetLabel(std::to_string(p.a.width()) + "x" + std::to_string(p.a.height()) + " RGB float -> u8 grey");
}
BENCHMARK(BM_FlowGrey)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

// Args: width, cubic (1) or bilinear (0). One in-between frame at t = 0.5, flow given.
void BM_InterpolateFrame(benchmark::State& state) {
    setThreadCount(2);
    const Pair& p = frames(int(state.range(0)));
    InterpolateParams params;
    params.cubic = state.range(1) != 0;
    for (auto _ : state) {
        auto f = interpolateFrame(p.a, p.b, p.flow, 0.5f, params);
        if (!f) state.SkipWithError(f.error().message.c_str());
        benchmark::DoNotOptimize(f);
    }
    state.SetLabel(std::to_string(p.a.width()) + "x" + std::to_string(p.a.height()) + " RGB float, " +
                   (params.cubic ? "bicubic" : "bilinear"));
}
BENCHMARK(BM_InterpolateFrame)->ArgsProduct({{960, 1920}, {1, 0}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Three in-between frames of one pair (the splat scores are shared): per frame, divide by 3.
void BM_InterpolateThree(benchmark::State& state) {
    setThreadCount(2);
    const Pair& p = frames(int(state.range(0)));
    SilentProgress progress;
    for (auto _ : state) {
        auto f = interpolateFrames(p.a, p.b, p.flow, 3, InterpolateParams{}, progress);
        if (!f) state.SkipWithError(f.error().message.c_str());
        benchmark::DoNotOptimize(f);
    }
    state.SetLabel(std::to_string(p.a.width()) + "x" + std::to_string(p.a.height()) + " k = 3");
}
BENCHMARK(BM_InterpolateThree)->Arg(960)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
