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

/// acc (count·4 floats) += w[x >> shift] · frame row (count RGBA half pixels), two pixels per step.
__attribute__((target("avx2,f16c"))) void accumulateHalf4(float* acc, const std::uint16_t* src, const float* w, int count,
                                                          int shift) {
    int x = 0;
    for (; x + 2 <= count; x += 2) {
        __m256 v = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 4 * x)));
        __m256 k = _mm256_set_m128(_mm_set1_ps(w[(x + 1) >> shift]), _mm_set1_ps(w[x >> shift]));
        __m256 a = _mm256_loadu_ps(acc + 4 * x);
        _mm256_storeu_ps(acc + 4 * x, _mm256_add_ps(a, _mm256_mul_ps(k, v)));
    }
    for (; x < count; ++x)
        for (int c = 0; c < 4; ++c) acc[4 * x + c] += w[x >> shift] * _cvtsh_ss(src[4 * x + c]);
}

void accumulateAny(int C, float* acc, const float* src, const float* w, int count, int wStride, int shift) {
    switch (C) {
    case 1: accumulate<1>(acc, src, w, count, wStride, shift); break;
    case 2: accumulate<2>(acc, src, w, count, wStride, shift); break;
    case 3: accumulate<3>(acc, src, w, count, wStride, shift); break;
    default: accumulate<4>(acc, src, w, count, wStride, shift); break;
    }
}

__attribute__((target("avx,f16c"))) void floatToHalfF16c(const float* src, std::uint16_t* dst, int n) {
    int i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), _mm256_cvtps_ph(_mm256_loadu_ps(src + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; ++i) dst[i] = _cvtss_sh(src[i], _MM_FROUND_TO_NEAREST_INT);
}

void storeRow(ImageView out, int y, int x0, int count, const float* acc) {
    const int n = count * out.channels();
    if (out.type() == PixelType::Float) {
        std::memcpy(out.row<float>(y) + static_cast<std::size_t>(x0) * out.channels(), acc, sizeof(float) * n);
    } else if (haveF16c()) {
        floatToHalfF16c(acc, reinterpret_cast<std::uint16_t*>(out.row<half>(y) + static_cast<std::size_t>(x0) * out.channels()), n);
    } else {
        half* d = out.row<half>(y) + static_cast<std::size_t>(x0) * out.channels();
        for (int i = 0; i < n; ++i) d[i] = half(acc[i]);
    }
}

}  // namespace

namespace {

/// Geometry shared by the paths: whether the map is aggregated, the tiles of a row.
struct Layout {
    int w = 0, h = 0, C = 0, W = 0, shift = 0, rowsPerTask = 1, coefH = 0, tilesX = 0;
};

Status checkShapes(const ShutterSet& set, const CoefficientMap& coef, int w, int h, Layout& L) {
    const bool full = coef.width == w && coef.height == h;
    const bool agg = !full && coef.width == (w + 1) / 2 && coef.height == (h + 1) / 2;
    if ((!full && !agg) || coef.count != set.count() ||
        coef.values.size() != static_cast<std::size_t>(coef.width) * coef.height * coef.count)
        return Error::internal("temporalSum: the coefficient map does not fit the frames.");
    L.w = w;
    L.h = h;
    L.W = set.window();
    L.shift = agg ? 1 : 0;
    L.rowsPerTask = agg ? 2 : 1;
    L.coefH = coef.height;
    L.tilesX = (w + kTile - 1) / kTile;
    return {};
}

/// The weights q/e of one tile, transposed ([τ][u], kTile apart), and which τ are non-zero.
void tileWeights(const ShutterSet& set, const ShutterLut* lut, bool useLut, const CoefficientMap& coef, const Layout& L,
                 const TemporalSumParams& p, int cy, int x0, float* qt, std::uint8_t* any, float* q) {
    const int W = L.W;
    const int count = std::min(kTile, L.w - x0);
    const int u0 = x0 >> L.shift, uN = ((x0 + count - 1) >> L.shift) - u0 + 1;
    std::fill(any, any + W, 0);
    for (int u = 0; u < uN; ++u) {
        const float* c = coef.at(u0 + u, cy);
        if (useLut) {  // the LUT cell's rows mixed straight into the transposed weights
            const float* rows[ShutterLut::kMaxShutters];
            float lw[ShutterLut::kMaxShutters], le[ShutterLut::kMaxShutters];
            const int nv = lut->cell(c, rows, lw, le);
            float e = 0.f;
            for (int k = 0; k < nv; ++k) e += lw[k] * le[k];
            const float sc = p.normalize ? (e > 0.f ? 1.f / e : 0.f) : 1.f;
            for (int k = 0; k < nv; ++k) lw[k] *= sc;
            // Row by row (contiguous, vectorized), in the vertex order, then transposed.
            for (int t = 0; t < W; ++t) q[t] = lw[0] * rows[0][t];
            for (int k = 1; k < nv; ++k)
                for (int t = 0; t < W; ++t) q[t] = q[t] + lw[k] * rows[k][t];
            for (int t = 0; t < W; ++t) {
                qt[static_cast<std::size_t>(t) * kTile + u] = q[t];
                any[t] |= q[t] != 0.f;
            }
        } else {
            double eq = pixelShutter(set, lut, c, q, p);
            const float sc = p.normalize ? (eq > 0 ? static_cast<float>(1.0 / eq) : 0.f) : 1.f;
            for (int t = 0; t < W; ++t) {
                float v = q[t] * sc;
                qt[static_cast<std::size_t>(t) * kTile + u] = v;
                any[t] |= v != 0.f;
            }
        }
    }
}

/// Sum the frames of one tile row with its weights.
void tileSum(std::span<const ConstImageView> frames, ImageView out, const Layout& L, bool fast4, int y, int x0,
             const float* qt, const std::uint8_t* any, float* acc, float* buf) {
    const int count = std::min(kTile, L.w - x0);
    std::fill(acc, acc + count * L.C, 0.f);
    for (int t = 0; t < L.W; ++t) {
        if (!any[t]) continue;
        const ConstImageView& f = frames[static_cast<std::size_t>(t)];
        const float* wt = qt + static_cast<std::size_t>(t) * kTile;
        if (fast4) {
            accumulateHalf4(acc, reinterpret_cast<const std::uint16_t*>(f.row<half>(y)) + 4 * x0, wt, count, L.shift);
        } else {
            loadRow(f, y, x0, count, buf);
            accumulateAny(L.C, acc, buf, wt, count, 1, L.shift);
        }
    }
    storeRow(out, y, x0, count, acc);
}

Status checkFrames(std::span<const ConstImageView> frames, ImageView out, int W, bool& fast4) {
    if (static_cast<int>(frames.size()) != W || W == 0)
        return Error::internal("temporalSum: " + std::to_string(frames.size()) + " frames for a window of " + std::to_string(W) + ".");
    if (out.type() != PixelType::Half && out.type() != PixelType::Float)
        return Error::internal("temporalSum: the output must be half or float.");
    for (const auto& f : frames)
        if (f.width() != out.width() || f.height() != out.height() || f.channels() != out.channels())
            return Error::internal("temporalSum: frames and output differ in size or channels.");
    fast4 = out.channels() == 4 && haveF16c() && __builtin_cpu_supports("avx2");
    for (const auto& f : frames) fast4 &= f.type() == PixelType::Half;
    return {};
}

}  // namespace

Status temporalSum(const ShutterSet& set, const CoefficientMap& coef, std::span<const ConstImageView> frames,
                   ImageView out, const TemporalSumParams& p, const ShutterLut* lutIn) {
    bool fast4 = false;
    if (Status s = checkFrames(frames, out, set.window(), fast4); !s) return s;
    Layout L;
    if (Status s = checkShapes(set, coef, out.width(), out.height(), L); !s) return s;
    L.C = out.channels();
    std::unique_ptr<ShutterLut> ownLut;
    const ShutterLut* lut = lutIn;
    if (p.method == InterpolationMethod::Lut && set.count() <= ShutterLut::kMaxShutters && !lut) {
        ownLut = std::make_unique<ShutterLut>(set, 0, p.interpolation);
        lut = ownLut.get();
    }
    const bool useLut = p.method == InterpolationMethod::Lut && lut && !lut->empty() && set.count() <= ShutterLut::kMaxShutters;
    const int W = L.W;
    parallelFor(L.coefH, [&](int cy0, int cy1) {
        std::vector<float> q(static_cast<std::size_t>(W)), qt(static_cast<std::size_t>(kTile) * W);
        std::vector<float> acc(static_cast<std::size_t>(kTile) * L.C), buf(static_cast<std::size_t>(kTile) * L.C);
        std::vector<std::uint8_t> any(static_cast<std::size_t>(W));
        for (int cy = cy0; cy < cy1; ++cy)
            for (int x0 = 0; x0 < L.w; x0 += kTile) {
                tileWeights(set, lut, useLut, coef, L, p, cy, x0, qt.data(), any.data(), q.data());
                for (int r = 0; r < L.rowsPerTask; ++r) {
                    const int y = cy * L.rowsPerTask + r;
                    if (y < L.h) tileSum(frames, out, L, fast4, y, x0, qt.data(), any.data(), acc.data(), buf.data());
                }
            }
    });
    return {};
}

Expected<PixelWeights> precomputeWeights(const ShutterSet& set, const CoefficientMap& coef, int width, int height,
                                         const TemporalSumParams& p, const ShutterLut* lut) {
    Layout L;
    if (Status s = checkShapes(set, coef, width, height, L); !s) return s.error();
    std::unique_ptr<ShutterLut> ownLut;
    if (p.method == InterpolationMethod::Lut && set.count() <= ShutterLut::kMaxShutters && !lut) {
        ownLut = std::make_unique<ShutterLut>(set, 0, p.interpolation);
        lut = ownLut.get();
    }
    const bool useLut = p.method == InterpolationMethod::Lut && lut && !lut->empty() && set.count() <= ShutterLut::kMaxShutters;
    PixelWeights pw;
    pw.width = width;
    pw.height = height;
    pw.window = L.W;
    pw.aggregate = L.shift == 1;
    const std::size_t tiles = static_cast<std::size_t>(L.coefH) * L.tilesX;
    pw.qt.assign(tiles * static_cast<std::size_t>(L.W) * kTile, 0.f);
    pw.any.assign(tiles * static_cast<std::size_t>(L.W), 0);
    parallelFor(L.coefH, [&](int cy0, int cy1) {
        std::vector<float> q(static_cast<std::size_t>(L.W));
        for (int cy = cy0; cy < cy1; ++cy)
            for (int tx = 0; tx < L.tilesX; ++tx) {
                const std::size_t id = static_cast<std::size_t>(cy) * L.tilesX + tx;
                tileWeights(set, lut, useLut, coef, L, p, cy, tx * kTile, pw.qt.data() + id * L.W * kTile,
                            pw.any.data() + id * L.W, q.data());
            }
    });
    return pw;
}

Status temporalSum(const PixelWeights& pw, std::span<const ConstImageView> frames, ImageView out) {
    bool fast4 = false;
    if (Status s = checkFrames(frames, out, pw.window, fast4); !s) return s;
    if (out.width() != pw.width || out.height() != pw.height)
        return Error::internal("temporalSum: the weights were made for another frame size.");
    Layout L;
    L.w = pw.width;
    L.h = pw.height;
    L.C = out.channels();
    L.W = pw.window;
    L.shift = pw.aggregate ? 1 : 0;
    L.rowsPerTask = pw.aggregate ? 2 : 1;
    L.coefH = pw.aggregate ? (pw.height + 1) / 2 : pw.height;
    L.tilesX = (pw.width + kTile - 1) / kTile;
    parallelFor(L.coefH, [&](int cy0, int cy1) {
        std::vector<float> acc(static_cast<std::size_t>(kTile) * L.C), buf(static_cast<std::size_t>(kTile) * L.C);
        for (int cy = cy0; cy < cy1; ++cy)
            for (int tx = 0; tx < L.tilesX; ++tx) {
                const std::size_t id = static_cast<std::size_t>(cy) * L.tilesX + tx;
                for (int r = 0; r < L.rowsPerTask; ++r) {
                    const int y = cy * L.rowsPerTask + r;
                    if (y < L.h)
                        tileSum(frames, out, L, fast4, y, tx * kTile, pw.qt.data() + id * L.W * kTile, pw.any.data() + id * L.W,
                                acc.data(), buf.data());
                }
            }
    });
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

Status checkHalf(std::span<const ConstImageView> frames, const ImageSpec& spec) {
    for (const auto& f : frames)
        if (f.type() != PixelType::Half || f.spec() != spec)
            return Error::internal("BoxRunningSum: frames must be half, all of one size.");
    return {};
}

/// tmp[i] ±= frame sample i, in double: exact (see the header), F16C/AVX when present.
__attribute__((target("avx,f16c"))) void addChunkF16c(double* tmp, const std::uint16_t* s, int m, bool negate) {
    int i = 0;
    for (; i + 8 <= m; i += 8) {
        __m256 v = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i)));
        __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v)), hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
        __m256d a = _mm256_loadu_pd(tmp + i), b = _mm256_loadu_pd(tmp + i + 4);
        _mm256_storeu_pd(tmp + i, negate ? _mm256_sub_pd(a, lo) : _mm256_add_pd(a, lo));
        _mm256_storeu_pd(tmp + i + 4, negate ? _mm256_sub_pd(b, hi) : _mm256_add_pd(b, hi));
    }
    for (; i < m; ++i) tmp[i] += negate ? -double(_cvtsh_ss(s[i])) : double(_cvtsh_ss(s[i]));
}

void addChunk(double* tmp, const std::uint16_t* s, int m, bool negate) {
    if (haveF16c()) return addChunkF16c(tmp, s, m, negate);
    for (int i = 0; i < m; ++i) {
        half h;
        h.setBits(s[i]);
        tmp[i] += negate ? -double(float(h)) : double(float(h));
    }
}

void addFrames(std::vector<double>& acc, const ImageSpec& spec, std::span<const ConstImageView> add,
               std::span<const ConstImageView> sub) {
    const int n = spec.width * spec.channels;
    parallelFor(spec.height, [&](int y0, int y1) {
        std::vector<const std::uint16_t*> plus(add.size()), minus(sub.size());
        double tmp[512];
        for (int y = y0; y < y1; ++y) {
            double* a = acc.data() + static_cast<std::size_t>(y) * n;
            for (std::size_t k = 0; k < add.size(); ++k) plus[k] = reinterpret_cast<const std::uint16_t*>(add[k].row<half>(y));
            for (std::size_t k = 0; k < sub.size(); ++k) minus[k] = reinterpret_cast<const std::uint16_t*>(sub[k].row<half>(y));
            // Chunks of a row summed over every frame in a cache-resident buffer, then added once:
            // the 64-bit accumulator is read and written once per advance, not once per frame.
            for (int i0 = 0; i0 < n; i0 += 512) {
                const int m = std::min(512, n - i0);
                std::fill(tmp, tmp + m, 0.0);
                for (const auto* s : plus) addChunk(tmp, s + i0, m, false);
                for (const auto* r : minus) addChunk(tmp, r + i0, m, true);
                for (int i = 0; i < m; ++i) a[i0 + i] += tmp[i];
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
    m_acc.assign(static_cast<std::size_t>(m_spec.width) * m_spec.height * m_spec.channels, 0.0);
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
    const double k = scale;
    parallelFor(m_spec.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const double* a = m_acc.data() + static_cast<std::size_t>(y) * n;
            if (out.type() == PixelType::Float) {
                float* d = out.row<float>(y);
                for (int i = 0; i < n; ++i) d[i] = static_cast<float>(a[i] * k);
            } else {
                half* d = out.row<half>(y);
                for (int i = 0; i < n; ++i) d[i] = half(static_cast<float>(a[i] * k));
            }
        }
    });
    return {};
}

}  // namespace tl::temporal
