#pragma once
// Which context a render uses, from the command line's `--gpu auto|osmesa|none` (DESIGN.md):
//   none    no context: the CPU path;
//   osmesa  the OSMesa context (headless; llvmpipe here), or an error;
//   auto    a GLFW context on a real GPU when one can be made, else no context: on these
//           machines the CPU path is about 10× faster than a software rasterizer.
// When `auto` finds no context the caller renders on the CPU and acquire() says so, once per
// process, on stderr.
#include <memory>
#include <string_view>

#include "core/error.h"
#include "gpu/context.h"

namespace tl::gpu {

enum class GpuChoice { Auto, OSMesa, None };

/// "auto", "osmesa" or "none"; anything else is a usage error naming the value.
Expected<GpuChoice> parseGpuChoice(std::string_view text);
const char* gpuChoiceName(GpuChoice choice);

/// A new context for the choice, owned by the caller: null for None; for Auto an error giving
/// the reason when the only context is a software rasterizer or none can be made.
Expected<std::unique_ptr<Context>> createContext(GpuChoice choice);

/// The process's shared context for the choice, made once and current on the calling thread;
/// null means render on the CPU. Auto never fails: without a usable context it returns null
/// and prints "timelight: no OpenGL 4.3 context (reason); rendering on the CPU." once (unless
/// announce is false). OSMesa fails with the reason when its context cannot be made.
Expected<Context*> acquire(GpuChoice choice, bool announce = true);

/// Destroy the shared contexts (and what they cached); the next acquire makes new ones.
void releaseAcquired();

}  // namespace tl::gpu
