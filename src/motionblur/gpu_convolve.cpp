#include "motionblur/gpu_convolve.h"

#include <cstdint>
#include <vector>

#include "gpu/gl.h"

namespace tl::motionblur {

namespace {

struct Tap {  // std430 `struct Tap { int dx; int dy; float w; int pad; }`
    std::int32_t dx, dy;
    float w;
    std::int32_t pad;
};

}  // namespace

Expected<ConvolvePass> ConvolvePass::create() {
    auto p = gpu::ComputeProgram::load("motionblur/convolve.comp");
    if (!p) return p.error();
    ConvolvePass pass;
    pass.m_program = std::move(*p);
    return pass;
}

Status ConvolvePass::run(ConstImageView src, const Kernel& k, ImageView dst) {
    if (src.channels() != 4 || dst.channels() != 4 || src.type() != PixelType::Float || dst.type() != PixelType::Float ||
        src.width() != dst.width() || src.height() != dst.height())
        return Error::internal("motionblur::convolveGpu needs two Float RGBA images of the same size");
    std::vector<Tap> taps;
    for (int ky = 0; ky < k.height; ++ky)
        for (int kx = 0; kx < k.width; ++kx) {
            float w = k.taps[static_cast<std::size_t>(ky) * k.width + kx];
            if (w != 0.0f) taps.push_back({kx - k.originX, ky - k.originY, w, 0});
        }
    if (taps.empty()) taps.push_back({0, 0, 0.0f, 0});
    const int W = src.width(), H = src.height();
    if (!m_src || m_src.width() != W || m_src.height() != H) {
        auto s = gpu::Texture::create2D(W, H, gpu::TextureFormat::RGBA32F);
        if (!s) return s.error();
        auto o = gpu::Texture::create2D(W, H, gpu::TextureFormat::RGBA32F);
        if (!o) return o.error();
        m_src = std::move(*s);
        m_out = std::move(*o);
    }
    if (Status s = m_src.upload(src); !s) return s;
    std::size_t bytes = taps.size() * sizeof(Tap);
    if (m_taps.size() < bytes) {
        auto b = gpu::Buffer::create(std::max<std::size_t>(bytes, 256 * sizeof(Tap)));
        if (!b) return b.error();
        m_taps = std::move(*b);
    }
    m_taps.upload(std::span<const Tap>(taps));
    m_program.set("u_count", static_cast<int>(taps.size()));
    m_taps.bindBase(gpu::BufferTarget::ShaderStorage, 0);
    m_src.bindTexture(0);
    m_out.bindImage(0, gpu::Access::Write);
    m_program.dispatchCovering(W, H);
    gpu::memoryBarrier(gpu::Barrier::ImageAccess | gpu::Barrier::TextureFetch | gpu::Barrier::TextureUpdate);
    if (Status s = gpu::checkGl("the motion blur convolution"); !s) return s;
    return m_out.download(dst);
}

Status convolveGpu(gpu::Context& context, ConstImageView src, const Kernel& k, ImageView dst) {
    ConvolvePass* pass = context.cached<ConvolvePass>();
    if (!pass) {
        auto made = ConvolvePass::create();
        if (!made) return made.error();
        pass = &context.cache(std::move(*made));
    }
    return pass->run(src, k, dst);
}

}  // namespace tl::motionblur
