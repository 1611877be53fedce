#pragma once
// The two multigrid schemes behind solvers/diffusion.h and solvers/poisson.h, on a float field
// of 1–4 interleaved channels with a map of fixed (Dirichlet) cells. Both solve, for every free
// cell p of a width × height grid with unit spacing,
//
//     (n_p + ε) u_p − Σ_{q ∈ N(p)} u_q = 0,
//
// N(p) the 4-neighbours inside the image and n_p = |N(p)| (a zero-flux, Neumann, image border),
// fixed cells keeping their value: ε = 0 is the membrane (Laplace) equation ΔM = 0 of the
// shutter diffusion, ε > 0 the screened one of the modified Poisson problem.
//
// - shutterDiffusionPass: the coarse-to-fine pass of the dissertation, section 4.3.4 ("Efficient
//   Shutter Diffusion", Fig. 4.6): the constraints are carried down to 2 × 2 as directional
//   influence blocks, the smallest level is solved, then each level is upsampled by replication
//   and relaxed with a few Jacobi iterations (6 up to 64 × 64, 2 above). ε is not used (the text
//   solves ΔM = 0). Cost: about six passes over the field.
// - vcycles: residual-correction multigrid V-cycles (red-black Gauss–Seidel smoothing, residual
//   restricted by summing 2 × 2 children, cell-centred bilinear prolongation, a coarse cell is
//   fixed when any of its children is) until the relative residual ‖r‖ / ‖r(u = 0)‖ of every
//   channel is below a tolerance.
//
// The field is modified in place: free cells are overwritten, fixed cells are only read.
#include <cstddef>
#include <cstdint>

#include "core/image/image.h"
#include "core/progress.h"

namespace tl::solvers::mg {

/// width × height cells of `channels` floats, rows `stride` floats apart; fixed is width × height
/// bytes, row-major without padding, nonzero where the cell is a constraint.
struct Field {
    float* data = nullptr;
    std::ptrdiff_t stride = 0;
    int width = 0, height = 0, channels = 0;
    const std::uint8_t* fixed = nullptr;
};

/// The field over a Float image (1–4 channels) and its constraint flags (one byte a pixel).
inline Field fieldOf(ImageView values, const std::uint8_t* fixed) {
    return Field{values.row<float>(0), std::ptrdiff_t(values.stride() / sizeof(float)), values.width(),
                 values.height(), values.channels(), fixed};
}

struct PassSettings {
    int jacobiSmall = 6;   // Jacobi iterations on levels up to smallSize × smallSize
    int jacobiLarge = 2;   // ... and on larger levels
    int smallSize = 64;
};

/// The dissertation's coarse-to-fine pass; false when progress asked to stop.
bool shutterDiffusionPass(const Field& f, const PassSettings& s, Progress& progress);

struct CycleSettings {
    float epsilon = 0.0f;     // screening ε of the equation above (per pixel², unit spacing)
    double tolerance = 1e-6;  // stop when every channel's relative residual is below this
    int maxCycles = 50;
    int preSmooth = 2, postSmooth = 2;  // red-black Gauss–Seidel sweeps around each coarse solve
};

struct CycleResult {
    int cycles = 0;                 // V-cycles run
    double relativeResidual = 0.0;  // the worst channel's, after the last cycle
    bool cancelled = false;
};

/// V-cycles from the field's current values (the initial guess).
CycleResult vcycles(const Field& f, const CycleSettings& s, Progress& progress);

/// Conjugate gradients preconditioned by one V-cycle (the hierarchy of vcycles(), smoothing on
/// the way up in the adjoint order), from the field's current values, until every channel's
/// relative residual is below the tolerance or after maxCycles iterations (CycleResult::cycles
/// counts them, with the V-cycles below; relativeResidual is the true one at the end). When the
/// recurrence's residual (which drifts below the true one in float) passes the tolerance, the true
/// residual is checked; still above it (CG's float updates stall near 1e-6), V-cycles finish, from
/// a field whose slow modes CG has removed. Each channel has its own step lengths. Where a thin constraint makes the V-cycle's
/// coarse grids walls of fixed cells (its coarse correction is then poor near them and the
/// V-cycles alone converge slowly), the Krylov iteration removes those few slow modes in a few steps.
CycleResult pcg(const Field& f, const CycleSettings& s, Progress& progress);

/// The worst channel's ‖r(u)‖ / ‖r(u with free cells 0)‖ (0 when the denominator is 0).
double relativeResidual(const Field& f, float epsilon);

/// Plain Jacobi on the finest level only, the baseline the multigrid pass is measured against
/// (bench/diffusion_bench): `sweeps` (rounded up to even) sweeps of u ← the mean of its four
/// neighbours at free pixels, ping-ponging between u and scratch (same spec, Float, 1–4
/// channels); constraints (fixed != 0, one byte a pixel) keep their values.
void plainJacobi(ImageView u, ImageView scratch, const std::uint8_t* fixed, int sweeps);

}  // namespace tl::solvers::mg
