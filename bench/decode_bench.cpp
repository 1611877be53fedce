// Movie decode throughput of VideoReader on 1080p clips the benchmark writes first (60 frames of
// H.264 4:2:0 8-bit in .mp4 and ProRes 422 HQ 10-bit in .mov): sequential reads (playback) and
// random reads (scrubbing). Reported as frames/s (items) and MB/s of RGB delivered (u8 RGB for
// H.264, u16 RGB for ProRes), decode plus colour conversion together, against wall-clock time
// (the decoders run on several threads).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/io/video.h"

namespace {

namespace fs = std::filesystem;

constexpr int kW = 1920;
constexpr int kH = 1080;
constexpr int kFrames = 60;

/// A frame with the structure of footage: smooth gradients, a moving disc and mild grain, so the
/// encoders spend what they would on real video (pure noise would measure the entropy coder).
tl::Image makeFrame(int index, std::mt19937& rng) {
    tl::Image img(kW, kH, 3, tl::PixelType::U8);
    std::uniform_int_distribution<int> grain(-6, 6);
    const double cx = 300 + index * 20.0, cy = 540 + 200 * std::sin(index * 0.1);
    for (int y = 0; y < kH; ++y) {
        auto* row = img.row<std::uint8_t>(y);
        for (int x = 0; x < kW; ++x) {
            double d = std::hypot(x - cx, y - cy);
            int base[3] = {x * 200 / kW + 20, y * 180 / kH + 30, 120 + 60 * ((x / 64 + y / 64 + index / 8) % 2)};
            if (d < 150) base[0] = base[1] = base[2] = 230;
            for (int c = 0; c < 3; ++c) {
                int v = base[c] + grain(rng);
                row[x * 3 + c] = static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
            }
        }
    }
    return img;
}

struct Clips {
    fs::path dir;
    std::string h264;
    std::string prores;
    Clips() {
        dir = fs::temp_directory_path() / ("timelight-decode-bench-" + std::to_string(getpid()));
        fs::create_directories(dir);
        h264 = (dir / "clip1080.mp4").string();
        prores = (dir / "clip1080.mov").string();
        std::mt19937 rng(7);
        std::vector<tl::Image> frames;
        for (int i = 0; i < kFrames; ++i) frames.push_back(makeFrame(i, rng));
        for (const std::string& path : {h264, prores}) {
            auto w = tl::VideoWriter::create(path, kW, kH);
            if (!w) {
                std::fprintf(stderr, "%s\n", w.error().message.c_str());
                std::exit(1);
            }
            for (auto& f : frames)
                if (auto s = (*w)->write(f); !s) {
                    std::fprintf(stderr, "%s\n", s.error().message.c_str());
                    std::exit(1);
                }
            if (auto s = (*w)->finish(); !s) {
                std::fprintf(stderr, "%s\n", s.error().message.c_str());
                std::exit(1);
            }
        }
    }
    ~Clips() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

const Clips& clips() {
    static Clips c;
    return c;
}

std::unique_ptr<tl::VideoReader> openOrDie(const std::string& path) {
    auto r = tl::VideoReader::open(path);
    if (!r) {
        std::fprintf(stderr, "%s\n", r.error().message.c_str());
        std::exit(1);
    }
    return std::move(*r);
}

void report(benchmark::State& state, const tl::SourceInfo& info, std::int64_t frames) {
    const std::int64_t frameBytes =
        static_cast<std::int64_t>(info.width) * info.height * info.channels * (info.type == tl::PixelType::U8 ? 1 : 2);
    state.SetItemsProcessed(frames);
    state.SetBytesProcessed(frames * frameBytes);
    state.SetLabel(info.description);
}

void decodeSequential(benchmark::State& state, const std::string& path) {
    auto reader = openOrDie(path);
    std::int64_t frames = 0;
    for (auto _ : state) {
        for (int n = 0; n < kFrames; ++n) {
            auto img = reader->read(n);
            if (!img) state.SkipWithError(img.error().message.c_str());
            benchmark::DoNotOptimize(img);
        }
        frames += kFrames;
    }
    report(state, reader->info(), frames);
}

void decodeRandom(benchmark::State& state, const std::string& path) {
    auto reader = openOrDie(path);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> pick(0, kFrames - 1);
    std::vector<int> order(30);
    for (int& n : order) n = pick(rng);
    std::int64_t frames = 0;
    for (auto _ : state) {
        for (int n : order) {
            auto img = reader->read(n);
            if (!img) state.SkipWithError(img.error().message.c_str());
            benchmark::DoNotOptimize(img);
        }
        frames += static_cast<std::int64_t>(order.size());
    }
    report(state, reader->info(), frames);
}

void BM_DecodeSequentialH264(benchmark::State& s) { decodeSequential(s, clips().h264); }
void BM_DecodeSequentialProRes(benchmark::State& s) { decodeSequential(s, clips().prores); }
void BM_DecodeRandomH264(benchmark::State& s) { decodeRandom(s, clips().h264); }
void BM_DecodeRandomProRes(benchmark::State& s) { decodeRandom(s, clips().prores); }

BENCHMARK(BM_DecodeSequentialH264)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_DecodeSequentialProRes)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_DecodeRandomH264)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_DecodeRandomProRes)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
