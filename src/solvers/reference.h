#pragma once
// A REFERENCE FOR TESTS AND BENCHMARKS, not for renders: the diffusion equation of
// solvers/diffusion.h (and its screened form, solvers/poisson.h) solved directly with Eigen's
// sparse Cholesky factorization (SimplicialLDLT, AMD ordering) on the 5-point Laplacian with
// Dirichlet constraints and a zero-flux image border:
//
//     (n_p + ε) u_p − Σ_{q ∈ N(p), q free} u_q = Σ_{q ∈ N(p), q constrained} value_q
//
// for every free pixel p. Exact up to double rounding; memory and time grow faster than the
// pixel count (a 1080p channel needs about 2 GB and tens of seconds), which is why the solvers
// use multigrid. A free region that touches no constraint makes the system singular (ε = 0):
// the factorization then fails and so does this call.
#include "core/error.h"
#include "core/image/image.h"

namespace tl::solvers {

/// mask and constraints as for diffuse(); returns a Float image of the constraints' shape.
Expected<Image> referenceDiffuse(ConstImageView mask, ConstImageView constraints, double epsilon = 0.0);

}  // namespace tl::solvers

namespace tl::solvers {

/// The diffusion test pattern of the dissertation's Fig. 4.7, scaled to width × height: a thick
/// zero-valued line (top left), a second thick line drawn as a closed loop around a filled lasso
/// of another value (the enclosed region), and a filled lasso a few pixels from the loop. Each
/// shape has its own value per channel (1–4 channels); the mask is 1 where a shape covers more
/// than half a pixel (later shapes win).
struct DiffusionProblem {
    Image mask;         // 1 channel, U8 (0 or 255)
    Image constraints;  // `channels` floats, 0 away from the shapes
};
DiffusionProblem paperTestPattern(int width, int height, int channels);

}  // namespace tl::solvers
