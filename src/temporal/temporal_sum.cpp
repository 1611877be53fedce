#include "temporal/temporal_sum.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "core/parallel.h"

namespace tl::temporal {

CoefficientMap CoefficientMap::uniform(int width, int height, int count, int which) {
    CoefficientMap m{width, height, count, {}};
    m.values.assign(static_cast<std::size_t>(width) * height * count, 0.f);
    for (std::size_t p = 0; p < static_cast<std::size_t>(width) * height; ++p) m.values[p * count + which] = 1.f;
    return m;
}

double pixelShutter(const ShutterSet& set, const ShutterLut* lut, const float* c, float* q, const TemporalSumParams& p) {
    const int n = set.count();
    if (p.method == InterpolationMethod::Lut && lut && !lut->empty() && n <= ShutterLut::kMaxShutters) {
        lut->lookup(c, q);
        double e = 0.0;
        for (int i = 0; i < n; ++i) e += std::max(c[i], 0.f) * set.accumulation(i).exposure;
        double cs = 0.0;
        for (int i = 0; i < n; ++i) cs += std::max(c[i], 0.f);
        return cs > 0 ? e / cs : 0.0;
    }
    InterpolationParams ip = p.interpolation;
    ip.shrink = p.method != InterpolationMethod::Naive;
    std::span<float> qs(q, static_cast<std::size_t>(set.window()));
    if (n <= ShutterLut::kMaxShutters) return set.interpolate(std::span<const float>(c, static_cast<std::size_t>(n)), qs, ip);
    // More shutters: exact on the four largest coefficients.
    float top[64];
    std::vector<float> heap;
    float* cc = n <= 64 ? top : (heap.resize(static_cast<std::size_t>(n)), heap.data());
    int best[4] = {-1, -1, -1, -1};
    for (int i = 0; i < n; ++i) {
        float v = c[i];
        for (int k = 0; k < 4; ++k) {
            if (best[k] < 0 || v > c[best[k]]) {
                for (int j = 3; j > k; --j) best[j] = best[j - 1];
                best[k] = i;
                break;
            }
        }
    }
    std::fill(cc, cc + n, 0.f);
    for (int k = 0; k < 4; ++k)
        if (best[k] >= 0) cc[best[k]] = std::max(c[best[k]], 0.f);
    return set.interpolate(std::span<const float>(cc, static_cast<std::size_t>(n)), qs, ip);
}

namespace {

constexpr int kTile = 64;

bool haveF16c() {
    static const bool f = __builtin_cpu_supports("avx") && __builtin_cpu_supports("f16c");
    return f;
}

__attribute__((target("avx,f16c"))) void halfToFloatF16c(const std::uint16_t* src, float* dst, int n) {
    int i = 0;
    for (; i + 8 <= n; i += 8)
        _mm256_storeu_ps(dst + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i))));
    for (; i < n; ++i) dst[i] = _cvtsh_ss(src[i]);
}

/// Samples [x0, x0 + n) · channels of row y as float.
void loadRow(ConstImageView v, int y, int x0, int count, float* dst) {
    const int C = v.channels();
    const int n = count * C;
    switch (v.type()) {
    case PixelType::Half: {
        const auto* s = reinterpret_cast<const std::uint16_t*>(v.row<half>(y)) + static_cast<std::size_t>(x0) * C;
        if (haveF16c()) halfToFloatF16c(s, dst, n);
        else for (int i = 0; i < n; ++i) { half hv; hv.setBits(s[i]); dst[i] = static_cast<float>(hv); }
        break;
    }
    case PixelType::Float: std::memcpy(dst, v.row<float>(y) + static_cast<std::size_t>(x0) * C, sizeof(float) * n); break;
    case PixelType::U8: {
        const auto* s = v.row<std::uint8_t>(y) + static_cast<std::size_t>(x0) * C;
        for (int i = 0; i < n; ++i) dst[i] = s[i] * (1.f / 255.f);
        break;
    }
    case PixelType::U16: {
        const auto* s = v.row<std::uint16_t>(y) + static_cast<std::size_t>(x0) * C;
        for (int i = 0; i < n; ++i) dst[i] = s[i] * (1.f / 65535.f);
        break;
    }
    }
}

template <int C>
void accumulate(float* acc, const float* src, const float* w, int count, int wStride, int shift) {
    for (int x = 0; x < count; ++x) {
        const float k = w[(x >> shift) * wStride];
        for (int c = 0; c < C; ++c) acc[x * C + c] += k * src[x * C + c];
    }
}

void accumulateAny(int C, float* acc, const float* src, const float* w, int count, int wStride, int shift) {
    switch (C) {
    case 1: accumulate<1>(acc, src, w, count, wStride, shift); break;
    case 2: accumulate<2>(acc, src, w, count, wStride, shift); break;
    case 3: accumulate<3>(acc, src, w, count, wStride, shift); break;
    default: accumulate<4>(acc, src, w, count, wStride, shift); break;
    }
}

void storeRow(ImageView out, int y, int x0, int count, const float* acc) {
    const int n = count * out.channels();
    if (out.type() == PixelType::Float) {
        std::memcpy(out.row<float>(y) + static_cast<std::size_t>(x0) * out.channels(), acc, sizeof(float) * n);
    } else {
        half* d = out.row<half>(y) + static_cast<std::size_t>(x0) * out.channels();
        for (int i = 0; i < n; ++i) d[i] = half(acc[i]);
    }
}

}  // namespace

Status temporalSum(const ShutterSet& set, const CoefficientMap& coef, std::span<const ConstImageView> frames,
                   ImageView out, const TemporalSumParams& p, const ShutterLut* lutIn) {
    const int W = set.window();
    if (static_cast<int>(frames.size()) != W || W == 0)
        return Error::internal("temporalSum: " + std::to_string(frames.size()) + " frames for a window of " + std::to_string(W) + ".");
    if (out.type() != PixelType::Half && out.type() != PixelType::Float)
        return Error::internal("temporalSum: the output must be half or float.");
    for (const auto& f : frames)
        if (f.width() != out.width() || f.height() != out.height() || f.channels() != out.channels())
            return Error::internal("temporalSum: frames and output differ in size or channels.");
    const int w = out.width(), h = out.height(), C = out.channels();
    const bool full = coef.width == w && coef.height == h;
    const bool agg = !full && coef.width == (w + 1) / 2 && coef.height == (h + 1) / 2;
    if ((!full && !agg) || coef.count != set.count() || coef.values.size() != static_cast<std::size_t>(coef.width) * coef.height * coef.count)
        return Error::internal("temporalSum: the coefficient map does not fit the frames.");

    std::unique_ptr<ShutterLut> ownLut;
    const ShutterLut* lut = lutIn;
    if (p.method == InterpolationMethod::Lut && set.count() <= ShutterLut::kMaxShutters && !lut) {
        ownLut = std::make_unique<ShutterLut>(set, 0, p.interpolation);
        lut = ownLut.get();
    }
    const int shift = agg ? 1 : 0;
    const int rowsPerTask = agg ? 2 : 1;
    parallelFor(coef.height, [&](int cy0, int cy1) {
        std::vector<float> q(static_cast<std::size_t>(kTile) * W), e(kTile), scale(kTile);
        std::vector<float> acc(static_cast<std::size_t>(kTile) * C), buf(static_cast<std::size_t>(kTile) * C);
        std::vector<float> qt(static_cast<std::size_t>(kTile) * W);  // transposed: [τ][u]
        std::vector<char> any(static_cast<std::size_t>(W));
        for (int cy = cy0; cy < cy1; ++cy) {
            for (int x0 = 0; x0 < w; x0 += kTile) {
                const int count = std::min(kTile, w - x0);
                const int u0 = x0 >> shift, uN = ((x0 + count - 1) >> shift) - u0 + 1;
                for (int u = 0; u < uN; ++u) {
                    double eq = pixelShutter(set, lut, coef.at(u0 + u, cy), q.data() + static_cast<std::size_t>(u) * W, p);
                    scale[static_cast<std::size_t>(u)] = p.normalize ? (eq > 0 ? static_cast<float>(1.0 / eq) : 0.f) : 1.f;
                }
                std::fill(any.begin(), any.end(), 0);
                for (int u = 0; u < uN; ++u)
                    for (int t = 0; t < W; ++t) {
                        float v = q[static_cast<std::size_t>(u) * W + t] * scale[static_cast<std::size_t>(u)];
                        qt[static_cast<std::size_t>(t) * kTile + u] = v;
                        any[static_cast<std::size_t>(t)] |= v != 0.f;
                    }
                for (int r = 0; r < rowsPerTask; ++r) {
                    const int y = cy * rowsPerTask + r;
                    if (y >= h) break;
                    std::fill(acc.begin(), acc.begin() + count * C, 0.f);
                    for (int t = 0; t < W; ++t) {
                        if (!any[static_cast<std::size_t>(t)]) continue;
                        loadRow(frames[static_cast<std::size_t>(t)], y, x0, count, buf.data());
                        accumulateAny(C, acc.data(), buf.data(), qt.data() + static_cast<std::size_t>(t) * kTile, count, 1, shift);
                    }
                    storeRow(out, y, x0, count, acc.data());
                }
            }
        }
    });
    (void)rowsPerTask;
    return {};
}

bool isBoxShutter(const ShutterFunction& s, int* first, int* length) {
    int a = -1, b = -1;
    float v = 0.f;
    for (int k = 0; k < s.window(); ++k) {
        float x = s.weights[static_cast<std::size_t>(k)];
        if (x == 0.f) continue;
        if (a < 0) { a = k; v = x; }
        else if (x != v || b != k - 1) return false;
        b = k;
    }
    if (a < 0) return false;
    if (first) *first = a;
    if (length) *length = b - a + 1;
    return true;
}

namespace {
constexpr double kFixed = 16777216.0;  // 2^24: every half value is an integer multiple of 2^-24

Status checkHalf(std::span<const ConstImageView> frames, const ImageSpec& spec) {
    for (const auto& f : frames)
        if (f.type() != PixelType::Half || f.spec() != spec)
            return Error::internal("BoxRunningSum: frames must be half, all of one size.");
    return {};
}

void addFrames(std::vector<std::int64_t>& acc, const ImageSpec& spec, std::span<const ConstImageView> add,
               std::span<const ConstImageView> sub) {
    const int n = spec.width * spec.channels;
    parallelFor(spec.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            std::int64_t* a = acc.data() + static_cast<std::size_t>(y) * n;
            for (const auto& f : add) {
                const half* s = f.row<half>(y);
                for (int i = 0; i < n; ++i) a[i] += static_cast<std::int64_t>(static_cast<double>(static_cast<float>(s[i])) * kFixed);
            }
            for (const auto& f : sub) {
                const half* s = f.row<half>(y);
                for (int i = 0; i < n; ++i) a[i] -= static_cast<std::int64_t>(static_cast<double>(static_cast<float>(s[i])) * kFixed);
            }
        }
    });
}
}  // namespace

Status BoxRunningSum::reset(int t, std::span<const ConstImageView> frames) {
    if (static_cast<int>(frames.size()) != m_width || frames.empty())
        return Error::internal("BoxRunningSum: reset needs a full window of frames.");
    m_spec = frames[0].spec();
    if (Status s = checkHalf(frames, m_spec); !s) return s;
    m_acc.assign(static_cast<std::size_t>(m_spec.width) * m_spec.height * m_spec.channels, 0);
    addFrames(m_acc, m_spec, frames, {});
    m_start = t;
    return {};
}

Status BoxRunningSum::advance(std::span<const ConstImageView> leaving, std::span<const ConstImageView> entering) {
    if (m_start < 0 || leaving.size() != entering.size())
        return Error::internal("BoxRunningSum: advance before reset, or unequal frame counts.");
    if (Status s = checkHalf(leaving, m_spec); !s) return s;
    if (Status s = checkHalf(entering, m_spec); !s) return s;
    addFrames(m_acc, m_spec, entering, leaving);
    m_start += static_cast<int>(entering.size());
    return {};
}

Status BoxRunningSum::write(ImageView out, double scale) const {
    if (out.width() != m_spec.width || out.height() != m_spec.height || out.channels() != m_spec.channels ||
        (out.type() != PixelType::Half && out.type() != PixelType::Float))
        return Error::internal("BoxRunningSum: the output does not fit.");
    const int n = m_spec.width * m_spec.channels;
    const double k = scale / kFixed;
    parallelFor(m_spec.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const std::int64_t* a = m_acc.data() + static_cast<std::size_t>(y) * n;
            if (out.type() == PixelType::Float) {
                float* d = out.row<float>(y);
                for (int i = 0; i < n; ++i) d[i] = static_cast<float>(static_cast<double>(a[i]) * k);
            } else {
                half* d = out.row<half>(y);
                for (int i = 0; i < n; ++i) d[i] = half(static_cast<float>(static_cast<double>(a[i]) * k));
            }
        }
    });
    return {};
}

}  // namespace tl::temporal
