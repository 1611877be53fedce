#pragma once
// Whether a window can be opened, from the environment alone (no GUI library is loaded to ask):
// the command line decides with it whether to start the studio, before anything of Qt exists.
#include <string>

namespace tl {

/// True when Qt can open a window: DISPLAY or WAYLAND_DISPLAY is set, or QT_QPA_PLATFORM names a
/// platform that needs no display (offscreen, vnc, minimal).
bool hasDisplay();
/// Why hasDisplay() is false, for the one line the command prints: "no display to open the studio
/// on (DISPLAY is not set)".
std::string noDisplayReason();

}  // namespace tl
