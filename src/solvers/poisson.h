#pragma once
// Guided Poisson reconstruction of a masked region (dissertation 2.2.x, light painting: the
// region behind the light source is filled from the trimmed-mean image T as the guide, with the
// pixels around the mask as boundary constraints; chapter 5 uses the same solver for infill).
//
// Pérez et al. 2003 (ε = 0) and the modified Poisson problem of Tanaka et al. 2012 (ε > 0),
// which the text uses because it bleeds less colour into the region:
//
//     f = argmin ∫_Ω |∇f − ∇g|² + ε (f − g)²,   f = image on ∂Ω,
//
// g the guide. Discretized on the pixel grid (unit spacing, 5-point stencil) and written for
// the correction d = f − g, it is the screened membrane equation
//
//     (n_p + ε) d_p − Σ_{q ∈ N(p)} d_q = 0 in Ω,   d = image − guide outside Ω,
//
// so the fill is the guide plus a smooth correction that matches the image on the boundary:
// with ε = 0 the boundary mismatch spreads over the whole region (Pérez), with ε > 0 it decays
// away from the boundary over about 1/√ε pixels, and the region keeps the guide's own colour
// (Tanaka). ε is per pixel² (unit grid spacing). Default ε = 1e-3 (decay length ≈ 32 px): the
// text gives no value; it is small against the Laplacian's weights, and a light-source hole
// is some tens of pixels across. Units of the values: whatever image and guide hold (linear
// light in timelight), the same for both.
//
// Solved on the mask's bounding box plus a one-pixel border only (cost proportional to the
// region): the text's coarse-to-fine diffusion pass as the start (solvers/multigrid.h), then
// multigrid V-cycles until the relative residual is below `tolerance`. CPU only: on these
// machines a region solve is a few milliseconds (docs/solvers.md), less than a GPU round trip.
#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl::solvers {

struct PoissonParams {
    float epsilon = 1e-3f;    // Tanaka's ε (per px²); 0 is Pérez's Poisson problem
    double tolerance = 1e-6;  // relative residual of every channel
    int maxCycles = 50;
};

template <class V, FieldsOf<PoissonParams> Self>
void visitFields(V& v, Self& p) {
    v.field("epsilon", p.epsilon, Range{0.0f, 1.0f}, "Pull towards the guide's values (0: Poisson, Pérez 2003)");
    v.field("tolerance", p.tolerance, Range{1e-9, 1.0}, "Relative residual to reach");
    v.field("max_cycles", p.maxCycles, Range{1, 1000}, "Most multigrid cycles");
}

struct PoissonStats {
    int cycles = 0;
    double relativeResidual = 0.0;
    int regionWidth = 0, regionHeight = 0;  // the box solved
};

/// image and guide: same size and channel count (1–4), any sample type; mask: 1 channel, the
/// region to fill where > 0.5 (integers normalized to 0…1). Returns a Float copy of image whose
/// masked pixels are reconstructed; an empty mask returns the copy unchanged. A mask that covers
/// the whole image has no boundary: the guide is returned. Errors: mismatched shapes,
/// cancellation.
Expected<Image> poissonFill(ConstImageView image, ConstImageView mask, ConstImageView guide,
                            const PoissonParams& params, Progress& progress, PoissonStats* stats = nullptr);

}  // namespace tl::solvers
