#pragma once
// The mode editors' declarations to the editing toolkit (app/editing/edit_model.h): each mode's
// folder says which of its document's values are items, how their geometry is stored and which
// tool draws them. registerModeEditors() registers all four once; the page skeleton calls it.
namespace tl::app::editors {

void registerModeEditors();

void registerMotionBlurEditor();
void registerLightpaintEditor();
void registerShutterEditor();
void registerRetimeEditor();

}  // namespace tl::app::editors
