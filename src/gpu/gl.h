#pragma once
// The GL loader, for src/gpu/ sources only: glad 2's generated gl.h (OpenGL 4.5 core), filled by
// Context::makeCurrent. Public gpu/ headers include no GL header.
#include <glad/gl.h>

#include <string_view>

#include "core/error.h"

namespace tl::gpu {

/// Check the current context's debug log after a GL call sequence; internal error naming `what`.
Status checkGl(std::string_view what);

}  // namespace tl::gpu
