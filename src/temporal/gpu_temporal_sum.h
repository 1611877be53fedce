#pragma once
// The GPU twin of temporalSum (temporal_sum.h, exact method: per-pixel bisection as in the
// appendix's pseudo code; the LUT is a CPU acceleration). Input frames live in a texture-array
// ring buffer of Τ+1 layers: frame f sits in layer f mod (Τ+1), so consecutive output frames
// upload only the frames that entered the window. Shader: shaders/temporal/temporal_sum.comp.
// Agrees with the CPU's exact path within 1e-3 (tests/temporal).
#include <span>

#include "core/error.h"
#include "core/image/image.h"
#include "gpu/context.h"
#include "gpu/objects.h"
#include "gpu/program.h"
#include "gpu/weighted_sum.h"
#include "temporal/temporal_sum.h"

namespace tl::temporal {

class GpuTemporalSum {
public:
    static Expected<GpuTemporalSum> create();

    /// frames[k] is input frame firstFrame + k (k = 0…Τ); frames already in the ring are not
    /// uploaded again (the caller promises that a frame number always means the same pixels).
    /// out: Half or Float, the frames' size and channels.
    Status run(const ShutterSet& set, const CoefficientMap& coefficients, std::span<const ConstImageView> frames,
               int firstFrame, ImageView out, const TemporalSumParams& p);

    /// Frames uploaded by the last run (for tests of the ring).
    int uploads() const { return m_uploads; }

private:
    gpu::ComputeProgram m_program;
    gpu::FrameStack m_ring;
    std::vector<int> m_held;  // input frame in each layer (−1: none)
    gpu::Texture m_out;
    gpu::Buffer m_knots, m_weights, m_info, m_coef, m_layers;
    int m_uploads = 0;
};

}  // namespace tl::temporal
