// Shutter diffusion (solvers/diffusion.h) on the dissertation's test pattern (Fig. 4.7: two thick
// lines, one of them a loop around a filled lasso, and a second filled lasso), 4 channels, full
// HD and 4K: the text's coarse-to-fine pass on the CPU, the same with `converged` V-cycles,
// plain Jacobi capped at TL_JACOBI_SWEEPS sweeps (default 20000; a lower bound on what plain
// relaxation needs), and the Eigen sparse-Cholesky reference they are all measured against
// (full HD; at 4K the factorization does not fit this machine's memory, and the reference is
// the converged solve at tolerance 1e-7, which the full-HD comparison validates). Each run's
// label holds the mean and max absolute error to the reference over all pixels and channels.
// The load average is printed before and after: on a shared machine, quote it with the times.
//
//   build-solvers/bench/diffusion_bench [--benchmark_filter=...]
//   TL_JACOBI_SWEEPS=2000 build-solvers/bench/diffusion_bench --benchmark_filter=Jacobi
//
// The bench target links tl_core and tl_gpu only (bench/CMakeLists.txt), so the solver sources
// are compiled into this program.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <ctime>

#include "core/parallel.h"
#include "solvers/diffusion.h"
#include "solvers/multigrid.h"
#include "solvers/reference.h"
#include "gpu/select.h"
#include "solvers/gpu/diffusion.h"

namespace {

using namespace tl;
using namespace tl::solvers;

struct Case {
    DiffusionProblem problem;
    Image reference;
    std::string referenceKind;
};

void printLoad(const char* when) {
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) == 3) std::printf("load average %s: %.2f %.2f %.2f\n", when, load[0], load[1], load[2]);
}

Case& problem(int width, int height) {
    static std::map<int, std::unique_ptr<Case>> cases;
    auto& slot = cases[width];
    if (slot) return *slot;
    slot = std::make_unique<Case>();
    slot->problem = paperTestPattern(width, height, 4);
    const auto t0 = std::chrono::steady_clock::now();
    // The reference takes a minute at full HD: it is kept in the working folder between runs
    // (delete the file after changing the pattern).
    const std::string cache = "diffusion_reference_" + std::to_string(width) + "x" + std::to_string(height) + ".f32";
    if (width <= 1920) {
        Image ref(width, height, 4, PixelType::Float);
        if (std::FILE* fp = std::fopen(cache.c_str(), "rb")) {
            bool ok = true;
            for (int y = 0; y < height && ok; ++y) ok = std::fread(ref.row<float>(y), ref.spec().rowBytes(), 1, fp) == 1;
            std::fclose(fp);
            if (ok) {
                slot->reference = std::move(ref);
                slot->referenceKind = "Eigen SimplicialLDLT (cached in " + cache + ")";
            }
        }
        if (slot->reference.empty())
            if (auto r = referenceDiffuse(slot->problem.mask, slot->problem.constraints)) {
                slot->reference = std::move(r).value();
                slot->referenceKind = "Eigen SimplicialLDLT";
                if (std::FILE* fp = std::fopen(cache.c_str(), "wb")) {
                    for (int y = 0; y < height; ++y)
                        std::fwrite(slot->reference.row<float>(y), slot->reference.spec().rowBytes(), 1, fp);
                    std::fclose(fp);
                }
            }
    }
    if (slot->reference.empty()) {
        DiffusionParams p;
        p.converged = true;
        p.tolerance = 1e-7;
        p.maxCycles = 100;
        SilentProgress progress;
        auto r = diffuse(slot->problem.mask, slot->problem.constraints, p, progress);
        slot->reference = std::move(r).value();
        slot->referenceKind = "converged multigrid, tolerance 1e-7";
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("reference %dx%d: %s, %.1f s\n", width, height, slot->referenceKind.c_str(), s);
    return *slot;
}

/// CPU seconds of the whole process (all threads): on a loaded machine, what the run cost.
double processCpu() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

std::string errorLabel(const Image& a, const Image& ref) {
    double sum = 0.0, worst = 0.0;
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y) {
        const float* p = a.row<float>(y);
        const float* q = ref.row<float>(y);
        for (int x = 0; x < a.width() * a.channels(); ++x) {
            const double d = std::abs(double(p[x]) - q[x]);
            sum += d;
            worst = std::max(worst, d);
            ++n;
        }
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "err mean %.2e max %.2e", sum / double(n), worst);
    return buf;
}

void sizeOf(const benchmark::State& state, int& w, int& h) {
    w = state.range(0) == 0 ? 1920 : 3840;
    h = state.range(0) == 0 ? 1080 : 2160;
}

// The text's pass (6 / 2 Jacobi iterations).
void BM_DiffusionMultigridCpu(benchmark::State& state) {
    int w, h;
    sizeOf(state, w, h);
    Case& c = problem(w, h);
    setThreadCount(2);
    SilentProgress progress;
    Image out;
    const double cpu0 = processCpu();
    for (auto _ : state) {
        auto r = diffuse(c.problem.mask, c.problem.constraints, {}, progress);
        out = std::move(r).value();
        benchmark::ClobberMemory();
    }
    state.counters["cpu_ms_all_threads"] = 1e3 * (processCpu() - cpu0) / double(state.iterations());
    state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + "x4, " + errorLabel(out, c.reference));
}
BENCHMARK(BM_DiffusionMultigridCpu)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The pass followed by V-cycles to the default tolerance; also one channel alone (the
// "plain float multigrid, 0.22 s a channel" figure is per channel).
void BM_DiffusionConvergedCpu(benchmark::State& state) {
    int w, h;
    sizeOf(state, w, h);
    Case& c = problem(w, h);
    const int channels = int(state.range(1));
    setThreadCount(2);
    DiffusionParams p;
    p.converged = true;
    SilentProgress progress;
    Image values = channels == 4 ? c.problem.constraints.clone() : Image(w, h, 1, PixelType::Float);
    if (channels == 1)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) values.at<float>(x, y) = c.problem.constraints.at<float>(x, y, 2);
    Image out;
    DiffusionStats stats;
    for (auto _ : state) {
        auto r = diffuse(c.problem.mask, values, p, progress, &stats);
        out = std::move(r).value();
        benchmark::ClobberMemory();
    }
    std::string err;
    if (channels == 4) {
        err = errorLabel(out, c.reference);
    } else {
        Image ref1(w, h, 1, PixelType::Float);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) ref1.at<float>(x, y) = c.reference.at<float>(x, y, 2);
        err = errorLabel(out, ref1);
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, ", %d cycles, rel. residual %.1e", stats.cycles, stats.relativeResidual);
    state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(channels) + ", " + err + buf);
}
BENCHMARK(BM_DiffusionConvergedCpu)
    ->Args({0, 4})
    ->Args({0, 1})
    ->Args({1, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

// The GLSL twin on OSMesa (llvmpipe on these machines: a software rasterizer), textures made on
// the first call and kept; the time includes the upload and the read-back.
void BM_DiffusionMultigridOSMesa(benchmark::State& state) {
    int w, h;
    sizeOf(state, w, h);
    Case& c = problem(w, h);
    auto ctx = tl::gpu::acquire(tl::gpu::GpuChoice::OSMesa, false);
    if (!ctx) {
        state.SkipWithError(("no OSMesa context: " + ctx.error().message).c_str());
        return;
    }
    SilentProgress progress;
    Image out;
    for (auto _ : state) {
        auto r = tl::solvers::gpu::diffuse(**ctx, c.problem.mask, c.problem.constraints, {}, progress);
        if (!r) {
            state.SkipWithError(r.error().message.c_str());
            return;
        }
        out = std::move(r).value();
    }
    state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + "x4, " + errorLabel(out, c.reference) + ", " +
                   (*ctx)->renderer());
}
BENCHMARK(BM_DiffusionMultigridOSMesa)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Plain Jacobi from zero on the free pixels, the same kernel as the pass's finest level.
void BM_DiffusionPlainJacobi(benchmark::State& state) {
    int w, h;
    sizeOf(state, w, h);
    Case& c = problem(w, h);
    setThreadCount(2);
    const char* env = std::getenv("TL_JACOBI_SWEEPS");
    const int sweeps = env ? std::max(2, std::atoi(env)) & ~1 : 20000;
    const std::vector<std::uint8_t> fixed = constraintMap(c.problem.mask);
    Image u(w, h, 4, PixelType::Float), scratch(w, h, 4, PixelType::Float);
    for (auto _ : state) {
        state.PauseTiming();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int ch = 0; ch < 4; ++ch)
                    u.at<float>(x, y, ch) = fixed[std::size_t(y) * w + x] ? c.problem.constraints.at<float>(x, y, ch) : 0.0f;
        state.ResumeTiming();
        mg::plainJacobi(u.view(), scratch.view(), fixed.data(), sweeps);
        benchmark::ClobberMemory();
    }
    state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + "x4, " + std::to_string(sweeps) + " sweeps, " +
                   errorLabel(u, c.reference));
}
BENCHMARK(BM_DiffusionPlainJacobi)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    printLoad("before");
    benchmark::RunSpecifiedBenchmarks();
    printLoad("after");
    tl::gpu::releaseAcquired();
    return 0;
}
