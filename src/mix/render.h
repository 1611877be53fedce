#pragma once
// Rendering a mix document (mix/document.h) to any output the command line accepts. Frames are
// read once each through the process frame cache, linearized to half at read, summed in float
// by the weighted-sum pass (CPU, or the GPU twin when --gpu gives a context) and encoded for the
// output by the frame sink. The same function serves the command line, the studio and the tests.
#include "core/document/mode_registry.h"

namespace tl::mix {

Status renderMix(const RenderJob& job, Progress& progress);

/// Write the demo input (a synthetic EXR sequence) and two projects into `folder`.
Expected<std::vector<DemoProject>> makeMixDemo(const std::filesystem::path& folder, Progress& progress);

}  // namespace tl::mix
