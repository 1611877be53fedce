#pragma once
// An OpenGL 4.3+ context that timelight's compute passes run in, whatever made it: the studio's
// QOpenGLContext (app/), a GLFW hidden window (a desktop with a real GPU) or OSMesa (headless:
// tests, CI, servers). GL functions come through the glad 2 loader, filled by the provider's own
// getProcAddress each time a different context is made current (Debian's glbinding and libepoxy
// resolve through GLX/EGL only and give dead pointers under OSMesa).
//
// Every context installs a KHR_debug callback, in every build type, that collects GL errors in
// its DebugLog; passes check it at their boundary and tests turn what it holds into failures.
//
// GL is used from one thread at a time: the thread that made the context current. This header
// includes no GL header, so Qt's can sit beside it.
#include <map>
#include <memory>
#include <string>
#include <typeindex>

#include "core/error.h"
#include "gpu/debug.h"

namespace tl::gpu {

using ProcAddress = void (*)();

struct GlVersion {
    int major = 0;
    int minor = 0;
    bool atLeast(int maj, int min) const { return major > maj || (major == maj && minor >= min); }
};

/// What compute needs: glDispatchCompute, SSBOs, image load/store, KHR_debug.
inline constexpr GlVersion kRequiredGl{4, 3};

/// A provider (e.g. app/'s QOpenGLContext one) derives from Context, implements getProcAddress,
/// doMakeCurrent and doDoneCurrent, calls initialize() once its native context is current, and
/// calls releaseResources() first thing in its destructor, with the context current.
class Context {
public:
    virtual ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    /// Make the context current on the calling thread and point the GL loader at it.
    bool makeCurrent();
    void doneCurrent();
    /// The context current on this thread (through makeCurrent), or null.
    static Context* current();

    /// The provider's own function lookup (needs the context current for some providers).
    virtual ProcAddress getProcAddress(const char* name) const = 0;

    /// The provider: "OSMesa", "GLFW", "Qt".
    const std::string& name() const { return m_name; }
    /// GL_RENDERER, GL_VENDOR and GL_VERSION as the driver reports them.
    const std::string& renderer() const { return m_renderer; }
    const std::string& vendor() const { return m_vendor; }
    const std::string& versionString() const { return m_versionString; }
    GlVersion version() const { return m_version; }
    /// True for a software rasterizer (llvmpipe, softpipe, swrast, lavapipe).
    bool isSoftware() const { return m_software; }
    /// "OSMesa: llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5"
    std::string describe() const;

    DebugLog& debugLog() { return m_debug; }

    /// Objects that live as long as the context (compiled passes, scratch textures), one per
    /// type: cached<T>() is null until cache(T) stored one. Freed with the context current.
    template <class T>
    T* cached() {
        auto it = m_cache.find(std::type_index(typeid(T)));
        return it == m_cache.end() ? nullptr : static_cast<Holder<T>*>(it->second.get())->value.get();
    }
    template <class T>
    T& cache(T value) {
        auto h = std::make_unique<Holder<T>>();
        h->value = std::make_unique<T>(std::move(value));
        T& ref = *h->value;
        m_cache[std::type_index(typeid(T))] = std::move(h);
        return ref;
    }

protected:
    explicit Context(std::string providerName);
    virtual bool doMakeCurrent() = 0;
    virtual void doDoneCurrent() = 0;
    /// For providers, once their native context is current: loads the GL functions, reads the
    /// version and renderer, installs the debug callback. Fails below OpenGL 4.3.
    Status initialize();
    /// For providers' destructors, with the context current, before the native context dies.
    void releaseResources();

private:
    struct HolderBase {
        virtual ~HolderBase() = default;
    };
    template <class T>
    struct Holder : HolderBase {
        std::unique_ptr<T> value;
    };

    std::string m_name, m_renderer, m_vendor, m_versionString;
    GlVersion m_version;
    bool m_software = false;
    DebugLog m_debug;
    std::map<std::type_index, std::unique_ptr<HolderBase>> m_cache;
};

/// A headless OSMesa context (OpenGL 4.5 core, else 4.3) with a tiny offscreen buffer; made
/// current on the calling thread. On these machines its renderer is llvmpipe. Destroy it before
/// main returns, not from a static destructor: Mesa's own exit-time teardown may have run.
Expected<std::unique_ptr<Context>> createOSMesaContext();

/// A GLFW hidden window's OpenGL 4.3+ core context; made current on the calling thread. Fails
/// cleanly, with GLFW's reason, without a display. Call from the main thread (GLFW's rule).
Expected<std::unique_ptr<Context>> createGlfwContext();

}  // namespace tl::gpu
