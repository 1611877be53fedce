#pragma once
// The GPU twin of motionblur::convolve (kernels.h): the same taps, the same order, the same
// edge replication, on RGBA float images. twin: shaders/motionblur/convolve.comp. The CPU path
// is the reference (tests/motionblur/gpu_convolve_test.cpp); the render uses the CPU, which is
// faster than llvmpipe on the machines timelight is tested on (DESIGN.md "GPU").
#include "core/error.h"
#include "core/image/image.h"
#include "gpu/context.h"
#include "gpu/objects.h"
#include "gpu/program.h"
#include "motionblur/kernels.h"

namespace tl::motionblur {

class ConvolvePass {
public:
    static Expected<ConvolvePass> create();
    /// dst = K ∗ src; src and dst Float, 4 channels, the same size.
    Status run(ConstImageView src, const Kernel& k, ImageView dst);

private:
    gpu::ComputeProgram m_program;
    gpu::Texture m_src, m_out;
    gpu::Buffer m_taps;
};

/// One-shot form through the context's cached pass.
Status convolveGpu(gpu::Context& context, ConstImageView src, const Kernel& k, ImageView dst);

}  // namespace tl::motionblur
