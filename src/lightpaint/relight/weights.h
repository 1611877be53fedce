#pragma once
// Relighting weights (dissertation 2.3.2): the lighting image of a virtual point light at p is
// approximated by L_n = Σ_i w_i L_i with w_i ≥ 0, Σ w_i = 1, and exactly L_k when p = p_k.
//
// Delaunay (the default): a Delaunay triangulation of the captured positions {p_i} (OpenCV's
// Subdiv2D); inside the convex hull the weights are p's barycentric coordinates in its triangle
// (three images, continuous everywhere). Outside the hull — where the capture never went — the
// text is silent; timelight projects p onto the nearest point of the hull's boundary and uses
// the two edge vertices' linear weights there (the nearest captured lighting, continuous with
// the inside). Fewer than three distinct or only collinear positions have no triangle: Shepard
// weights are used instead.
//
// Shepard (the alternative): w_i ∝ 1 / (|p − p_i| + ε) over every image (ε in px; larger ε is
// more diffuse, the text's Fig. 2.5); it touches every image, so painting with it is slower.
//
// Lookup images (the text's "GPU Acceleration"): for every pixel centre, the indices of the
// triangle's three images and their weights (an outside pixel: its hull edge's two, the third
// weight 0), so a point light's lookup is one fetch. weightsAt() uses the index image to find
// the triangle of a sub-pixel position and computes its exact barycentric coordinates (a
// neighbouring pixel's triangle when the position lies across an edge inside its pixel).
#include <array>
#include <vector>

#include <glm/vec2.hpp>

#include "core/image/image.h"

namespace tl::lightpaint {

struct Weight {
    int light;  // index into the positions given to build()
    float w;
};
using Weights = std::vector<Weight>;

enum class Interpolation { Delaunay, Shepard };

class Interpolator2D {
public:
    Interpolator2D() = default;
    /// positions: the captured p_i (px); width × height: the frame (the lookup images' size).
    static Interpolator2D build(std::vector<glm::vec2> positions, int width, int height,
                                Interpolation method = Interpolation::Delaunay, float shepardEpsilon = 1.0f);

    /// The weights of a light at p (appended to out after clearing it): ≥ 0, sum 1.
    void weightsAt(glm::vec2 p, Weights& out) const;
    /// The per-pixel lookup (Delaunay only): 3-channel Float images of light indices and weights.
    const Image& indexImage() const { return m_index; }
    const Image& weightImage() const { return m_weight; }
    /// Triangles as index triples (Delaunay), for display and tests.
    const std::vector<std::array<int, 3>>& triangles() const { return m_tris; }
    bool usesDelaunay() const { return m_method == Interpolation::Delaunay && !m_tris.empty(); }
    std::size_t size() const { return m_pts.size(); }
    bool empty() const { return m_pts.empty(); }

private:
    bool barycentric(int tri, glm::vec2 p, float out[3]) const;
    void hullWeights(glm::vec2 p, Weights& out) const;
    void shepard(glm::vec2 p, Weights& out) const;

    Interpolation m_method = Interpolation::Delaunay;
    float m_eps = 1.0f;
    int m_width = 0, m_height = 0;
    std::vector<glm::vec2> m_pts;
    std::vector<std::array<int, 3>> m_tris;
    std::vector<int> m_hull;  // indices, in order
    Image m_triId;            // 1 channel Float: triangle index, or −1 outside the hull
    Image m_index, m_weight;
};

/// The smooth ramp χ of person-aware weights: 0 for u ≤ 0, 1 for u ≥ 1, smoothstep between.
inline float ramp01(float u) {
    u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
    return u * u * (3.0f - 2.0f * u);
}

}  // namespace tl::lightpaint
