#include "core/geometry/raster.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>

namespace tl {

namespace {

constexpr int kSubScanlines = 16;

bool allFinite(std::span<const glm::vec2> p) {
    return std::all_of(p.begin(), p.end(),
                       [](glm::vec2 q) { return std::isfinite(q.x) && std::isfinite(q.y); });
}

// Clamp a float pixel coordinate into [lo, hi] before converting, so huge values cannot overflow.
int clampToInt(double v, int lo, int hi) {
    if (!(v > lo)) return lo;
    if (v > hi) return hi;
    return static_cast<int>(v);
}

PixelRect boundsOf(std::span<const glm::vec2> p, float margin, int width, int height) {
    float minX = std::numeric_limits<float>::infinity(), minY = minX;
    float maxX = -minX, maxY = -minX;
    for (glm::vec2 q : p) {
        minX = std::min(minX, q.x);
        minY = std::min(minY, q.y);
        maxX = std::max(maxX, q.x);
        maxY = std::max(maxY, q.y);
    }
    PixelRect r;
    r.x0 = clampToInt(std::floor(double(minX) - margin), 0, width);
    r.y0 = clampToInt(std::floor(double(minY) - margin), 0, height);
    r.x1 = clampToInt(std::ceil(double(maxX) + margin) + 1.0, 0, width);
    r.y1 = clampToInt(std::ceil(double(maxY) + margin) + 1.0, 0, height);
    return r;
}

// dst = max(dst, v) for one sample of type T, v in [0, 1] · value.
template <class T>
void storeMax(T& dst, float v) {
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        auto q = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
        dst = std::max(dst, q);
    } else if constexpr (std::is_same_v<T, std::uint16_t>) {
        auto q = static_cast<std::uint16_t>(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f);
        dst = std::max(dst, q);
    } else if constexpr (std::is_same_v<T, half>) {
        if (v > static_cast<float>(dst)) dst = half(v);
    } else {
        dst = std::max(dst, v);
    }
}

template <class Fn>
void dispatchType(PixelType t, Fn&& fn) {
    switch (t) {
        case PixelType::U8: fn(std::uint8_t{}); break;
        case PixelType::U16: fn(std::uint16_t{}); break;
        case PixelType::Half: fn(half{}); break;
        case PixelType::Float: fn(float{}); break;
    }
}

// The interval of x where the horizontal line y = yc meets the capsule of radius reach around
// segment a–b; false when it does not. The capsule is convex, so the hull of its pieces' row
// intervals (two discs and the rectangle between them) is the row interval itself.
bool capsuleRow(glm::vec2 a, glm::vec2 b, float reach, float yc, float& lo, float& hi) {
    lo = std::numeric_limits<float>::infinity();
    hi = -lo;
    auto disc = [&](glm::vec2 c) {
        float dy = yc - c.y;
        float h = reach * reach - dy * dy;
        if (h < 0.0f) return;
        float dx = std::sqrt(h);
        lo = std::min(lo, c.x - dx);
        hi = std::max(hi, c.x + dx);
    };
    disc(a);
    disc(b);
    glm::vec2 d = b - a;
    float len = glm::length(d);
    if (len > 0.0f) {
        glm::vec2 u = d / len;
        glm::vec2 n(-u.y, u.x);
        float rlo = -std::numeric_limits<float>::infinity(), rhi = -rlo;
        // lo' <= (x − a.x)·c + k <= hi'  for (c, k) along n and along u.
        auto constrain = [&](float c, float k, float cmin, float cmax) {
            if (std::abs(c) < 1e-9f) {
                if (k < cmin || k > cmax) rlo = 1.0f, rhi = 0.0f;  // infeasible
                return;
            }
            float x0 = a.x + (cmin - k) / c, x1 = a.x + (cmax - k) / c;
            if (x0 > x1) std::swap(x0, x1);
            rlo = std::max(rlo, x0);
            rhi = std::min(rhi, x1);
        };
        constrain(n.x, (yc - a.y) * n.y, -reach, reach);
        constrain(u.x, (yc - a.y) * u.y, 0.0f, len);
        if (rlo <= rhi) {
            lo = std::min(lo, rlo);
            hi = std::max(hi, rhi);
        }
    }
    return lo <= hi;
}

template <class T>
void strokeTyped(ImageView dst, std::span<const glm::vec2> p, float widthPx, float value) {
    const float r = 0.5f * widthPx;
    const float reach = r + 0.5f;
    const float peak = std::min(2.0f * r, 1.0f);
    const int W = dst.width(), H = dst.height();
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
        glm::vec2 a = p[k], b = p[k + 1];
        glm::vec2 seg[2] = {a, b};
        PixelRect box = boundsOf(seg, reach, W, H);
        if (box.empty()) continue;
        glm::vec2 d = b - a;
        float dd = glm::dot(d, d);
        for (int j = box.y0; j < box.y1; ++j) {
            float yc = j + 0.5f;
            float lo, hi;
            if (!capsuleRow(a, b, reach, yc, lo, hi)) continue;
            int i0 = clampToInt(std::ceil(double(lo) - 0.5) - 1.0, box.x0, box.x1);
            int i1 = clampToInt(std::floor(double(hi) - 0.5) + 2.0, box.x0, box.x1);
            T* row = dst.row<T>(j);
            for (int i = i0; i < i1; ++i) {
                glm::vec2 q(i + 0.5f, yc);
                float t = dd > 0.0f ? std::clamp(glm::dot(q - a, d) / dd, 0.0f, 1.0f) : 0.0f;
                float dist = glm::length(q - (a + d * t));
                float cov = std::min(peak, r + 0.5f - dist);
                if (cov > 0.0f) storeMax(row[i], value * std::min(cov, 1.0f));
            }
        }
    }
}

struct Edge {
    float x0, y0, x1, y1;  // y0 < y1
    float dxdy;
    int dir;  // +1 when the polygon goes down (y increasing) along this edge
};

template <class T>
void lassoTyped(ImageView dst, std::span<const glm::vec2> poly, FillRule rule, float value) {
    PixelRect box = boundsOf(poly, 0.0f, dst.width(), dst.height());
    if (box.empty()) return;
    std::vector<Edge> edges;
    edges.reserve(poly.size());
    for (std::size_t k = 0; k < poly.size(); ++k) {
        glm::vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
        if (a.y == b.y) continue;  // horizontal edges cross no scanline
        int dir = b.y > a.y ? 1 : -1;
        if (dir < 0) std::swap(a, b);
        edges.push_back({a.x, a.y, b.x, b.y, (b.x - a.x) / (b.y - a.y), dir});
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& e, const Edge& f) { return e.y0 < f.y0; });

    const int bw = box.width();
    const float left = static_cast<float>(box.x0), right = static_cast<float>(box.x1);
    std::vector<float> acc(static_cast<std::size_t>(bw) + 1);
    std::vector<float> cover(static_cast<std::size_t>(bw) + 2);
    std::vector<const Edge*> active;
    std::vector<std::pair<float, int>> crossings;
    std::size_t next = 0;
    constexpr float w = 1.0f / kSubScanlines;

    // Adds w × overlap of [xa, xb) (pixel coordinates, inside [left, right]) to each pixel.
    auto addSpan = [&](float xa, float xb) {
        xa = std::clamp(xa, left, right);
        xb = std::clamp(xb, left, right);
        if (!(xb > xa)) return;
        int ia = std::min(static_cast<int>(xa) - box.x0, bw - 1);
        int ib = std::min(static_cast<int>(xb) - box.x0, bw);
        float fa = xa - box.x0, fb = xb - box.x0;
        if (ia == ib) {
            acc[ia] += (fb - fa) * w;
            return;
        }
        acc[ia] += (ia + 1 - fa) * w;
        cover[ia + 1] += w;
        cover[ib] -= w;
        acc[ib] += (fb - ib) * w;  // acc has one spare slot for ib == bw
    };

    for (int j = box.y0; j < box.y1; ++j) {
        std::fill(acc.begin(), acc.end(), 0.0f);
        std::fill(cover.begin(), cover.end(), 0.0f);
        bool any = false;
        for (int s = 0; s < kSubScanlines; ++s) {
            float ys = j + (s + 0.5f) * w;
            while (next < edges.size() && edges[next].y0 <= ys) active.push_back(&edges[next++]);
            // Half-open [y0, y1): a vertex shared by two edges is crossed once.
            std::erase_if(active, [&](const Edge* e) { return e->y1 <= ys; });
            crossings.clear();
            for (const Edge* e : active)
                if (e->y0 <= ys) crossings.emplace_back(e->x0 + (ys - e->y0) * e->dxdy, e->dir);
            if (crossings.size() < 2) continue;
            std::sort(crossings.begin(), crossings.end());
            int winding = 0;
            for (std::size_t c = 0; c + 1 < crossings.size(); ++c) {
                winding += crossings[c].second;
                bool inside = rule == FillRule::EvenOdd ? ((c + 1) % 2 == 1) : winding != 0;
                if (inside) {
                    addSpan(crossings[c].first, crossings[c + 1].first);
                    any = true;
                }
            }
        }
        if (!any) continue;
        T* row = dst.row<T>(j);
        float run = 0.0f;
        for (int i = 0; i < bw; ++i) {
            run += cover[i];
            float cov = std::clamp(acc[i] + run, 0.0f, 1.0f);
            if (cov > 0.0f) storeMax(row[box.x0 + i], value * cov);
        }
    }
}

}  // namespace

PixelRect strokeBounds(std::span<const glm::vec2> points, float widthPx, int width, int height) {
    if (points.size() < 2 || !(widthPx > 0.0f) || !allFinite(points)) return {};
    return boundsOf(points, 0.5f * widthPx + 0.5f, width, height);
}

PixelRect lassoBounds(std::span<const glm::vec2> polygon, int width, int height) {
    if (polygon.size() < 3 || !allFinite(polygon)) return {};
    return boundsOf(polygon, 0.0f, width, height);
}

void drawStroke(ImageView dst, std::span<const glm::vec2> points, float widthPx, float value) {
    if (dst.empty() || dst.channels() != 1 || points.size() < 2 || !(widthPx > 0.0f) ||
        !std::isfinite(widthPx) || !allFinite(points))
        return;
    dispatchType(dst.type(), [&](auto tag) { strokeTyped<decltype(tag)>(dst, points, widthPx, value); });
}

void fillLasso(ImageView dst, std::span<const glm::vec2> polygon, FillRule rule, float value) {
    if (dst.empty() || dst.channels() != 1 || polygon.size() < 3 || !allFinite(polygon)) return;
    dispatchType(dst.type(), [&](auto tag) { lassoTyped<decltype(tag)>(dst, polygon, rule, value); });
}

Image strokeMask(int width, int height, std::span<const glm::vec2> points, float widthPx, PixelType type) {
    Image m(width, height, 1, type);
    drawStroke(m.view(), points, widthPx);
    return m;
}

Image lassoMask(int width, int height, std::span<const glm::vec2> polygon, FillRule rule, PixelType type) {
    Image m(width, height, 1, type);
    fillLasso(m.view(), polygon, rule);
    return m;
}

double polygonArea(std::span<const glm::vec2> p) {
    if (p.size() < 3) return 0.0;
    double twice = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        glm::vec2 a = p[k], b = p[(k + 1) % p.size()];
        twice += double(a.x) * b.y - double(b.x) * a.y;
    }
    return std::abs(twice) * 0.5;
}

}  // namespace tl
