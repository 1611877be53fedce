#include "lightpaint/capture/light_codec.h"

#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "core/parallel.h"

namespace tl::lightpaint {

namespace {

constexpr char kMagic[4] = {'T', 'L', 'L', 'I'};
constexpr std::uint16_t kFormat = 1;
constexpr std::size_t kHeaderBytes = 4 + 2 + 2 + 4 + 4 + 1 + 1 + 2 + 4 + 8;  // 32
constexpr float kHalfMax = 65504.0f;
constexpr int kMaxIndex = 16383;  // |n| ≤ this, so a left difference fits 16 bits zigzagged

std::uint64_t fnv1a(const std::uint8_t* p, std::size_t n) {
    std::uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

/// Appends v at `at` (the buffer is sized up front). Little-endian machines only (x86-64, like
/// the F16C paths).
template <class T>
void put(std::vector<std::uint8_t>& out, std::size_t& at, T v) {
    std::memcpy(out.data() + at, &v, sizeof(T));
    at += sizeof(T);
}

template <class T>
T get(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

/// The index of |v| (finite, ≥ 0, ≤ 65504): see the header. Ties round away from zero. On the
/// float's bits: above the floor, adding half a unit of the m-bit mantissa and shifting rounds it
/// (a carry moves into the exponent by itself); the floor is a multiply by a power of two (exact).
int magnitudeIndex(float a, int m, int s) {
    const int e0 = s + m;
    if (a < std::ldexp(1.0f, e0)) return static_cast<int>(a * std::ldexp(1.0f, -s) + 0.5f);
    std::uint32_t b;
    std::memcpy(&b, &a, 4);
    const int r = static_cast<int>((b + (1u << (22 - m))) >> (23 - m));
    return r - ((e0 + 126) << m);
}

double indexValue(int n, int m, int s) {
    if (n <= (1 << m)) return std::ldexp(static_cast<double>(n), s);
    const int j = n / (1 << m) - 1, f = n % (1 << m);
    return std::ldexp(1.0 + std::ldexp(static_cast<double>(f), -m), s + m + j);
}

double indexValue(int n, int m, int s);

/// The largest index whose value is ≤ 65504 (65504 itself may round up to 2^16).
int largestIndex(int m, int s) {
    int n = magnitudeIndex(kHalfMax, m, s);
    while (indexValue(n, m, s) > kHalfMax) --n;
    return n;
}

/// `top`: largestIndex(m, s), computed once by the caller.
int signedIndex(float v, int m, int s, int top) {
    if (std::isnan(v)) return 0;
    const float a = std::min(std::fabs(v), kHalfMax);
    const int n = std::min(magnitudeIndex(a, m, s), top);
    return v < 0 ? -n : n;
}

bool validParams(int m, int s) { return m >= 3 && m <= 10 && s >= -24 && s <= -2 && largestIndex(m, s) <= kMaxIndex; }

template <class T>
float sampleAt(ConstImageView v, int y, int i) {
    return static_cast<float>(v.row<T>(y)[i]);
}

float sample(ConstImageView v, int y, int i) {
    return v.type() == PixelType::Half ? sampleAt<half>(v, y, i) : sampleAt<float>(v, y, i);
}

std::string damaged(const std::string& name, const std::string& what) {
    return quoted(name) + ": the lighting image is damaged (" + what + "); run `timelight lightpaint prepare` again.";
}

}  // namespace

float estimateLightNoise(ConstImageView rgb) {
    std::vector<float> d;
    const int n = rgb.width() * 3;
    d.reserve(static_cast<std::size_t>((rgb.height() + 3) / 4) * std::max(0, n - 6));
    for (int y = 0; y < rgb.height(); y += 4)
        for (int i = 6; i < n; ++i) {
            const float a = sample(rgb, y, i), b = sample(rgb, y, i - 3), c = sample(rgb, y, i - 6);
            const float d2 = a - 2.0f * b + c;
            if (std::isfinite(d2)) d.push_back(std::fabs(d2));
        }
    if (d.empty()) return 0.0f;
    auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    return *mid / (0.6745f * std::sqrt(6.0f));
}

int floorStepLog2(float sigma, const LightCodecParams& p) {
    const float target = sigma * p.noiseFraction;
    if (!(target > 0.0f)) return p.minStepLog2;
    return std::clamp(static_cast<int>(std::floor(std::log2(target))), p.minStepLog2, p.maxStepLog2);
}

float quantizeLightValue(float v, int m, int s) {
    const int n = signedIndex(v, m, s, largestIndex(m, s));
    const double a = indexValue(std::abs(n), m, s);
    return static_cast<float>(n < 0 ? -a : a);
}

std::vector<std::uint8_t> encodeLightImage(ConstImageView rgb, const LightCodecParams& p) {
    const int w = rgb.width(), h = rgb.height(), m = std::clamp(p.mantissaBits, 3, 8);
    const int s = std::clamp(floorStepLog2(estimateLightNoise(rgb), p), -24, -2);  // always validParams
    const int rows = std::max(1, p.bandRows);
    const int bands = (h + rows - 1) / rows;
    const int top = largestIndex(m, s);
    std::vector<std::vector<std::uint8_t>> packed(bands);
    parallelFor(bands, [&](int b0, int b1) {
        ZSTD_CCtx* cctx = ZSTD_createCCtx();
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, p.zstdLevel);
        ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
        std::vector<std::uint8_t> planes;
        std::vector<float> row(3 * static_cast<std::size_t>(w));
        for (int b = b0; b < b1; ++b) {
            const int y0 = b * rows, y1 = std::min(h, y0 + rows);
            const std::size_t n = static_cast<std::size_t>(y1 - y0) * w * 3;
            planes.assign(2 * n, 0);
            std::size_t k = 0;
            for (int y = y0; y < y1; ++y) {
                for (int i = 0; i < 3 * w; ++i) row[i] = sample(rgb, y, i);
                int left[3] = {0, 0, 0};
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < 3; ++c, ++k) {
                        const int q = signedIndex(row[3 * x + c], m, s, top);
                        const int r = q - left[c];
                        left[c] = q;
                        const auto z = static_cast<std::uint16_t>(r < 0 ? -2 * r - 1 : 2 * r);
                        planes[k] = static_cast<std::uint8_t>(z & 0xff);
                        planes[n + k] = static_cast<std::uint8_t>(z >> 8);
                    }
            }
            packed[b].resize(ZSTD_compressBound(planes.size()));
            const std::size_t got = ZSTD_compress2(cctx, packed[b].data(), packed[b].size(), planes.data(), planes.size());
            // Compressing into ZSTD_compressBound bytes with valid parameters cannot fail.
            packed[b].resize(ZSTD_isError(got) ? 0 : got);
        }
        ZSTD_freeCCtx(cctx);
    });
    std::size_t total = kHeaderBytes + 4 * static_cast<std::size_t>(bands) + 8;
    for (const auto& band : packed) total += band.size();
    std::vector<std::uint8_t> out(total);
    std::size_t at = 0;
    for (char c : kMagic) put<char>(out, at, c);
    put<std::uint16_t>(out, at, kFormat);
    put<std::uint16_t>(out, at, 3);
    put<std::uint32_t>(out, at, static_cast<std::uint32_t>(w));
    put<std::uint32_t>(out, at, static_cast<std::uint32_t>(h));
    put<std::int8_t>(out, at, static_cast<std::int8_t>(m));
    put<std::int8_t>(out, at, static_cast<std::int8_t>(s));
    put<std::uint16_t>(out, at, static_cast<std::uint16_t>(rows));
    put<std::uint32_t>(out, at, static_cast<std::uint32_t>(bands));
    put<std::uint64_t>(out, at, fnv1a(out.data(), at));
    const std::size_t table = at;
    for (const auto& band : packed) put<std::uint32_t>(out, at, static_cast<std::uint32_t>(band.size()));
    put<std::uint64_t>(out, at, fnv1a(out.data() + table, at - table));
    for (const auto& band : packed) {
        if (!band.empty()) std::memcpy(out.data() + at, band.data(), band.size());
        at += band.size();
    }
    return out;
}

Expected<LightFileLayout> readLightLayout(std::span<const std::uint8_t> f, int width, int height, const std::string& name) {
    if (f.size() < kHeaderBytes || std::memcmp(f.data(), kMagic, 4) != 0)
        return Error::badInput(damaged(name, "not a timelight lighting image"));
    if (get<std::uint64_t>(f.data() + kHeaderBytes - 8) != fnv1a(f.data(), kHeaderBytes - 8))
        return Error::badInput(damaged(name, "its header's checksum is wrong"));
    const int format = get<std::uint16_t>(f.data() + 4);
    if (format != kFormat)
        return Error::badInput(quoted(name) + " is a lighting image of format " + std::to_string(format) + "; this timelight reads format " +
                               std::to_string(kFormat) + ": run `timelight lightpaint prepare` again.");
    LightFileLayout l;
    const int channels = get<std::uint16_t>(f.data() + 6);
    l.width = static_cast<int>(get<std::uint32_t>(f.data() + 8));
    l.height = static_cast<int>(get<std::uint32_t>(f.data() + 12));
    l.mantissaBits = get<std::int8_t>(f.data() + 16);
    l.stepLog2 = get<std::int8_t>(f.data() + 17);
    l.bandRows = get<std::uint16_t>(f.data() + 18);
    const std::uint32_t bands = get<std::uint32_t>(f.data() + 20);
    if (channels != 3 || l.width != width || l.height != height)
        return Error::badInput(quoted(name) + ": the lighting image is " + std::to_string(l.width) + "x" + std::to_string(l.height) +
                               "; the bundle says " + std::to_string(width) + "x" + std::to_string(height) + ".");
    if (!validParams(l.mantissaBits, l.stepLog2) || l.bandRows < 1 ||
        bands != static_cast<std::uint32_t>((height + l.bandRows - 1) / l.bandRows))
        return Error::badInput(damaged(name, "its header is inconsistent"));
    const std::size_t tableEnd = kHeaderBytes + 4 * static_cast<std::size_t>(bands) + 8;
    if (f.size() < tableEnd) return Error::badInput(damaged(name, "it is truncated"));
    if (get<std::uint64_t>(f.data() + tableEnd - 8) != fnv1a(f.data() + kHeaderBytes, tableEnd - 8 - kHeaderBytes))
        return Error::badInput(damaged(name, "its band table's checksum is wrong"));
    std::size_t at = tableEnd;
    for (std::uint32_t b = 0; b < bands; ++b) {
        const std::size_t bytes = get<std::uint32_t>(f.data() + kHeaderBytes + 4 * static_cast<std::size_t>(b));
        l.bandOffset.push_back(at);
        l.bandBytes.push_back(bytes);
        at += bytes;
    }
    if (at != f.size())
        return Error::badInput(damaged(name, "it has " + std::to_string(f.size()) + " bytes; its table says " + std::to_string(at)));
    return l;
}

Status decodeLightImage(std::span<const std::uint8_t> f, const LightFileLayout& l, ImageView out, const std::string& name) {
    const int w = l.width, h = l.height, m = l.mantissaBits, s = l.stepLog2;
    const int maxIndex = largestIndex(m, s);
    // Every index's half, over −maxIndex … maxIndex.
    std::vector<half> lut(2 * static_cast<std::size_t>(maxIndex) + 1);
    for (int n = 0; n <= maxIndex; ++n) {
        const auto v = static_cast<float>(indexValue(n, m, s));
        lut[maxIndex + n] = half(v);
        lut[maxIndex - n] = half(-v);
    }
    const int bands = static_cast<int>(l.bandBytes.size());
    std::vector<std::string> problem(bands);
    parallelFor(bands, [&](int b0, int b1) {
        ZSTD_DCtx* dctx = ZSTD_createDCtx();
        std::vector<std::uint8_t> planes;
        for (int b = b0; b < b1; ++b) {
            const int y0 = b * l.bandRows, y1 = std::min(h, y0 + l.bandRows);
            const std::size_t n = static_cast<std::size_t>(y1 - y0) * w * 3;
            const std::uint8_t* src = f.data() + l.bandOffset[b];
            const std::size_t bytes = l.bandBytes[b];
            // A frame without its content checksum (bit 2 of the frame header descriptor, RFC
            // 8878) could decode damaged data unchecked: refused.
            if (bytes < 5 || (src[4] & 0x04) == 0 || ZSTD_getFrameContentSize(src, bytes) != 2 * n ||
                ZSTD_findFrameCompressedSize(src, bytes) != bytes) {
                problem[b] = "band " + std::to_string(b) + " is not what its table says";
                continue;
            }
            planes.resize(2 * n);
            const std::size_t got = ZSTD_decompressDCtx(dctx, planes.data(), planes.size(), src, bytes);
            if (ZSTD_isError(got) || got != 2 * n) {
                problem[b] = "band " + std::to_string(b) + ": " + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short");
                continue;
            }
            const std::uint8_t* lo = planes.data();
            const std::uint8_t* hi = planes.data() + n;
            bool bad = false;
            for (int y = y0; y < y1; ++y) {
                half* d = out.row<half>(y);
                int q[3] = {0, 0, 0};
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < 3; ++c) {
                        const unsigned z = static_cast<unsigned>(*lo++) | (static_cast<unsigned>(*hi++) << 8);
                        q[c] += static_cast<int>(z >> 1) ^ -static_cast<int>(z & 1);
                        const unsigned at = static_cast<unsigned>(q[c] + maxIndex);
                        bad |= at > static_cast<unsigned>(2 * maxIndex);
                        d[3 * x + c] = lut[std::min(at, static_cast<unsigned>(2 * maxIndex))];
                    }
            }
            if (bad) problem[b] = "band " + std::to_string(b) + " has values out of range";
        }
        ZSTD_freeDCtx(dctx);
    });
    for (const std::string& p : problem)
        if (!p.empty()) return Error::badInput(damaged(name, p));
    return {};
}

}  // namespace tl::lightpaint
