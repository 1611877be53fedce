#pragma once
// The mode editors' declarations to the editing toolkit (app/editing/edit_model.h): each mode's
// folder says which of its document's values are items, how their geometry is stored and which
// tool draws them. registerModeEditors() registers all four once; the page skeleton calls it.
#include <vector>

#include "app/editing/edit_model.h"

namespace tl::app::editors {

void registerModeEditors();

/// The shutter library's presets as bar values for a window of `window` frames: what every bar
/// graph of shutter weights offers (the shutter page's shutters, a retimed object's shutter).
std::vector<editing::ValuesPreset> shutterWeightPresets(int window);

void registerMotionBlurEditor();
void registerLightpaintEditor();
void registerShutterEditor();
void registerRetimeEditor();

}  // namespace tl::app::editors
