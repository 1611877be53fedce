// Weighted sum of 9 RGBA-half 1920x1080 frames (the shutter / light-painting kernel) on the CPU
// and on OSMesa, beside a STREAM-style copy measured in the same run: the sum is memory-bound,
// so what it should be compared with is how fast this machine moves bytes. After the runs a
// table gives each sum's bytes (read + written) per second over the copy bandwidth; the CPU
// target is ≥ 60%.
//
//   build-gpu/bench/weighted_sum_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "core/image/weighted_sum.h"
#include "core/parallel.h"
#include "gpu/select.h"
#include "gpu/weighted_sum.h"

namespace {

using namespace tl;

constexpr int kWidth = 1920, kHeight = 1080, kFrames = 9;
constexpr std::size_t kCopyBytes = std::size_t(256) << 20;

struct Frames {
    std::vector<Image> images;
    std::vector<ConstImageView> views;
    std::vector<float> weights;
    std::size_t inputBytes = 0;
};

const Frames& frames() {
    static const Frames f = [] {
        Frames r;
        for (int k = 0; k < kFrames; ++k) {
            Image img(kWidth, kHeight, 4, PixelType::Half);
            for (int y = 0; y < kHeight; ++y) {
                half* row = img.row<half>(y);
                for (int x = 0; x < kWidth * 4; ++x) row[x] = half(float((x + 3 * y + 17 * k) % 251) / 250.0f);
            }
            r.inputBytes += img.spec().rowBytes() * kHeight;
            r.images.push_back(std::move(img));
            r.weights.push_back(1.0f / kFrames);
        }
        for (const Image& i : r.images) r.views.push_back(i.view());
        return r;
    }();
    return f;
}

struct CopyBuffers {
    std::vector<std::byte> src, dst;
    CopyBuffers() : src(kCopyBytes, std::byte{1}), dst(kCopyBytes, std::byte{2}) {}
};
CopyBuffers& copyBuffers() {
    static CopyBuffers b;
    return b;
}

void BM_CopyMemcpy(benchmark::State& state) {
    CopyBuffers& b = copyBuffers();
    for (auto _ : state) {
        std::memcpy(b.dst.data(), b.src.data(), kCopyBytes);
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * 2 * std::int64_t(kCopyBytes));
}
BENCHMARK(BM_CopyMemcpy)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CopyParallel2(benchmark::State& state) {
    CopyBuffers& b = copyBuffers();
    setThreadCount(2);
    const std::size_t half = kCopyBytes / 2;
    for (auto _ : state) {
        parallelFor(2, [&](int begin, int end) {
            for (int i = begin; i < end; ++i) std::memcpy(b.dst.data() + i * half, b.src.data() + i * half, half);
        });
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * 2 * std::int64_t(kCopyBytes));
}
BENCHMARK(BM_CopyParallel2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: the output type (0 half, 1 float); second arg: threads.
void BM_WeightedSumCpu(benchmark::State& state) {
    const Frames& f = frames();
    const PixelType outType = state.range(0) == 0 ? PixelType::Half : PixelType::Float;
    setThreadCount(int(state.range(1)));
    Image out(kWidth, kHeight, 4, outType);
    for (auto _ : state) {
        if (!weightedSum(f.views, f.weights, out)) state.SkipWithError("weightedSum refused the shapes");
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(f.inputBytes + out.spec().rowBytes() * kHeight));
    state.SetLabel(std::string(pixelTypeName(outType)) + " out, " + std::to_string(state.range(1)) + " threads");
    setThreadCount(2);
}
BENCHMARK(BM_WeightedSumCpu)->Args({0, 2})->Args({1, 2})->Args({0, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: 0 frames resident on the GPU (FrameStack), output read back; 1 frames uploaded each
// call, output read back; 2 frames resident, output kept on the GPU (a texture; glFinish).
void BM_WeightedSumOSMesa(benchmark::State& state) {
    auto ctx = gpu::acquire(gpu::GpuChoice::OSMesa, false);
    if (!ctx) {
        state.SkipWithError(("no OSMesa context: " + ctx.error().message).c_str());
        return;
    }
    const Frames& f = frames();
    auto pass = gpu::WeightedSumPass::create();
    auto stack = gpu::FrameStack::create(kWidth, kHeight, kFrames, PixelType::Half);
    if (!pass || !stack) {
        state.SkipWithError("could not build the weighted-sum pass");
        return;
    }
    std::vector<int> layers;
    for (int k = 0; k < kFrames; ++k) {
        layers.push_back(k);
        if (!stack->upload(k, f.views[k])) state.SkipWithError("upload failed");
    }
    Image out(kWidth, kHeight, 4, PixelType::Half);
    auto resident = gpu::Texture::create2D(kWidth, kHeight, gpu::TextureFormat::RGBA16F);
    if (!resident) state.SkipWithError("no output texture");
    const int mode = int(state.range(0));
    for (auto _ : state) {
        Status s = mode == 1 ? pass->run(f.views, f.weights, out)
                   : mode == 0 ? pass->run(*stack, layers, f.weights, out)
                               : pass->run(*stack, layers, f.weights, *resident);
        if (mode == 2) gpu::finish();
        if (!s) state.SkipWithError(s.error().message.c_str());
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(f.inputBytes + out.spec().rowBytes() * kHeight));
    const char* what[] = {"frames resident, read back", "uploads each call, read back", "frames and result resident"};
    state.SetLabel(std::string(what[mode]) + ", half out, " + (*ctx)->renderer());
}
BENCHMARK(BM_WeightedSumOSMesa)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Keeps each run's bytes/s for the summary: the median over --benchmark_repetitions, which on a
// shared machine is steadier than the mean.
class Summary : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
            auto it = r.counters.find("bytes_per_second");
            if (it != r.counters.end()) samples[r.benchmark_name()].push_back(it->second.value);
        }
    }
    std::map<std::string, double> medians() const {
        std::map<std::string, double> m;
        for (auto [name, v] : samples) {
            std::sort(v.begin(), v.end());
            m[name] = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        }
        return m;
    }
    std::map<std::string, std::vector<double>> samples;
};

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    Summary summary;
    benchmark::RunSpecifiedBenchmarks(&summary);

    const std::map<std::string, double> rates = summary.medians();
    double copy = 0.0;
    for (const char* name : {"BM_CopyMemcpy/real_time", "BM_CopyParallel2/real_time"})
        if (auto it = rates.find(name); it != rates.end()) copy = std::max(copy, it->second);
    std::printf("\nbytes (read + written) per second (median of the repetitions) over the copy bandwidth "
                "(the faster of the two copies)\n");
    for (const auto& [name, rate] : rates)
        std::printf("  %-44s %7.2f GB/s  %s\n", name.c_str(), rate / 1e9,
                    copy > 0.0 ? (std::to_string(int(100.0 * rate / copy + 0.5)) + "%").c_str() : "");
    tl::gpu::releaseAcquired();
    return 0;
}
