#include "lightpaint/relight/weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <glm/geometric.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel.h"

namespace tl::lightpaint {

namespace {

/// Nearest point of segment a–b to p as the parameter t ∈ [0, 1], and the squared distance.
float projectT(glm::vec2 p, glm::vec2 a, glm::vec2 b, float& d2) {
    const glm::vec2 ab = b - a;
    const float l2 = glm::dot(ab, ab);
    float t = l2 > 0 ? glm::dot(p - a, ab) / l2 : 0.0f;
    t = std::clamp(t, 0.0f, 1.0f);
    const glm::vec2 q = a + ab * t - p;
    d2 = glm::dot(q, q);
    return t;
}

}  // namespace

Interpolator2D Interpolator2D::build(std::vector<glm::vec2> pts, int width, int height, Interpolation method,
                                     float eps) {
    Interpolator2D ip;
    ip.m_method = method;
    ip.m_eps = eps;
    ip.m_width = width;
    ip.m_height = height;
    ip.m_pts = std::move(pts);
    if (method != Interpolation::Delaunay || ip.m_pts.size() < 3) return ip;

    float x0 = 0, y0 = 0, x1 = static_cast<float>(width), y1 = static_cast<float>(height);
    for (glm::vec2 p : ip.m_pts) {
        x0 = std::min(x0, p.x); y0 = std::min(y0, p.y);
        x1 = std::max(x1, p.x); y1 = std::max(y1, p.y);
    }
    cv::Subdiv2D sub(cv::Rect(static_cast<int>(std::floor(x0)) - 2, static_cast<int>(std::floor(y0)) - 2,
                              static_cast<int>(std::ceil(x1 - x0)) + 5, static_cast<int>(std::ceil(y1 - y0)) + 5));
    std::map<std::pair<float, float>, int> byCoord;
    for (int i = 0; i < static_cast<int>(ip.m_pts.size()); ++i) {
        const glm::vec2 p = ip.m_pts[i];
        if (byCoord.emplace(std::make_pair(p.x, p.y), i).second) sub.insert(cv::Point2f(p.x, p.y));
    }
    std::vector<cv::Vec6f> tl;
    sub.getTriangleList(tl);
    for (const cv::Vec6f& t : tl) {
        std::array<int, 3> id{};
        bool ok = true;
        for (int k = 0; k < 3 && ok; ++k) {
            auto it = byCoord.find({t[2 * k], t[2 * k + 1]});
            ok = it != byCoord.end();
            if (ok) id[k] = it->second;
        }
        if (!ok) continue;
        const glm::vec2 a = ip.m_pts[id[0]], b = ip.m_pts[id[1]], c = ip.m_pts[id[2]];
        const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if (std::abs(area) < 1e-6f) continue;
        ip.m_tris.push_back(id);
    }
    if (ip.m_tris.empty()) return ip;  // collinear: Shepard

    std::vector<cv::Point2f> cvp;
    std::vector<int> ids;
    for (auto& [xy, i] : byCoord) { cvp.emplace_back(xy.first, xy.second); ids.push_back(i); }
    std::vector<int> hullIdx;
    cv::convexHull(cvp, hullIdx, false, false);
    for (int h : hullIdx) ip.m_hull.push_back(ids[h]);

    // Triangle id per pixel centre.
    ip.m_triId = Image(width, height, 1, PixelType::Float);
    for (int y = 0; y < height; ++y) std::fill_n(ip.m_triId.row<float>(y), width, -1.0f);
    for (int t = 0; t < static_cast<int>(ip.m_tris.size()); ++t) {
        const auto& id = ip.m_tris[t];
        const glm::vec2 a = ip.m_pts[id[0]], b = ip.m_pts[id[1]], c = ip.m_pts[id[2]];
        const int bx0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}) - 0.5f)));
        const int by0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}) - 0.5f)));
        const int bx1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
        const int by1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
        for (int y = by0; y <= by1; ++y)
            for (int x = bx0; x <= bx1; ++x) {
                float w[3];
                if (ip.barycentric(t, {x + 0.5f, y + 0.5f}, w) && std::min({w[0], w[1], w[2]}) >= -1e-6f)
                    ip.m_triId.row<float>(y)[x] = static_cast<float>(t);
            }
    }
    ip.m_index = Image(width, height, 3, PixelType::Float);
    ip.m_weight = Image(width, height, 3, PixelType::Float);
    parallelFor(height, [&](int ya, int yb) {
        Weights ws;
        for (int y = ya; y < yb; ++y)
            for (int x = 0; x < width; ++x) {
                ip.weightsAt({x + 0.5f, y + 0.5f}, ws);
                float* pi = ip.m_index.row<float>(y) + 3 * x;
                float* pw = ip.m_weight.row<float>(y) + 3 * x;
                for (int k = 0; k < 3; ++k) {
                    pi[k] = k < static_cast<int>(ws.size()) ? static_cast<float>(ws[k].light) : 0.0f;
                    pw[k] = k < static_cast<int>(ws.size()) ? ws[k].w : 0.0f;
                }
            }
    });
    return ip;
}

bool Interpolator2D::barycentric(int tri, glm::vec2 p, float w[3]) const {
    const auto& id = m_tris[tri];
    const glm::vec2 a = m_pts[id[0]], b = m_pts[id[1]], c = m_pts[id[2]];
    const double det = double(b.y - c.y) * (a.x - c.x) + double(c.x - b.x) * (a.y - c.y);
    if (std::abs(det) < 1e-12) return false;
    w[0] = static_cast<float>((double(b.y - c.y) * (p.x - c.x) + double(c.x - b.x) * (p.y - c.y)) / det);
    w[1] = static_cast<float>((double(c.y - a.y) * (p.x - c.x) + double(a.x - c.x) * (p.y - c.y)) / det);
    w[2] = 1.0f - w[0] - w[1];
    return true;
}

void Interpolator2D::hullWeights(glm::vec2 p, Weights& out) const {
    float best = std::numeric_limits<float>::max(), bestT = 0;
    int be = 0;
    const int n = static_cast<int>(m_hull.size());
    for (int e = 0; e < n; ++e) {
        float d2;
        const float t = projectT(p, m_pts[m_hull[e]], m_pts[m_hull[(e + 1) % n]], d2);
        if (d2 < best) { best = d2; bestT = t; be = e; }
    }
    const int a = m_hull[be], b = m_hull[(be + 1) % n];
    if (bestT <= 0.0f) out.push_back({a, 1.0f});
    else if (bestT >= 1.0f) out.push_back({b, 1.0f});
    else { out.push_back({a, 1.0f - bestT}); out.push_back({b, bestT}); }
}

void Interpolator2D::shepard(glm::vec2 p, Weights& out) const {
    double sum = 0;
    for (int i = 0; i < static_cast<int>(m_pts.size()); ++i) {
        const float d = glm::length(p - m_pts[i]);
        if (d == 0.0f && m_eps == 0.0f) { out.clear(); out.push_back({i, 1.0f}); return; }
        const float w = 1.0f / (d + m_eps);
        out.push_back({i, w});
        sum += w;
    }
    for (Weight& w : out) w.w = static_cast<float>(w.w / sum);
}

void Interpolator2D::weightsAt(glm::vec2 p, Weights& out) const {
    out.clear();
    if (m_pts.empty()) return;
    if (m_pts.size() == 1) { out.push_back({0, 1.0f}); return; }
    if (!usesDelaunay()) { shepard(p, out); return; }
    const int px = std::clamp(static_cast<int>(std::floor(p.x)), 0, m_width - 1);
    const int py = std::clamp(static_cast<int>(std::floor(p.y)), 0, m_height - 1);
    // The pixel's triangle, or the best of its neighbours' when p lies across an edge.
    int bestTri = -1;
    float bestMin = -std::numeric_limits<float>::max(), bw[3] = {0, 0, 0};
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            if ((dx || dy) && bestMin >= -1e-6f) break;
            const int x = std::clamp(px + dx, 0, m_width - 1), y = std::clamp(py + dy, 0, m_height - 1);
            const int t = static_cast<int>(m_triId.row<float>(y)[x]);
            if (t < 0) continue;
            float w[3];
            if (!barycentric(t, p, w)) continue;
            const float m = std::min({w[0], w[1], w[2]});
            if (m > bestMin) { bestMin = m; bestTri = t; std::copy(w, w + 3, bw); }
        }
    if (bestTri < 0 || bestMin < -1e-3f) {
        // Outside the hull (or not covered by a pixel's triangle): the nearest hull point.
        hullWeights(p, out);
        return;
    }
    float s = 0;
    for (float& w : bw) { w = std::max(0.0f, w); s += w; }
    for (int k = 0; k < 3; ++k)
        if (bw[k] > 0) out.push_back({m_tris[bestTri][k], bw[k] / s});
}

}  // namespace tl::lightpaint
