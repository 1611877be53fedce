#pragma once
// The GPU twin of solvers::diffuse (solvers/diffusion.h): the dissertation's coarse-to-fine pass
// (section 4.3.4, Fig. 4.6) as compute dispatches, all levels resident on the GPU, RGBA float
// textures (1–3 channel inputs carry zeros in the rest). twin: shaders/solvers/diffusion.comp.
// With `converged`, the V-cycles that follow run on the CPU (mg::vcycles) on the read-back
// field: their red-black sweeps are not ported. Agrees with the CPU within 1e-5 of the value
// range (tests/solvers/gpu): the steps are the same, GLSL's division is not IEEE-exact.
//
// All calls need the context that made the objects current.
#include <vector>

#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "gpu/context.h"
#include "gpu/objects.h"
#include "gpu/program.h"
#include "solvers/diffusion.h"

namespace tl::solvers::gpu {

class DiffusionPass {
public:
    /// Compiles the six stages of shaders/solvers/diffusion.comp.
    static Expected<DiffusionPass> create();

    /// diffuse() on the GPU: same inputs, same errors, a Float image of the constraints' shape.
    Expected<Image> run(ConstImageView mask, ConstImageView constraints, const DiffusionParams& params,
                        Progress& progress, DiffusionStats* stats = nullptr);

private:
    struct Level {
        int w = 0, h = 0;
        tl::gpu::Texture flag, infl, a, b;
    };
    Status prepare(int w, int h);

    tl::gpu::ComputeProgram m_downFirst, m_down, m_jacobiCoarse, m_upCoarse, m_upFine, m_jacobiFine;
    // Scratch kept between calls of one size: the levels, level 0's mask, values and two fields.
    std::vector<Level> m_levels;
    tl::gpu::Texture m_mask, m_values, m_u, m_scratch;
};

/// diffuse() on a context, with the pass and its textures cached in the context.
Expected<Image> diffuse(tl::gpu::Context& context, ConstImageView mask, ConstImageView constraints,
                        const DiffusionParams& params, Progress& progress, DiffusionStats* stats = nullptr);

}  // namespace tl::solvers::gpu
