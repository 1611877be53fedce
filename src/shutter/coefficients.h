#pragma once
// Per-pixel shutter coefficients (dissertation 4.3.3 and 4.3.4): the annotations active at a
// time are rasterized into constraint maps and diffused with the solvers' multigrid, then
// normalized to c_i ≥ 0, Σ c_i = 1.
//
//  - Shutter i's scribbles and lassos are constraints c = e_i where they cover a pixel by at
//    least half (the larger coverage wins where two overlap).
//  - Each annotation reaches `radius` pixels beyond its own outline (default 15 % of the frame
//    diagonal, "infinite" for the text's pure diffusion). A pixel out of every annotation's reach
//    is a constraint of the default shutter (index 0), so far regions keep the default exactly.
//  - The diffusion spreads the one-hot constraints of shutters 1 … n − 1 (1–4 channels per solve,
//    more shutters in groups of four sharing the mask); the default's coefficient is 1 minus
//    their sum (the constraints sum to 1 and the equation is linear). The document's default
//    solve is converged (shutterDiffusionDefaults). With no active annotation the default applies
//    everywhere and nothing is solved.
// With aggregation the maps are made at half resolution (⌈w/2⌉ × ⌈h/2⌉, shapes scaled by ½), one
// coefficient vector per 2 × 2 block (Tables 4.1/4.2).
//
// CoefficientCache keeps the last map and the shapes it came from: static annotations diffuse
// once, keyframed ones whenever their evaluated shapes change (every frame while they move).
#include <vector>

#include "core/error.h"
#include "core/progress.h"
#include "shutter/document.h"
#include "solvers/diffusion.h"
#include "temporal/temporal_sum.h"

namespace tl::shutter {

/// Active annotation shapes per shutter: shapes[0] is the default (always empty), shapes[i] the
/// document's shutter i − 1.
using ShapeSet = std::vector<std::vector<AnnotationShape>>;

/// The shapes active at input frame t of a width × height clip.
ShapeSet activeShapes(const ShutterDocument& d, double t, int width, int height);

/// The constraint mask (1 where constrained, U8) and values (Float, one-hot) at the map's
/// resolution: for tests and the editor's overlay.
struct Constraints {
    Image mask;
    /// Shutters 1 … n − 1 (not the default), one Float image of up to 4 channels per group of
    /// four: values[g] channel k is shutter 1 + 4g + k. A constrained pixel with none of them 1
    /// is the default's.
    std::vector<Image> values;
    bool any = false;           // any annotation active
};
Constraints rasterizeConstraints(const ShapeSet& shapes, int width, int height, float shapeScale);

/// Coefficients for the shapes, at width × height (full) or half of it (aggregate).
Expected<temporal::CoefficientMap> computeCoefficients(const ShapeSet& shapes, int width, int height, bool aggregate,
                                                       const solvers::DiffusionParams& params, Progress& progress);

class CoefficientCache {
public:
    /// The map for these shapes; diffuses only when they differ from the last call's.
    Expected<const temporal::CoefficientMap*> get(const ShapeSet& shapes, int width, int height, bool aggregate,
                                                  const solvers::DiffusionParams& params, Progress& progress);
    int solves() const { return m_solves; }

private:
    ShapeSet m_shapes;
    int m_w = -1, m_h = -1;
    bool m_agg = false;
    solvers::DiffusionParams m_params;
    temporal::CoefficientMap m_map;
    int m_solves = 0;
};

}  // namespace tl::shutter
