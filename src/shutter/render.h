#pragma once
// Rendering a shutter document (shutter/document.h) to a still, a movie or an image sequence.
// Per output frame i: t = M(i); the shutters' weights at t (keys interpolated); the coefficient
// map of the annotations at t (diffused only when they changed); the frames t … t+Τ in linear
// light (half, through the process frame cache); then
//   - no active annotation: the default shutter everywhere (shutterSum; a box shutter keeps a
//     running sum over time, exact in fixed point, so its cost does not grow with the window);
//   - else the per-pixel temporal sum (CPU, or the GLSL twin when --gpu gives a context).
// Frames are independent of the range rendered: `--frames` chunks are bit-identical to a whole
// render. The same function serves the command line, the studio and the tests.
#include "core/document/mode_registry.h"
#include "core/image/image.h"
#include "shutter/document.h"

namespace tl::shutter {

Status renderShutter(const RenderJob& job, Progress& progress);

/// Write the demo clip (a synthetic 240 fps EXR sequence) and its project into `folder`.
Expected<std::vector<DemoProject>> makeShutterDemo(const std::filesystem::path& folder, Progress& progress);

/// The demo project's fields for a clip at `mediaPattern` (width × height): a sharp default and a
/// long-exposure region over the right half, plus a keyframed scribble that keeps the slow square
/// sharp inside it.
nlohmann::json demoProjectFields(const std::string& mediaPattern, int width, int height);

}  // namespace tl::shutter
