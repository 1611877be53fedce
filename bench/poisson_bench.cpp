// Guided Poisson fill (solvers/poisson.h) of a 200 × 200 hole in a 1920 × 1080 RGB image:
// Tanaka's modified problem (default ε) and Pérez's (ε = 0), to the default tolerance. The
// image is a smooth gradient with texture, the guide the same scene darker and with another
// texture, so the fill has a real boundary mismatch to absorb. The label gives the V-cycles run
// and the seam: the largest step across the hole's edge next to the guide's own largest step.
// For comparison, OpenCV's seamlessClone (a different solver: DST-based Poisson on the hole's
// box) took 104 ms for this size on this machine; it is not linked into the benchmarks.
//
//   build-solvers/bench/poisson_bench
//
// The bench target links tl_core and tl_gpu only (bench/CMakeLists.txt), so the solver sources
// are compiled into this program.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/parallel.h"
#include "solvers/diffusion.h"
#include "solvers/multigrid.h"
#include "solvers/poisson.h"

namespace {

using namespace tl;
using namespace tl::solvers;

constexpr int kW = 1920, kH = 1080, kHole = 200;

float texture(int x, int y, int c, unsigned seed) {
    unsigned v = unsigned(x) * 73856093u ^ unsigned(y) * 19349663u ^ unsigned(c + 1) * 83492791u ^ seed;
    v ^= v >> 13;
    v *= 0x5bd1e995u;
    v ^= v >> 15;
    return float(v & 0xffff) / 65535.0f;
}

struct Scene {
    Image image, guide, mask;
    int x0 = (kW - kHole) / 2, y0 = (kH - kHole) / 2;
};

const Scene& scene() {
    static const Scene s = [] {
        Scene r;
        r.image = Image(kW, kH, 3, PixelType::Float);
        r.guide = Image(kW, kH, 3, PixelType::Float);
        r.mask = Image(kW, kH, 1, PixelType::U8);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                for (int c = 0; c < 3; ++c) {
                    const float base = 0.2f + 0.5f * float(x) / kW + 0.1f * float(c) + 0.2f * float(y) / kH;
                    r.image.at<float>(x, y, c) = base + 0.03f * texture(x, y, c, 1);
                    r.guide.at<float>(x, y, c) = 0.7f * base + 0.03f * texture(x, y, c, 2);
                }
                if (x >= r.x0 && x < r.x0 + kHole && y >= r.y0 && y < r.y0 + kHole) r.mask.at<std::uint8_t>(x, y) = 255;
            }
        return r;
    }();
    return s;
}

void printLoad(const char* when) {
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) == 3) std::printf("load average %s: %.2f %.2f %.2f\n", when, load[0], load[1], load[2]);
}

// The largest |f(p) − f(q)| over neighbour pairs across the hole's edge, and the guide's largest
// neighbour step inside the hole's box.
std::string seam(const Image& f, const Scene& s) {
    float jump = 0.0f, guideStep = 0.0f;
    for (int y = s.y0 - 1; y <= s.y0 + kHole; ++y)
        for (int x = s.x0 - 1; x <= s.x0 + kHole; ++x)
            for (auto [qx, qy] : {std::pair{x + 1, y}, {x, y + 1}})
                for (int c = 0; c < 3; ++c) {
                    const bool a = s.mask.at<std::uint8_t>(x, y) != 0, b = s.mask.at<std::uint8_t>(qx, qy) != 0;
                    if (a != b) jump = std::max(jump, std::abs(f.at<float>(x, y, c) - f.at<float>(qx, qy, c)));
                    if (a && b)
                        guideStep = std::max(guideStep, std::abs(s.guide.at<float>(x, y, c) - s.guide.at<float>(qx, qy, c)));
                }
    char buf[96];
    std::snprintf(buf, sizeof buf, "seam %.3f, guide's steepest step %.3f", jump, guideStep);
    return buf;
}

// Arg: 0 Tanaka (default ε), 1 Pérez (ε = 0).
void BM_PoissonFill(benchmark::State& state) {
    const Scene& s = scene();
    setThreadCount(2);
    PoissonParams p;
    if (state.range(0) == 1) p.epsilon = 0.0f;
    SilentProgress progress;
    PoissonStats stats;
    Image out;
    for (auto _ : state) {
        auto r = poissonFill(s.image, s.mask, s.guide, p, progress, &stats);
        out = std::move(r).value();
        benchmark::ClobberMemory();
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "eps %g, %d cycles, rel. residual %.1e, ", double(p.epsilon), stats.cycles,
                  stats.relativeResidual);
    state.SetLabel(buf + seam(out, s));
}
BENCHMARK(BM_PoissonFill)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    printLoad("before");
    benchmark::RunSpecifiedBenchmarks();
    printLoad("after");
    return 0;
}
