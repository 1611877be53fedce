#include "motionblur/kernels.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "core/parallel.h"

namespace tl::motionblur {

float Kernel::at(int dx, int dy) const {
    int c = dx + originX, r = dy + originY;
    if (c < 0 || r < 0 || c >= width || r >= height) return 0.0f;
    return taps[static_cast<std::size_t>(r) * width + c];
}

float Kernel::sum() const {
    double s = 0;
    for (float t : taps) s += t;
    return static_cast<float>(s);
}

float Kernel::reach() const {
    float r = 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (taps[static_cast<std::size_t>(y) * width + x] != 0.0f)
                r = std::max(r, std::hypot(float(x - originX), float(y - originY)));
    return r;
}

bool Kernel::isDirac() const {
    int nonzero = 0;
    for (float t : taps) nonzero += t != 0.0f;
    return nonzero == 1 && at(0, 0) != 0.0f;
}

glm::vec2 Kernel::centroid() const {
    double sx = 0, sy = 0, s = 0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double t = taps[static_cast<std::size_t>(y) * width + x];
            sx += t * (x - originX);
            sy += t * (y - originY);
            s += t;
        }
    return s > 0 ? glm::vec2(float(sx / s), float(sy / s)) : glm::vec2(0.0f);
}

namespace {

Kernel trimmedNormalized(Kernel k) {
    int x0 = k.width, x1 = -1, y0 = k.height, y1 = -1;
    for (int y = 0; y < k.height; ++y)
        for (int x = 0; x < k.width; ++x)
            if (k.taps[static_cast<std::size_t>(y) * k.width + x] > 0.0f) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    if (x1 < 0) return Kernel{};
    Kernel t;
    t.width = x1 - x0 + 1;
    t.height = y1 - y0 + 1;
    t.originX = k.originX - x0;
    t.originY = k.originY - y0;
    t.taps.assign(static_cast<std::size_t>(t.width) * t.height, 0.0f);
    double sum = 0;
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x) sum += k.taps[static_cast<std::size_t>(y + y0) * k.width + x + x0];
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x)
            t.taps[static_cast<std::size_t>(y) * t.width + x] =
                static_cast<float>(k.taps[static_cast<std::size_t>(y + y0) * k.width + x + x0] / sum);
    return t;
}

}  // namespace

Kernel psfFromPath(std::span<const glm::vec2> path, const PsfParams& p) {
    if (path.empty()) return Kernel{};
    for (glm::vec2 q : path)
        if (!std::isfinite(q.x) || !std::isfinite(q.y)) return Kernel{};
    float length = polylineLength(path);
    Polyline core;
    if (length <= 1.0f) core = {pointAtLength(path, 0.5f * length)};
    else core = subPolyline(path, 0.5f, length - 0.5f);

    glm::vec2 lo = core[0], hi = core[0];
    for (glm::vec2 q : core) {
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    float margin = 1.0f + p.growPx;
    int x0 = static_cast<int>(std::floor(lo.x - margin)), x1 = static_cast<int>(std::ceil(hi.x + margin));
    int y0 = static_cast<int>(std::floor(lo.y - margin)), y1 = static_cast<int>(std::ceil(hi.y + margin));
    Kernel k;
    k.width = x1 - x0 + 1;
    k.height = y1 - y0 + 1;
    k.originX = -x0;
    k.originY = -y0;
    k.taps.assign(static_cast<std::size_t>(k.width) * k.height, 0.0f);
    // fspecial's end rule for a straight segment: a pixel at least half the segment's length
    // from its middle is measured to the nearer end point (its `rad >= half` branch), which
    // differs from the distance to the segment only off the line near the ends (45°, L = 3).
    const bool straight = core.size() == 2;
    const glm::vec2 mid = straight ? 0.5f * (core[0] + core[1]) : glm::vec2(0.0f);
    const float half = straight ? 0.5f * glm::length(core[1] - core[0]) : 0.0f;
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const glm::vec2 q{float(x), float(y)};
            float d = straight && glm::length(q - mid) >= half - 1e-4f
                          ? std::min(glm::length(q - core[0]), glm::length(q - core[1]))
                          : distanceToPolyline(q, core);
            k.taps[static_cast<std::size_t>(y - y0) * k.width + (x - x0)] = std::clamp(1.0f - d, 0.0f, 1.0f);
        }
    return trimmedNormalized(std::move(k));
}

Kernel psfFromSegment(glm::vec2 a, glm::vec2 b, const PsfParams& p) {
    glm::vec2 seg[2] = {a, b};
    return psfFromPath(seg, p);
}

Polyline anchorTrajectory(std::span<const glm::vec2> rel, Anchor anchor) {
    Polyline out(rel.begin(), rel.end());
    if (out.empty()) return out;
    glm::vec2 origin = out.front();
    if (anchor == Anchor::Middle) origin = pointAtLength(rel, 0.5f * polylineLength(rel));
    else if (anchor == Anchor::End) origin = out.back();
    for (glm::vec2& q : out) q -= origin;
    return out;
}

Kernel shifted(const Kernel& k, int dx, int dy) {
    Kernel s = k;
    s.originX -= dx;
    s.originY -= dy;
    return s;
}

namespace {

PixelRect clipRegion(PixelRect r, int w, int h) {
    if (r.empty() && r.x0 == 0 && r.y0 == 0 && r.x1 == 0 && r.y1 == 0) return {0, 0, w, h};
    return {std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, w), std::min(r.y1, h)};
}

struct Tap {
    int col;  // padded-row offset in pixels
    float w;
};

}  // namespace

void convolve(ConstImageView src, const Kernel& k, ImageView dst, PixelRect region) {
    const int W = src.width(), H = src.height(), C = src.channels();
    PixelRect r = clipRegion(region, W, H);
    if (r.empty()) return;
    const int rw = r.width(), rh = r.height();
    const int dxMax = k.width - 1 - k.originX;
    const int dyMax = k.height - 1 - k.originY;
    // Edge-replicated source covering every pixel the region reads: columns
    // [r.x0 − dxMax, r.x1 − 1 − dxMin], rows [r.y0 − dyMax, r.y1 − 1 − dyMin].
    const int padX0 = r.x0 - dxMax, padY0 = r.y0 - dyMax;
    const int padW = rw + k.width - 1, padH = rh + k.height - 1;
    const std::size_t padRow = static_cast<std::size_t>(padW) * C;
    std::vector<float> pad(padRow * padH);
    parallelFor(padH, [&](int b, int e) {
        for (int py = b; py < e; ++py) {
            const float* s = src.row<float>(std::clamp(padY0 + py, 0, H - 1));
            float* d = pad.data() + padRow * py;
            for (int px = 0; px < padW; ++px) {
                int sx = std::clamp(padX0 + px, 0, W - 1);
                for (int c = 0; c < C; ++c) d[px * C + c] = s[sx * C + c];
            }
        }
    });
    // Non-zero taps per kernel row; a tap at displacement dx reads padded column x − dx + dxMax.
    std::vector<std::vector<Tap>> rows(k.height);
    for (int ky = 0; ky < k.height; ++ky)
        for (int kx = 0; kx < k.width; ++kx) {
            float w = k.taps[static_cast<std::size_t>(ky) * k.width + kx];
            if (w != 0.0f) rows[ky].push_back({dxMax - (kx - k.originX), w});
        }
    const int n = rw * C;
    parallelFor(rh, [&](int b, int e) {
        for (int y = b; y < e; ++y) {
            float* __restrict out = dst.row<float>(r.y0 + y) + static_cast<std::size_t>(r.x0) * C;
            std::fill(out, out + n, 0.0f);
            for (int ky = 0; ky < k.height; ++ky) {
                if (rows[ky].empty()) continue;
                int dy = ky - k.originY;
                const float* srow = pad.data() + padRow * static_cast<std::size_t>(y - dy + dyMax);
                for (const Tap& t : rows[ky]) {
                    const float* __restrict s = srow + static_cast<std::size_t>(t.col) * C;
                    const float w = t.w;
                    for (int i = 0; i < n; ++i) out[i] += w * s[i];
                }
            }
        }
    });
}

void convolveDirect(ConstImageView src, const Kernel& k, ImageView dst, PixelRect region) {
    const int W = src.width(), H = src.height(), C = src.channels();
    PixelRect r = clipRegion(region, W, H);
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int c = 0; c < C; ++c) {
                double acc = 0;
                for (int ky = 0; ky < k.height; ++ky)
                    for (int kx = 0; kx < k.width; ++kx) {
                        int sx = std::clamp(x - (kx - k.originX), 0, W - 1);
                        int sy = std::clamp(y - (ky - k.originY), 0, H - 1);
                        acc += double(k.taps[static_cast<std::size_t>(ky) * k.width + kx]) *
                               src.row<float>(sy)[sx * C + c];
                    }
                dst.row<float>(y)[x * C + c] = static_cast<float>(acc);
            }
}

}  // namespace tl::motionblur
