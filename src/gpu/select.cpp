#include "gpu/select.h"

#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

namespace tl::gpu {

namespace {

struct Shared {
    std::mutex mutex;
    std::unique_ptr<Context> osmesa, automatic;
    std::optional<Error> osmesaError, automaticError;
    bool announced = false;
};

// Never destroyed at exit: Mesa's LLVM state is set up by the first shader compile, after this,
// so its static destructors run first and an OSMesa context torn down later crashes. The process
// frees everything as it ends; releaseAcquired() frees earlier.
Shared& shared() {
    static Shared* s = new Shared;
    return *s;
}

}  // namespace

Expected<GpuChoice> parseGpuChoice(std::string_view text) {
    if (text == "auto") return GpuChoice::Auto;
    if (text == "osmesa") return GpuChoice::OSMesa;
    if (text == "none") return GpuChoice::None;
    return Error::usage("--gpu takes auto, osmesa or none, not \"" + std::string(text) + "\".");
}

const char* gpuChoiceName(GpuChoice choice) {
    switch (choice) {
        case GpuChoice::Auto: return "auto";
        case GpuChoice::OSMesa: return "osmesa";
        case GpuChoice::None: return "none";
    }
    return "?";
}

Expected<std::unique_ptr<Context>> createContext(GpuChoice choice) {
    switch (choice) {
        case GpuChoice::None: return std::unique_ptr<Context>();
        case GpuChoice::OSMesa: return createOSMesaContext();
        case GpuChoice::Auto: {
            auto glfw = createGlfwContext();
            if (!glfw) return glfw.error();
            if ((*glfw)->isSoftware())
                return Error::internal("the only OpenGL is the software rasterizer " + (*glfw)->renderer() +
                                       ", slower than the CPU path");
            return glfw;
        }
    }
    return std::unique_ptr<Context>();
}

Expected<Context*> acquire(GpuChoice choice, bool announce) {
    if (choice == GpuChoice::None) return static_cast<Context*>(nullptr);
    Shared& s = shared();
    std::lock_guard lock(s.mutex);
    std::unique_ptr<Context>& slot = choice == GpuChoice::OSMesa ? s.osmesa : s.automatic;
    std::optional<Error>& failure = choice == GpuChoice::OSMesa ? s.osmesaError : s.automaticError;
    if (!slot && !failure) {
        auto made = createContext(choice);
        if (made) slot = std::move(*made);
        else failure = made.error();
    }
    if (slot) {
        if (!slot->makeCurrent())
            return Error::internal(slot->name() + " could not make its OpenGL context current.");
        return slot.get();
    }
    if (choice == GpuChoice::OSMesa) return *failure;
    if (announce && !s.announced) {
        s.announced = true;
        std::fprintf(stderr, "timelight: no OpenGL %d.%d context (%s); rendering on the CPU.\n",
                     kRequiredGl.major, kRequiredGl.minor, failure->message.c_str());
    }
    return static_cast<Context*>(nullptr);
}

void releaseAcquired() {
    Shared& s = shared();
    std::lock_guard lock(s.mutex);
    s.osmesa.reset();
    s.automatic.reset();
    s.osmesaError.reset();
    s.automaticError.reset();
}

}  // namespace tl::gpu
