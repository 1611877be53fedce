#include "app/editors/editors.h"

namespace tl::app::editors {

void registerModeEditors() {
    static const bool once = [] {
        registerMotionBlurEditor();
        registerLightpaintEditor();
        registerShutterEditor();
        registerRetimeEditor();
        return true;
    }();
    (void)once;
}

}  // namespace tl::app::editors
