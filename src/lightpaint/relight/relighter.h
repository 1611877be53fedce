#pragma once
// From a point light to coefficients of the lighting images (dissertation 2.3.2), so that every
// painting stays a weighted sum  P(x, y) = Σ_i a_i(x) · L_i(x, y)  (accumulate.h).
//
// Plain weights: one interpolator over every captured position (weights.h); a light at p with
// emission E (RGB, relative to the capture light) adds E·w_i to a_i in every column.
//
// Person-aware weights: the images whose person stands on the left (valid right of their light)
// and those whose person stands on the right get separate interpolators, with weights w^l, w^r;
// each image is valid only on its side through the ramp χ in x,
//     χ^l_i(x) = ramp((x − x_i) / r),   χ^r_i(x) = ramp((x_i − x) / r),   ramp = smoothstep,
// r = rampPx, and the text's L_n = (L^l_n + L^r_n) / (W^l + W^r) with W = Σ w_i χ_i(x) becomes
// per column x
//     a_i(x) += E · w_i χ_i(x) / max(D(x), δ) + E · max(0, 1 − D(x)/δ) · w̄_i,   D = W^l + W^r,
// where w̄ = (w^l + w^r)/2 (or the one set that exists) are the plain weights of the fallback at
// columns no image covers (D < δ = 0.05: a gap between the two passes' lights); the coefficients
// of a column sum to E whatever D is. Because χ depends on x alone, a stroke's samples aggregate
// into one coefficient per column per image, and painting stays a weighted sum.
//
// 3D sculpting (several depth layers, one video each): positions (x, y, depth) in a CGAL 3D
// Delaunay triangulation (sculpt.h); a light with a depth uses its tetrahedron's barycentric
// weights (plain, as the layers have no common person side).
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>

#include "core/document/fields.h"
#include "lightpaint/capture/bundle.h"
#include "lightpaint/relight/sculpt.h"
#include "lightpaint/relight/weights.h"

namespace tl::lightpaint {

struct RelightParams {
    Interpolation method = Interpolation::Delaunay;
    float shepardEpsilon = 1.0f;  // px
    bool personAware = true;
    float rampPx = 32.0f;         // width of χ's ramp

    bool operator==(const RelightParams&) const = default;
};

template <class V, FieldsOf<RelightParams> Self>
void visitFields(V& v, Self& p) {
    v.choice("method", p.method, {{"delaunay", Interpolation::Delaunay}, {"shepard", Interpolation::Shepard}},
             "Interpolation of the captured lights");
    v.field("shepard_epsilon", p.shepardEpsilon, Range{0.0f, 10000.0f}, "Shepard's ε (px)");
    v.field("person_aware", p.personAware, "Use each image only on the side away from the person");
    v.field("ramp_px", p.rampPx, Range{1.0f, 10000.0f}, "Width of the person-aware ramp χ (px)");
}

/// Coefficients a_i(x): for each touched lighting image, width × RGB floats.
class Coefficients {
public:
    explicit Coefficients(int width = 0) : m_width(width) {}
    int width() const { return m_width; }
    /// The row of image i (created as zeros).
    float* column(int light);
    const std::unordered_map<int, std::vector<float>>& terms() const { return m_terms; }
    void add(const Coefficients& o, float scale = 1.0f);
    void clear() { m_terms.clear(); }
    bool empty() const { return m_terms.empty(); }

private:
    int m_width;
    std::unordered_map<int, std::vector<float>> m_terms;
};

class Relighter {
public:
    static Expected<std::shared_ptr<Relighter>> create(std::shared_ptr<const CaptureBundle> bundle,
                                                       const RelightParams& params);
    const CaptureBundle& bundle() const { return *m_bundle; }
    int width() const { return m_bundle->width(); }
    int height() const { return m_bundle->height(); }
    bool sculpting() const { return m_sculpt != nullptr; }
    /// The depth of layer 0 (what a light without a depth gets).
    float defaultDepth() const { return m_defaultDepth; }
    const Sculpt3D* sculpt() const { return m_sculpt.get(); }

    /// Add a point light at p (depth used when sculpting) with emission E to `out`.
    void addLight(glm::vec2 p, float depth, glm::vec3 E, Coefficients& out) const;

    /// The per-column weights of a light at p (emission 1), for tests: light → width values.
    std::unordered_map<int, std::vector<float>> columnWeights(glm::vec2 p, float depth = 0.0f) const;

private:
    std::shared_ptr<const CaptureBundle> m_bundle;
    RelightParams m_p;
    Interpolator2D m_all, m_left, m_right;  // m_left: person on the left
    std::vector<int> m_allIds, m_leftIds, m_rightIds;  // interpolator index → bundle light
    std::unique_ptr<Sculpt3D> m_sculpt;
    float m_defaultDepth = 1.0f;
};

}  // namespace tl::lightpaint
