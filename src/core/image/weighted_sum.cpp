#include "core/image/weighted_sum.h"

#include <cpuid.h>
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "core/parallel.h"

namespace tl {

namespace {

// Work unit: a segment of up to kSegment samples of one row. Inputs are taken kChunk at a time;
// within a chunk, a block of kBlock samples is summed in registers over k, so with K ≤ kChunk
// each input sample is read once and each output sample written once, with no intermediate
// traffic. For K > kChunk (long light-painting strokes) the partial sums of a segment wait in a
// cache-resident float buffer between chunks: the number of concurrent input streams stays
// within what the hardware prefetchers follow. The order of the additions is k = 0…K−1 either
// way, so the result does not depend on kChunk, kSegment or the thread count.
constexpr int kSegment = 2048;
constexpr int kChunk = 12;
constexpr int kBlock = 32;
// Outputs at least this large bypass the cache (streaming stores): a 1080p sum does not fit
// beside its inputs anyway, and the stores then cost no read-for-ownership.
constexpr std::size_t kStreamingBytes = std::size_t(4) << 20;

struct Job {
    std::span<const ConstImageView> inputs;
    std::span<const float> weights;
    ImageView out;
    int samplesPerRow = 0;
    bool streaming = false;
};

// One chunk of inputs over a segment: `first` starts the sum (acc = w_0·x_0), `last` writes the
// output instead of acc.
struct Chunk {
    const void* src[kChunk];
    float w[kChunk];
    int count = 0;
    bool first = false, last = false;
};

template <class T>
Chunk chunkOf(const Job& job, int y, int x0, std::size_t k0) {
    Chunk c;
    const std::size_t k1 = std::min(job.inputs.size(), k0 + kChunk);
    for (std::size_t k = k0; k < k1; ++k) {
        c.src[c.count] = job.inputs[k].template row<T>(y) + x0;
        c.w[c.count] = job.weights[k];
        ++c.count;
    }
    c.first = k0 == 0;
    c.last = k1 == job.inputs.size();
    return c;
}

// ---- generic path: any sample type, plain C++ (the compiler vectorizes the blocks) ----------

template <class T>
inline float sampleToFloat(T v) {
    // The same normalization as convert() and sampleAsFloat() in image.cpp.
    if constexpr (std::is_same_v<T, std::uint8_t>) return v * (1.0f / 255.0f);
    else if constexpr (std::is_same_v<T, std::uint16_t>) return v * (1.0f / 65535.0f);
    else return static_cast<float>(v);
}

template <class T>
void chunkGeneric(const Chunk& c, int n, float* acc, std::byte* out, PixelType outType) {
    for (int i = 0; i < n; i += kBlock) {
        const int m = std::min(kBlock, n - i);
        float a[kBlock];
        int k = 0;
        if (c.first) {
            const T* s = static_cast<const T*>(c.src[0]) + i;
            for (int j = 0; j < m; ++j) a[j] = c.w[0] * sampleToFloat(s[j]);
            k = 1;
        } else {
            for (int j = 0; j < m; ++j) a[j] = acc[i + j];
        }
        for (; k < c.count; ++k) {
            const T* s = static_cast<const T*>(c.src[k]) + i;
            const float w = c.w[k];
            for (int j = 0; j < m; ++j) a[j] = a[j] + w * sampleToFloat(s[j]);
        }
        if (!c.last) {
            std::memcpy(acc + i, a, sizeof(float) * m);
        } else if (outType == PixelType::Float) {
            std::memcpy(reinterpret_cast<float*>(out) + i, a, sizeof(float) * m);
        } else {
            half* o = reinterpret_cast<half*>(out) + i;
            for (int j = 0; j < m; ++j) o[j] = half(a[j]);
        }
    }
}

template <class T>
void rowsGeneric(const Job& job, int y0, int y1) {
    alignas(64) float acc[kSegment];
    const std::size_t outBytes = bytesPerSample(job.out.type());
    for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < job.samplesPerRow; x0 += kSegment) {
            const int n = std::min(kSegment, job.samplesPerRow - x0);
            for (std::size_t k0 = 0; k0 < job.inputs.size(); k0 += kChunk)
                chunkGeneric<T>(chunkOf<T>(job, y, x0, k0), n, acc, job.out.rowBytes(y) + x0 * outBytes,
                                job.out.type());
        }
}

// ---- F16C path: half inputs ---------------------------------------------------------------
// The vector body and the scalar tail compute the same bits: half → float is exact either way,
// then one float multiply and one float add (no FMA), and float → half rounds to nearest even
// through the same instruction family.

#define TL_F16C __attribute__((target("avx2,f16c")))

TL_F16C inline __m256 loadHalf8(const void* src, int i) {
    return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(static_cast<const std::uint16_t*>(src) + i)));
}

TL_F16C inline float loadHalf1(const void* src, int i) {
    return _cvtsh_ss(static_cast<const std::uint16_t*>(src)[i]);
}

// Stores 32 sums: to acc, or to the output as float or half, streaming when asked (and aligned).
template <bool Stream>
TL_F16C inline void storeBlock(const Chunk& c, const __m256 a[4], float* acc, std::byte* out, PixelType outType,
                               int i) {
    if (!c.last) {
        for (int j = 0; j < 4; ++j) _mm256_store_ps(acc + i + 8 * j, a[j]);
    } else if (outType == PixelType::Float) {
        float* o = reinterpret_cast<float*>(out) + i;
        for (int j = 0; j < 4; ++j) {
            if constexpr (Stream) _mm256_stream_ps(o + 8 * j, a[j]);
            else _mm256_storeu_ps(o + 8 * j, a[j]);
        }
    } else {
        auto* o = reinterpret_cast<std::uint16_t*>(out) + i;
        for (int j = 0; j < 4; j += 2) {
            __m256i h = _mm256_set_m128i(_mm256_cvtps_ph(a[j + 1], _MM_FROUND_TO_NEAREST_INT),
                                         _mm256_cvtps_ph(a[j], _MM_FROUND_TO_NEAREST_INT));
            if constexpr (Stream) _mm256_stream_si256(reinterpret_cast<__m256i*>(o + 8 * j), h);
            else _mm256_storeu_si256(reinterpret_cast<__m256i*>(o + 8 * j), h);
        }
    }
}

template <bool Stream>
TL_F16C void chunkF16c(const Chunk& c, int n, float* acc, std::byte* out, PixelType outType) {
    int i = 0;
    for (; i + kBlock <= n; i += kBlock) {
        __m256 a[4];
        int k = 0;
        if (c.first) {
            const __m256 w = _mm256_set1_ps(c.w[0]);
            for (int j = 0; j < 4; ++j) a[j] = _mm256_mul_ps(w, loadHalf8(c.src[0], i + 8 * j));
            k = 1;
        } else {
            for (int j = 0; j < 4; ++j) a[j] = _mm256_load_ps(acc + i + 8 * j);
        }
        for (; k < c.count; ++k) {
            const __m256 w = _mm256_set1_ps(c.w[k]);
            for (int j = 0; j < 4; ++j) a[j] = _mm256_add_ps(a[j], _mm256_mul_ps(w, loadHalf8(c.src[k], i + 8 * j)));
        }
        storeBlock<Stream>(c, a, acc, out, outType, i);
    }
    for (; i < n; ++i) {
        float a = c.first ? c.w[0] * loadHalf1(c.src[0], i) : acc[i];
        for (int k = c.first ? 1 : 0; k < c.count; ++k) a = a + c.w[k] * loadHalf1(c.src[k], i);
        if (!c.last) acc[i] = a;
        else if (outType == PixelType::Float) reinterpret_cast<float*>(out)[i] = a;
        else reinterpret_cast<std::uint16_t*>(out)[i] = _cvtss_sh(a, _MM_FROUND_TO_NEAREST_INT);
    }
}

TL_F16C void rowsF16c(const Job& job, int y0, int y1) {
    alignas(64) float acc[kSegment];
    const std::size_t outBytes = bytesPerSample(job.out.type());
    for (int y = y0; y < y1; ++y) {
        // Streaming stores need 32-byte alignment; blocks keep it when the row starts aligned.
        const bool stream = job.streaming && reinterpret_cast<std::uintptr_t>(job.out.rowBytes(y)) % 32 == 0;
        for (int x0 = 0; x0 < job.samplesPerRow; x0 += kSegment) {
            const int n = std::min(kSegment, job.samplesPerRow - x0);
            std::byte* out = job.out.rowBytes(y) + x0 * outBytes;
            for (std::size_t k0 = 0; k0 < job.inputs.size(); k0 += kChunk) {
                const Chunk c = chunkOf<half>(job, y, x0, k0);
                if (stream) chunkF16c<true>(c, n, acc, out, job.out.type());
                else chunkF16c<false>(c, n, acc, out, job.out.type());
            }
        }
    }
    if (job.streaming) _mm_sfence();  // streaming stores are weakly ordered
}

#undef TL_F16C

bool hasF16c() {
    // F16C from CPUID leaf 1 (ECX bit 29): clang 14's __builtin_cpu_supports does not know "f16c".
    unsigned a = 0, b = 0, c = 0, d = 0;
    static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx") &&
                            __get_cpuid(1, &a, &b, &c, &d) && (c & bit_F16C) != 0;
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

    const Job job{inputs, weights, out, out.width() * out.channels(),
                  out.spec().rowBytes() * std::size_t(out.height()) >= kStreamingBytes};
    void (*rows)(const Job&, int, int) = nullptr;
    switch (inputs[0].type()) {
        case PixelType::U8: rows = rowsGeneric<std::uint8_t>; break;
        case PixelType::U16: rows = rowsGeneric<std::uint16_t>; break;
        case PixelType::Half: rows = hasF16c() ? rowsF16c : rowsGeneric<half>; break;
        case PixelType::Float: rows = rowsGeneric<float>; break;
    }
    constexpr int kRowsPerTask = 16;
    const int tasks = (out.height() + kRowsPerTask - 1) / kRowsPerTask;
    parallelFor(tasks, [&](int t0, int t1) { rows(job, t0 * kRowsPerTask, std::min(out.height(), t1 * kRowsPerTask)); });
    return true;
}

}  // namespace tl
