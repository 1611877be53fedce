#include "temporal/gpu_temporal_sum.h"

#include <cstring>

namespace tl::temporal {

namespace {
Status ensureBuffer(gpu::Buffer& b, std::size_t bytes) {
    bytes = std::max<std::size_t>(bytes, 16);
    if (b && b.size() >= bytes) return {};
    auto nb = gpu::Buffer::create(bytes);
    if (!nb) return nb.error();
    b = std::move(*nb);
    return {};
}
}  // namespace

Expected<GpuTemporalSum> GpuTemporalSum::create() {
    GpuTemporalSum g;
    auto prog = gpu::ComputeProgram::load("temporal/temporal_sum.comp");
    if (!prog) return prog.error();
    g.m_program = std::move(*prog);
    return g;
}

Status GpuTemporalSum::run(const ShutterSet& set, const CoefficientMap& coef, std::span<const ConstImageView> frames,
                           int firstFrame, ImageView out, const TemporalSumParams& p) {
    const int W = set.window(), N = set.count();
    const int w = out.width(), h = out.height();
    if (static_cast<int>(frames.size()) != W || W == 0)
        return Error::internal("GpuTemporalSum: " + std::to_string(frames.size()) + " frames for a window of " + std::to_string(W) + ".");
    const bool full = coef.width == w && coef.height == h;
    const bool agg = !full && coef.width == (w + 1) / 2 && coef.height == (h + 1) / 2;
    if ((!full && !agg) || coef.count != N) return Error::internal("GpuTemporalSum: the coefficient map does not fit.");
    if (!m_ring || m_ring.width() != w || m_ring.height() != h || m_ring.layers() != W) {
        auto r = gpu::FrameStack::create(w, h, W, PixelType::Half);
        if (!r) return r.error();
        m_ring = std::move(*r);
        m_held.assign(static_cast<std::size_t>(W), -1);
    }
    if (!m_out || m_out.width() != w || m_out.height() != h) {
        auto t = gpu::Texture::create2D(w, h, gpu::TextureFormat::RGBA32F);
        if (!t) return t.error();
        m_out = std::move(*t);
    }
    m_uploads = 0;
    std::vector<int> layers(static_cast<std::size_t>(W));
    for (int k = 0; k < W; ++k) {
        const int f = firstFrame + k, layer = f % W;
        layers[static_cast<std::size_t>(k)] = layer;
        if (m_held[static_cast<std::size_t>(layer)] != f) {
            if (Status s = m_ring.upload(layer, frames[static_cast<std::size_t>(k)]); !s) return s;
            m_held[static_cast<std::size_t>(layer)] = f;
            ++m_uploads;
        }
    }
    std::vector<float> knots, weights, info;
    for (int i = 0; i < N; ++i) {
        const auto& a = set.accumulation(i);
        knots.insert(knots.end(), a.knots.begin(), a.knots.end());
        const auto& s = set.shutter(i);
        weights.insert(weights.end(), s.weights.begin(), s.weights.end());
        info.push_back(static_cast<float>(a.exposure));
        info.push_back(inverseAccumulation(a.knots, 0.f, 0, static_cast<int>(a.knots.size())).u);
        info.push_back(inverseAccumulation(a.knots, 1.f, 0, static_cast<int>(a.knots.size())).u);
    }
    for (auto [buf, bytes] : {std::pair{&m_knots, knots.size() * 4}, {&m_weights, weights.size() * 4}, {&m_info, info.size() * 4},
                              {&m_coef, coef.values.size() * 4}, {&m_layers, layers.size() * 4}})
        if (Status s = ensureBuffer(*buf, bytes); !s) return s;
    m_knots.upload(std::span<const float>(knots));
    m_weights.upload(std::span<const float>(weights));
    m_info.upload(std::span<const float>(info));
    m_coef.upload(std::span<const float>(coef.values));
    m_layers.upload(std::span<const int>(layers));
    m_knots.bindBase(gpu::BufferTarget::ShaderStorage, 0);
    m_weights.bindBase(gpu::BufferTarget::ShaderStorage, 1);
    m_info.bindBase(gpu::BufferTarget::ShaderStorage, 2);
    m_coef.bindBase(gpu::BufferTarget::ShaderStorage, 3);
    m_layers.bindBase(gpu::BufferTarget::ShaderStorage, 4);
    m_ring.texture().bindTexture(0);
    m_out.bindImage(0, gpu::Access::Write);
    m_program.set("u_n", N);
    m_program.set("u_w", W);
    m_program.set("u_iterations", p.interpolation.iterations);
    m_program.set("u_shrink", p.method == InterpolationMethod::Naive ? 0 : 1);
    m_program.set("u_normalize", p.normalize ? 1 : 0);
    m_program.set("u_coefSize", coef.width, coef.height);
    m_program.set("u_aggregate", agg ? 1 : 0);
    m_program.dispatchCovering(w, h);
    gpu::memoryBarrier(gpu::Barrier::TextureUpdate);
    return m_out.download(out);
}

}  // namespace tl::temporal
