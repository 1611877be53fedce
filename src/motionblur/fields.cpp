#include "motionblur/fields.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <glm/geometric.hpp>

#include "core/parallel.h"

namespace tl::motionblur {

Expected<Image> diffuseMotionField(int width, int height, std::span<const FieldAnnotation> annotations,
                                   const solvers::DiffusionParams& params, Progress& progress) {
    Image values(width, height, 2, PixelType::Float);
    if (annotations.empty()) return values;
    Image mask(width, height, 1, PixelType::Float);
    Image cover(width, height, 1, PixelType::Float);
    for (const FieldAnnotation& a : annotations) {
        glm::vec2 m = a.to - a.from;
        // Coverage of this annotation alone, so a later one overrides an earlier one.
        PixelRect b;
        if (a.brush.empty()) {
            glm::vec2 seg[2] = {a.from, a.to};
            b = strokeBounds(seg, a.widthPx, width, height);
            drawStroke(cover.view(), seg, a.widthPx);
        } else if (a.brush.size() == 1) {
            glm::vec2 dab[2] = {a.brush[0], a.brush[0] + glm::vec2(0.01f, 0.0f)};
            b = strokeBounds(dab, a.brushWidthPx, width, height);
            drawStroke(cover.view(), dab, a.brushWidthPx);
        } else {
            b = strokeBounds(a.brush, a.brushWidthPx, width, height);
            drawStroke(cover.view(), a.brush, a.brushWidthPx);
        }
        for (int y = b.y0; y < b.y1; ++y)
            for (int x = b.x0; x < b.x1; ++x) {
                float& c = cover.at<float>(x, y);
                if (c >= 0.5f) {
                    mask.at<float>(x, y) = 1.0f;
                    values.at<float>(x, y, 0) = m.x;
                    values.at<float>(x, y, 1) = m.y;
                }
                c = 0.0f;
            }
    }
    return solvers::diffuse(mask.view(), values.view(), params, progress);
}

namespace {

PixelRect clip(PixelRect r, int w, int h) {
    if (r.x0 == 0 && r.y0 == 0 && r.x1 == 0 && r.y1 == 0) return {0, 0, w, h};
    return {std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, w), std::min(r.y1, h)};
}

/// Bilinear sample of C channels at continuous position (x, y) (pixel centres at i + 0.5),
/// edge-clamped, added to acc.
template <int C>
inline void addBilinear(const float* base, std::size_t strideF, int W, int H, float x, float y, float* acc) {
    float fx = std::min(std::max(x - 0.5f, 0.0f), float(W - 1)), fy = std::min(std::max(y - 0.5f, 0.0f), float(H - 1));
    int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    int dx = x0 + 1 < W ? C : 0;
    std::size_t dy = y0 + 1 < H ? strideF : 0;
    float ax = fx - x0, ay = fy - y0;
    const float* p = base + y0 * strideF + static_cast<std::size_t>(x0) * C;
    float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    for (int c = 0; c < C; ++c) acc[c] += w00 * p[c] + w10 * p[dx + c] + w01 * p[dy + c] + w11 * p[dy + dx + c];
}

/// A 4-channel accumulator: one SSE register where the target has SSE2 (x86-64 always does).
struct Acc4 {
#if defined(__SSE2__)
    __m128 v = _mm_setzero_ps();
    void load(const float* p) { v = _mm_loadu_ps(p); }
    void add(const float* base, std::size_t strideF, int W, int H, float x, float y) {
        float fx = std::min(std::max(x - 0.5f, 0.0f), float(W - 1)), fy = std::min(std::max(y - 0.5f, 0.0f), float(H - 1));
        int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
        int dx = x0 + 1 < W ? 4 : 0;
        std::size_t dy = y0 + 1 < H ? strideF : 0;
        float ax = fx - x0, ay = fy - y0;
        const float* p = base + y0 * strideF + static_cast<std::size_t>(x0) * 4;
        __m128 top = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1 - ax), _mm_loadu_ps(p)), _mm_mul_ps(_mm_set1_ps(ax), _mm_loadu_ps(p + dx)));
        __m128 bot = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1 - ax), _mm_loadu_ps(p + dy)),
                                _mm_mul_ps(_mm_set1_ps(ax), _mm_loadu_ps(p + dy + dx)));
        v = _mm_add_ps(v, _mm_add_ps(_mm_mul_ps(_mm_set1_ps(1 - ay), top), _mm_mul_ps(_mm_set1_ps(ay), bot)));
    }
    void store(float* d, float scale) { _mm_storeu_ps(d, _mm_mul_ps(v, _mm_set1_ps(scale))); }
#else
    float v[4] = {0, 0, 0, 0};
    void load(const float* p) { std::copy(p, p + 4, v); }
    void add(const float* base, std::size_t strideF, int W, int H, float x, float y) { addBilinear<4>(base, strideF, W, H, x, y, v); }
    void store(float* d, float scale) { for (int c = 0; c < 4; ++c) d[c] = v[c] * scale; }
#endif
};

/// The generic accumulator for 1–3 channels.
template <int C>
struct AccN {
    float v[C] = {};
    void load(const float* p) { std::copy(p, p + C, v); }
    void add(const float* base, std::size_t strideF, int W, int H, float x, float y) { addBilinear<C>(base, strideF, W, H, x, y, v); }
    void store(float* d, float scale) { for (int c = 0; c < C; ++c) d[c] = v[c] * scale; }
};

template <int C>
void integrateT(ConstImageView src, ConstImageView field, const FieldBlurParams& p, ImageView dst, PixelRect r) {
    const int W = src.width(), H = src.height();
    const float* sbase = src.row<float>(0);
    const std::size_t sstride = src.stride() / sizeof(float);
    // Unit directions, read by the streamline walk at every step.
    Image dirs;
    if (p.streamline) {
        dirs = Image::uninitialized({W, H, 2, PixelType::Float});
        parallelFor(H, [&](int b, int e) {
            for (int y = b; y < e; ++y) {
                const float* m = field.row<float>(y);
                float* d = dirs.row<float>(y);
                for (int x = 0; x < W; ++x) {
                    float l = std::sqrt(m[2 * x] * m[2 * x] + m[2 * x + 1] * m[2 * x + 1]);
                    float inv = l > 1e-6f ? 1.0f / l : 0.0f;
                    d[2 * x] = m[2 * x] * inv;
                    d[2 * x + 1] = m[2 * x + 1] * inv;
                }
            }
        });
    }
    const float* dbase = p.streamline ? dirs.row<float>(0) : nullptr;
    const std::size_t dstride = p.streamline ? dirs.stride() / sizeof(float) : 0;
    parallelFor(r.height(), [&](int b, int e) {
        for (int y = r.y0 + b; y < r.y0 + e; ++y) {
            const float* mrow = field.row<float>(y);
            const float* srow = src.row<float>(y);
            float* drow = dst.row<float>(y);
            for (int x = r.x0; x < r.x1; ++x) {
                glm::vec2 m(mrow[2 * x], mrow[2 * x + 1]);
                float l = std::sqrt(m.x * m.x + m.y * m.y);
                if (!(l >= 1.0f)) {
                    for (int c = 0; c < C; ++c) drow[x * C + c] = srow[x * C + c];
                    continue;
                }
                int n = static_cast<int>(std::floor(l));
                glm::vec2 d = m / l;
                // Samples gather from p − t·m: `back` steps along −d (t > 0), `fwd` along +d.
                int back = p.anchor == Anchor::Start ? n : p.anchor == Anchor::End ? 0 : n - n / 2;
                int fwd = n - back;
                std::conditional_t<C == 4, Acc4, AccN<C>> acc;
                glm::vec2 p0(x + 0.5f, y + 0.5f);
                acc.load(srow + x * C);
                if (!p.streamline) {
                    for (int i = 1; i <= back; ++i) acc.add(sbase, sstride, W, H, p0.x - i * d.x, p0.y - i * d.y);
                    for (int i = 1; i <= fwd; ++i) acc.add(sbase, sstride, W, H, p0.x + i * d.x, p0.y + i * d.y);
                } else {
                    // The two halves of the streamline (behind and ahead of p) are independent
                    // chains; stepping them in one loop overlaps their latencies.
                    glm::vec2 qb = p0, qf = p0, pb = -d, pf = d;
                    auto step = [&](glm::vec2& q, glm::vec2& prev, float sign, bool first) {
                        glm::vec2 dq = prev;
                        if (!first) {
                            // The unit direction of the pixel the walk is in (the field is smooth:
                            // its nearest sample is as good as an interpolated one, and cheaper).
                            int ix = std::min(std::max(static_cast<int>(q.x), 0), W - 1);
                            int iy = std::min(std::max(static_cast<int>(q.y), 0), H - 1);
                            const float* v = dbase + iy * dstride + 2 * static_cast<std::size_t>(ix);
                            if (v[0] != 0.0f || v[1] != 0.0f) {
                                dq = glm::vec2(sign * v[0], sign * v[1]);
                                // Keep walking the same way along the streamline when the field flips.
                                if (dq.x * prev.x + dq.y * prev.y < 0.0f) dq = -dq;
                            }
                        }
                        prev = dq;
                        q += dq;
                        acc.add(sbase, sstride, W, H, q.x, q.y);
                    };
                    int longest = std::max(back, fwd);
                    for (int i = 1; i <= longest; ++i) {
                        if (i <= back) step(qb, pb, -1.0f, i == 1);
                        if (i <= fwd) step(qf, pf, 1.0f, i == 1);
                    }
                }
                acc.store(drow + x * C, 1.0f / float(n + 1));
            }
        }
    });
}

}  // namespace

void integrateField(ConstImageView src, ConstImageView field, const FieldBlurParams& p, ImageView dst,
                    PixelRect region) {
    PixelRect r = clip(region, src.width(), src.height());
    if (r.empty()) return;
    switch (src.channels()) {
        case 1: integrateT<1>(src, field, p, dst, r); break;
        case 2: integrateT<2>(src, field, p, dst, r); break;
        case 3: integrateT<3>(src, field, p, dst, r); break;
        default: integrateT<4>(src, field, p, dst, r); break;
    }
}

float maxFieldLength(ConstImageView field, PixelRect region) {
    PixelRect r = clip(region, field.width(), field.height());
    float best = 0;
    for (int y = r.y0; y < r.y1; ++y) {
        const float* f = field.row<float>(y);
        for (int x = r.x0; x < r.x1; ++x) best = std::max(best, f[2 * x] * f[2 * x] + f[2 * x + 1] * f[2 * x + 1]);
    }
    return std::sqrt(best);
}

Expected<std::vector<Polyline>> fieldStreamlines(int width, int height, std::span<const FieldAnnotation> annotations,
                                                PixelRect region, float spacingPx) {
    constexpr float kScale = 4.0f;
    const int w = std::max(8, static_cast<int>(width / kScale)), h = std::max(8, static_cast<int>(height / kScale));
    std::vector<FieldAnnotation> small;
    for (const FieldAnnotation& a : annotations) {
        FieldAnnotation q = a;
        q.from /= kScale;
        q.to /= kScale;
        q.widthPx = std::max(1.0f, a.widthPx / kScale);
        for (glm::vec2& b : q.brush) b /= kScale;
        q.brushWidthPx = std::max(1.0f, a.brushWidthPx / kScale);
        small.push_back(std::move(q));
    }
    if (small.empty()) return std::vector<Polyline>{};
    SilentProgress quiet;
    auto field = diffuseMotionField(w, h, small, {}, quiet);
    if (!field) return field.error();
    auto direction = [&](glm::vec2 q) -> std::optional<glm::vec2> {
        const int x = std::clamp(static_cast<int>(q.x), 0, w - 1), y = std::clamp(static_cast<int>(q.y), 0, h - 1);
        const glm::vec2 m(field->at<float>(x, y, 0), field->at<float>(x, y, 1));
        const float l = glm::length(m);
        if (l < 0.25f / kScale) return std::nullopt;  // no motion there
        return m / l;
    };
    if (region.empty()) region = {0, 0, width, height};
    std::vector<Polyline> out;
    const float step = spacingPx / kScale;
    for (float y = region.y0 / kScale + step / 2; y < region.y1 / kScale; y += step)
        for (float x = region.x0 / kScale + step / 2; x < region.x1 / kScale; x += step) {
            // Half a line each way from the seed.
            Polyline back, ahead;
            for (int sign : {-1, 1}) {
                Polyline& half = sign < 0 ? back : ahead;
                glm::vec2 q(x, y);
                for (int i = 0; i < 5; ++i) {
                    auto d = direction(q);
                    if (!d || q.x < 0 || q.y < 0 || q.x >= w || q.y >= h) break;
                    q += *d * (0.8f * static_cast<float>(sign));
                    half.push_back(q * kScale);
                }
            }
            Polyline line(back.rbegin(), back.rend());
            line.push_back(glm::vec2(x, y) * kScale);
            line.insert(line.end(), ahead.begin(), ahead.end());
            if (line.size() >= 3) out.push_back(std::move(line));
        }
    return out;
}

}  // namespace tl::motionblur
