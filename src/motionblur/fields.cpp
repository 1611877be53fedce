#include "motionblur/fields.h"

#include <algorithm>
#include <cmath>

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
inline void addBilinear(ConstImageView src, float x, float y, float* acc) {
    const int W = src.width(), H = src.height();
    float fx = std::clamp(x - 0.5f, 0.0f, float(W - 1)), fy = std::clamp(y - 0.5f, 0.0f, float(H - 1));
    int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
    float ax = fx - x0, ay = fy - y0;
    const float* r0 = src.row<float>(y0);
    const float* r1 = src.row<float>(y1);
    float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    for (int c = 0; c < C; ++c)
        acc[c] += w00 * r0[x0 * C + c] + w10 * r0[x1 * C + c] + w01 * r1[x0 * C + c] + w11 * r1[x1 * C + c];
}

inline glm::vec2 fieldAt(ConstImageView f, float x, float y) {
    float v[2] = {0, 0};
    addBilinear<2>(f, x, y, v);
    return {v[0], v[1]};
}

template <int C>
void integrateT(ConstImageView src, ConstImageView field, const FieldBlurParams& p, ImageView dst, PixelRect r) {
    parallelFor(r.height(), [&](int b, int e) {
        for (int y = r.y0 + b; y < r.y0 + e; ++y) {
            const float* mrow = field.row<float>(y);
            const float* srow = src.row<float>(y);
            float* drow = dst.row<float>(y);
            for (int x = r.x0; x < r.x1; ++x) {
                glm::vec2 m(mrow[2 * x], mrow[2 * x + 1]);
                float l = std::hypot(m.x, m.y);
                if (!(l >= 1.0f)) {
                    for (int c = 0; c < C; ++c) drow[x * C + c] = srow[x * C + c];
                    continue;
                }
                int n = static_cast<int>(std::floor(l));
                glm::vec2 d = m / l;
                // Samples gather from p − t·m: `back` steps along −d (t > 0), `fwd` along +d.
                int back = p.anchor == Anchor::Start ? n : p.anchor == Anchor::End ? 0 : n - n / 2;
                int fwd = n - back;
                float acc[C] = {};
                glm::vec2 p0(x + 0.5f, y + 0.5f);
                addBilinear<C>(src, p0.x, p0.y, acc);
                if (!p.streamline) {
                    for (int i = 1; i <= back; ++i) addBilinear<C>(src, p0.x - i * d.x, p0.y - i * d.y, acc);
                    for (int i = 1; i <= fwd; ++i) addBilinear<C>(src, p0.x + i * d.x, p0.y + i * d.y, acc);
                } else {
                    for (int dir = -1; dir <= 1; dir += 2) {
                        int steps = dir < 0 ? back : fwd;
                        glm::vec2 q = p0, prev = d;
                        for (int i = 1; i <= steps; ++i) {
                            glm::vec2 fv = i == 1 ? m : fieldAt(field, q.x, q.y);
                            float fl = std::hypot(fv.x, fv.y);
                            glm::vec2 dq = fl > 1e-6f ? fv / fl : prev;
                            // Keep walking forward along the streamline when the field flips.
                            if (glm::dot(dq, prev) < 0.0f) dq = -dq;
                            prev = dq;
                            q += float(dir) * dq;
                            addBilinear<C>(src, q.x, q.y, acc);
                        }
                    }
                }
                float inv = 1.0f / float(n + 1);
                for (int c = 0; c < C; ++c) drow[x * C + c] = acc[c] * inv;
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
        for (int x = r.x0; x < r.x1; ++x) best = std::max(best, std::hypot(f[2 * x], f[2 * x + 1]));
    }
    return best;
}

}  // namespace tl::motionblur
