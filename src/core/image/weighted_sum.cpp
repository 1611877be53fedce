#include "core/image/weighted_sum.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "core/parallel.h"

namespace tl {

namespace {

// Samples per accumulation segment: 2048 floats (8 KiB) stay in L1 beside the input stream,
// and a fixed-size stack buffer keeps allocation out of the pixel loop.
constexpr int kSegment = 2048;

struct Job {
    std::span<const ConstImageView> inputs;
    std::span<const float> weights;
    ImageView out;
    int samplesPerRow = 0;
};

// ---- generic path: any sample type, plain C++ (the compiler vectorizes it) ----------------

template <class T>
inline float sampleToFloat(T v) {
    // The same normalization as convert() and sampleAsFloat() in image.cpp.
    if constexpr (std::is_same_v<T, std::uint8_t>) return v * (1.0f / 255.0f);
    else if constexpr (std::is_same_v<T, std::uint16_t>) return v * (1.0f / 65535.0f);
    else return static_cast<float>(v);
}

template <class T>
void accumulateGeneric(const T* in, float w, float* acc, int n, bool first) {
    if (first)
        for (int i = 0; i < n; ++i) acc[i] = w * sampleToFloat(in[i]);
    else
        for (int i = 0; i < n; ++i) acc[i] = acc[i] + w * sampleToFloat(in[i]);
}

void storeGeneric(const float* acc, std::byte* out, PixelType type, int n) {
    if (type == PixelType::Float) {
        std::memcpy(out, acc, sizeof(float) * n);
    } else {
        auto* o = reinterpret_cast<half*>(out);
        for (int i = 0; i < n; ++i) o[i] = half(acc[i]);
    }
}

template <class T>
void rowsGeneric(const Job& job, int y0, int y1) {
    alignas(64) float acc[kSegment];
    const int outBytes = static_cast<int>(bytesPerSample(job.out.type()));
    for (int y = y0; y < y1; ++y) {
        for (int x0 = 0; x0 < job.samplesPerRow; x0 += kSegment) {
            const int n = std::min(kSegment, job.samplesPerRow - x0);
            for (std::size_t k = 0; k < job.inputs.size(); ++k)
                accumulateGeneric(job.inputs[k].template row<T>(y) + x0, job.weights[k], acc, n, k == 0);
            storeGeneric(acc, job.out.rowBytes(y) + std::size_t(x0) * outBytes, job.out.type(), n);
        }
    }
}

// ---- F16C path: half inputs ---------------------------------------------------------------
// The vector body and the scalar tail compute the same bits: half → float is exact either way,
// then one float multiply and one float add (no FMA), and float → half rounds to nearest even
// through the same instruction family.

__attribute__((target("avx2,f16c"))) void accumulateF16c(const half* in, float w, float* acc, int n,
                                                         bool first) {
    const auto* src = reinterpret_cast<const std::uint16_t*>(in);
    const __m256 vw = _mm256_set1_ps(w);
    int i = 0;
    if (first) {
        for (; i + 8 <= n; i += 8) {
            __m256 x = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i)));
            _mm256_store_ps(acc + i, _mm256_mul_ps(vw, x));
        }
        for (; i < n; ++i) acc[i] = w * _cvtsh_ss(src[i]);
    } else {
        for (; i + 8 <= n; i += 8) {
            __m256 x = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i)));
            _mm256_store_ps(acc + i, _mm256_add_ps(_mm256_load_ps(acc + i), _mm256_mul_ps(vw, x)));
        }
        for (; i < n; ++i) acc[i] = acc[i] + w * _cvtsh_ss(src[i]);
    }
}

__attribute__((target("avx2,f16c"))) void storeF16c(const float* acc, std::byte* out, PixelType type,
                                                    int n) {
    if (type == PixelType::Float) {
        std::memcpy(out, acc, sizeof(float) * n);
        return;
    }
    auto* dst = reinterpret_cast<std::uint16_t*>(out);
    int i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i),
                         _mm256_cvtps_ph(_mm256_load_ps(acc + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; ++i) dst[i] = _cvtss_sh(acc[i], _MM_FROUND_TO_NEAREST_INT);
}

__attribute__((target("avx2,f16c"))) void rowsF16c(const Job& job, int y0, int y1) {
    alignas(64) float acc[kSegment];
    const int outBytes = static_cast<int>(bytesPerSample(job.out.type()));
    for (int y = y0; y < y1; ++y) {
        for (int x0 = 0; x0 < job.samplesPerRow; x0 += kSegment) {
            const int n = std::min(kSegment, job.samplesPerRow - x0);
            for (std::size_t k = 0; k < job.inputs.size(); ++k)
                accumulateF16c(job.inputs[k].row<half>(y) + x0, job.weights[k], acc, n, k == 0);
            storeF16c(acc, job.out.rowBytes(y) + std::size_t(x0) * outBytes, job.out.type(), n);
        }
    }
}

bool hasF16c() {
    static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx") &&
                            __builtin_cpu_supports("f16c");
    return has;
}

bool shapesAgree(std::span<const ConstImageView> inputs, std::span<const float> weights, ImageView out) {
    if (inputs.empty() || weights.size() != inputs.size()) return false;
    const ImageSpec& s = inputs[0].spec();
    if (s.channels < 1 || s.channels > 4) return false;
    for (const ConstImageView& in : inputs)
        if (!(in.spec() == s) || (!in.empty() && !in.data())) return false;
    if (out.width() != s.width || out.height() != s.height || out.channels() != s.channels) return false;
    if (out.type() != PixelType::Half && out.type() != PixelType::Float) return false;
    return s.empty() || out.data();
}

}  // namespace

bool weightedSum(std::span<const ConstImageView> inputs, std::span<const float> weights, ImageView out) {
    if (!shapesAgree(inputs, weights, out)) return false;
    if (out.empty()) return true;

    const Job job{inputs, weights, out, out.width() * out.channels()};
    void (*rows)(const Job&, int, int) = nullptr;
    switch (inputs[0].type()) {
        case PixelType::U8: rows = rowsGeneric<std::uint8_t>; break;
        case PixelType::U16: rows = rowsGeneric<std::uint16_t>; break;
        case PixelType::Half: rows = hasF16c() ? rowsF16c : rowsGeneric<half>; break;
        case PixelType::Float: rows = rowsGeneric<float>; break;
    }
    parallelFor(out.height(), [&](int y0, int y1) { rows(job, y0, y1); });
    return true;
}

}  // namespace tl
