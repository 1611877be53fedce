#include "lightpaint/relight/sculpt.h"

#include <algorithm>
#include <cmath>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

namespace tl::lightpaint {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;
}  // namespace

struct Sculpt3D::Impl {
    Delaunay dt;
    float scale = 1.0f;
};

std::vector<float> depthsFromSizes(const std::vector<float>& sizes, const std::vector<int>& layers) {
    std::vector<float> l0;
    for (std::size_t i = 0; i < sizes.size(); ++i)
        if (layers[i] == 0 && sizes[i] > 0) l0.push_back(sizes[i]);
    float ref = 1.0f;
    if (!l0.empty()) {
        std::nth_element(l0.begin(), l0.begin() + l0.size() / 2, l0.end());
        ref = l0[l0.size() / 2];
    }
    std::vector<float> d(sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i) d[i] = sizes[i] > 0 ? ref / sizes[i] : 1.0f;
    return d;
}

Sculpt3D::Sculpt3D(const std::vector<glm::vec3>& pos, const std::vector<int>& layers, int width, int height,
                   float depthScalePx)
    : m_impl(std::make_unique<Impl>()) {
    m_impl->scale = depthScalePx;
    std::vector<std::pair<Point, int>> pts;
    for (int i = 0; i < static_cast<int>(pos.size()); ++i)
        pts.emplace_back(Point(pos[i].x, pos[i].y, pos[i].z * depthScalePx), i);
    m_impl->dt.insert(pts.begin(), pts.end());
    int nLayers = 0;
    for (int l : layers) nLayers = std::max(nLayers, l + 1);
    m_layerDepth.assign(nLayers, 0.0f);
    m_layerIds.assign(nLayers, {});
    std::vector<std::vector<glm::vec2>> p2(nLayers);
    for (int i = 0; i < static_cast<int>(pos.size()); ++i) {
        m_layerDepth[layers[i]] += pos[i].z;
        m_layerIds[layers[i]].push_back(i);
        p2[layers[i]].push_back({pos[i].x, pos[i].y});
    }
    for (int l = 0; l < nLayers; ++l) {
        if (!m_layerIds[l].empty()) m_layerDepth[l] /= static_cast<float>(m_layerIds[l].size());
        m_layer2d.push_back(Interpolator2D::build(p2[l], width, height));
    }
}

Sculpt3D::~Sculpt3D() = default;

bool Sculpt3D::inside(glm::vec3 p) const {
    if (m_impl->dt.dimension() < 3) return false;
    const Point q(p.x, p.y, p.z * m_impl->scale);
    Delaunay::Locate_type lt;
    int li, lj;
    auto c = m_impl->dt.locate(q, lt, li, lj);
    return lt != Delaunay::OUTSIDE_CONVEX_HULL && lt != Delaunay::OUTSIDE_AFFINE_HULL && !m_impl->dt.is_infinite(c);
}

void Sculpt3D::weightsAt(glm::vec3 p, Weights& out) const {
    out.clear();
    const Delaunay& dt = m_impl->dt;
    if (dt.dimension() == 3) {
        const Point q(p.x, p.y, p.z * m_impl->scale);
        Delaunay::Locate_type lt;
        int li, lj;
        auto c = dt.locate(q, lt, li, lj);
        if (lt != Delaunay::OUTSIDE_CONVEX_HULL && lt != Delaunay::OUTSIDE_AFFINE_HULL && !dt.is_infinite(c)) {
            // Barycentric coordinates from signed volumes.
            Point v[4];
            for (int k = 0; k < 4; ++k) v[k] = c->vertex(k)->point();
            const double total = CGAL::to_double(CGAL::volume(v[0], v[1], v[2], v[3]));
            double w[4], s = 0;
            for (int k = 0; k < 4; ++k) {
                Point t[4] = {v[0], v[1], v[2], v[3]};
                t[k] = q;
                w[k] = std::max(0.0, CGAL::to_double(CGAL::volume(t[0], t[1], t[2], t[3])) / total);
                s += w[k];
            }
            if (s > 0 && std::abs(total) > 1e-12) {
                for (int k = 0; k < 4; ++k)
                    if (w[k] > 0) out.push_back({c->vertex(k)->info(), static_cast<float>(w[k] / s)});
                return;
            }
        }
    }
    // Fallback: the nearest layer's 2D weights.
    int best = 0;
    for (int l = 1; l < static_cast<int>(m_layerDepth.size()); ++l)
        if (std::abs(m_layerDepth[l] - p.z) < std::abs(m_layerDepth[best] - p.z)) best = l;
    Weights w2;
    m_layer2d[best].weightsAt({p.x, p.y}, w2);
    for (const Weight& w : w2) out.push_back({m_layerIds[best][w.light], w.w});
}

}  // namespace tl::lightpaint
