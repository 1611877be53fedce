#pragma once
// Diffusion of sparse constraints into a smooth field (dissertation section 4.3.4, "Efficient
// Shutter Diffusion"; also the anchor-offset map of chapter 5 and the smooth fields of 3.3.3):
// given a constraint mask and constraint values, find M with
//
//     ΔM = 0 on the free pixels,   M = value on the constraints,
//
// with a zero-flux image border, discretized by the 5-point Laplacian on the pixel grid:
// (n_p) M_p − Σ_{q ∈ N(p)} M_q = 0 for every free pixel p (N(p) its 4-neighbours inside the
// image, n_p = |N(p)|). Values are unitless (whatever the channels hold: shutter coefficients,
// offsets in pixels, linear RGB); the output has the constraint image's channel count, 1–4 per
// call (more channels: one call per group of four).
//
// The method is the text's: the constraints are carried down to 2 × 2 as directional influence
// blocks (Fig. 4.6: per 2 × 2 block and per edge, the two rows facing the edge each contribute
// their near constraint with weight 1, else their far one with weight 0.5; a block without
// constraints emits nothing; enclosed interior influences vanish), the smallest level is solved,
// and each finer level is upsampled by replication, recombined with its constraints and relaxed
// with Jacobi iterations (6 on levels up to 64 × 64, 2 above), in float (the text asks ≥ 16 bits).
// Constraints are reproduced exactly. That pass is an approximation (about 1–2 % of the value
// range on the paper's test pattern, see docs/solvers.md); `converged` continues with residual-
// correction multigrid V-cycles until the relative residual is below `tolerance`.
//
// A free region that touches no constraint is not determined by the equation; the pass fills it
// with what its coarse levels carried (0 when the image has no constraint at all).
//
// twin: shaders/solvers/diffusion.comp (solvers/gpu/diffusion.h), the coarse-to-fine pass.
#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"

#include <cstdint>
#include <vector>

namespace tl::solvers {

struct DiffusionParams {
    int jacobiSmall = 6;     // Jacobi iterations per level up to smallLevelSize² (text: 6)
    int jacobiLarge = 2;     // ... on larger levels (text: 2)
    int smallLevelSize = 64; // text: 64 × 64
    bool converged = false;  // after the text's pass, V-cycles until the tolerance is met
    double tolerance = 1e-6; // relative residual ‖r‖ / ‖r(0)‖ of every channel, for `converged`
    int maxCycles = 50;      // V-cycles at most, for `converged`
};

template <class V, FieldsOf<DiffusionParams> Self>
void visitFields(V& v, Self& p) {
    v.field("jacobi_small", p.jacobiSmall, Range{0, 1000}, "Jacobi iterations on small levels");
    v.field("jacobi_large", p.jacobiLarge, Range{0, 1000}, "Jacobi iterations on large levels");
    v.field("small_level_size", p.smallLevelSize, Range{2, 65536}, "Largest side of a small level (px)");
    v.field("converged", p.converged, "Iterate the diffusion until it has converged");
    v.field("tolerance", p.tolerance, Range{1e-9, 1.0}, "Relative residual to reach when converged");
    v.field("max_cycles", p.maxCycles, Range{1, 1000}, "Most multigrid cycles when converged");
}

/// What a solve did, for tests and benchmarks.
struct DiffusionStats {
    int cycles = 0;                 // V-cycles run (0 without `converged`)
    double relativeResidual = 0.0;  // worst channel, at the end (computed only when asked for)
};

/// mask: 1 channel, any sample type; a pixel is a constraint where its value (integers
/// normalized to 0…1) is > 0.5 — a zero-valued constraint is a constraint. constraints: 1–4
/// channels of any type, same size; read only where the mask is set (there it must be finite).
/// Returns a Float image of the constraints' size and channel count. Errors: mismatched shapes,
/// a non-finite constraint value, cancellation.
Expected<Image> diffuse(ConstImageView mask, ConstImageView constraints, const DiffusionParams& params,
                        Progress& progress, DiffusionStats* stats = nullptr);

/// The mask as the solvers use it: w × h bytes, 1 where mask > 0.5.
std::vector<std::uint8_t> constraintMap(ConstImageView mask);

/// The validated start of a solve, shared by the CPU and GPU paths: the constraints as Float
/// (the output's storage) and the constraint map. The errors are diffuse()'s.
struct DiffusionInput {
    Image values;
    std::vector<std::uint8_t> fixed;
};
Expected<DiffusionInput> prepareDiffusion(ConstImageView mask, ConstImageView constraints);

/// After the coarse-to-fine pass (CPU or GPU) has filled `values`: the V-cycles when
/// params.converged, and the stats when asked for. Cancelled → Error::cancelled().
Status finishDiffusion(ImageView values, const std::vector<std::uint8_t>& fixed, const DiffusionParams& params,
                       Progress& progress, DiffusionStats* stats);

}  // namespace tl::solvers
