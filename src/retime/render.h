#pragma once
// Rendering a retime document (retime/document.h) to any output the command line accepts, its
// demo, and `timelight retime segment`. Masks come from the project's cache (propagated when
// missing, unless --no-prepare); each output frame is composited, reconstructed and blended by
// reconstruct/fill.h renderFrame, which depends on that frame number only, so --frames chunks are
// bit-identical to the same frames of a full render.
#include "core/document/mode_registry.h"

namespace tl::retime {

Status renderRetime(const RenderJob& job, Progress& progress);

/// `timelight retime segment PROJECT.json [--force] [--quiet]`.
Status segmentCommand(const std::vector<std::string>& args, Progress& progress);

/// The demo: a synthetic clip of two objects crossing, and a project that delays one by 12 frames
/// and slows the other to half speed.
Expected<std::vector<DemoProject>> makeRetimeDemo(const std::filesystem::path& folder, Progress& progress);

}  // namespace tl::retime
