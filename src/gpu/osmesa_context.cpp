// The OSMesa provider. glad's gl.h must come before GL/osmesa.h: it stands in for GL/gl.h, which
// osmesa.h would otherwise include and which glad refuses to follow.
#include "gpu/gl.h"

#include <GL/osmesa.h>

#include <vector>

#include "gpu/context.h"

namespace tl::gpu {

namespace {

// Compute passes never draw to the default framebuffer: a tiny colour buffer satisfies
// OSMesaMakeCurrent.
constexpr int kBufferSize = 16;

class OSMesaContextImpl final : public Context {
public:
    OSMesaContextImpl(OSMesaContext ctx) : Context("OSMesa"), m_ctx(ctx), m_buffer(kBufferSize * kBufferSize) {}
    ~OSMesaContextImpl() override {
        if (makeCurrent()) releaseResources();
        doneCurrent();
        OSMesaDestroyContext(m_ctx);
    }
    ProcAddress getProcAddress(const char* name) const override {
        return reinterpret_cast<ProcAddress>(OSMesaGetProcAddress(name));
    }
    Status init() {
        if (!doMakeCurrent())
            return Error::internal("OSMesa could not make its context current on an offscreen buffer");
        return initialize();
    }

protected:
    bool doMakeCurrent() override {
        return OSMesaMakeCurrent(m_ctx, m_buffer.data(), GL_UNSIGNED_BYTE, kBufferSize, kBufferSize);
    }
    void doDoneCurrent() override { OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }

private:
    OSMesaContext m_ctx;
    std::vector<std::uint32_t> m_buffer;
};

}  // namespace

Expected<std::unique_ptr<Context>> createOSMesaContext() {
    OSMesaContext ctx = nullptr;
    for (int minor : {5, 3}) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                               OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                               OSMESA_CONTEXT_MINOR_VERSION, minor, 0};
        ctx = OSMesaCreateContextAttribs(attribs, nullptr);
        if (ctx) break;
    }
    if (!ctx) return Error::internal("OSMesa could not create an OpenGL 4.3 core context");
    auto context = std::make_unique<OSMesaContextImpl>(ctx);
    if (Status s = context->init(); !s) return s.error();
    return std::unique_ptr<Context>(std::move(context));
}

}  // namespace tl::gpu
