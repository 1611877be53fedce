#pragma once
// 3D light sculpting (dissertation 2.3.3 "Depth Capture"): one depth layer per capture video;
// the 3D position of each captured light is (x, y, d) with the depth d from its relative size,
//     d = s_ref / s      (a light twice as far appears half as large),
// s_ref the median light size of layer 0 (so layer 0 sits near d = 1 and farther layers have
// d > 1). The positions form a 3D Delaunay triangulation (CGAL Delaunay_triangulation_3);
// a light at (x, y, d) takes the barycentric weights of its tetrahedron. Depth is scaled by
// depthScalePx (px per unit of d) so that distances in the triangulation are comparable in x,
// y and depth. Outside the tetrahedral hull (or with a degenerate triangulation: all lights in
// one plane) the fallback is the 2D Delaunay weights of the layer whose depth is nearest d.
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "lightpaint/relight/weights.h"

namespace tl::lightpaint {

class Sculpt3D {
public:
    /// positions (x, y, d); layer per position; width × height the frame.
    Sculpt3D(const std::vector<glm::vec3>& positions, const std::vector<int>& layers, int width, int height,
             float depthScalePx);
    ~Sculpt3D();
    /// Weights (indices into positions) of a light at (x, y, d): ≥ 0, sum 1.
    void weightsAt(glm::vec3 p, Weights& out) const;
    /// True when (x, y, d) lies in a finite tetrahedron.
    bool inside(glm::vec3 p) const;
    std::vector<float> layerDepths() const { return m_layerDepth; }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::vector<float> m_layerDepth;
    std::vector<Interpolator2D> m_layer2d;
    std::vector<std::vector<int>> m_layerIds;
};

/// d = sRef / s per light, sRef the median size of layer 0.
std::vector<float> depthsFromSizes(const std::vector<float>& sizes, const std::vector<int>& layers);

}  // namespace tl::lightpaint
