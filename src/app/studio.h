#pragma once
// The studio: timelight's Qt application, the window every editor mode lives in. The command
// line (cli/) opens it through these functions and never includes Qt itself.
#include <string>
#include <vector>

namespace tl::app {

/// True when Qt can open a window: DISPLAY or WAYLAND_DISPLAY is set, or QT_QPA_PLATFORM names a
/// platform that needs no display (offscreen, vnc).
bool hasDisplay();
/// Why hasDisplay() is false, for the one line the command prints: "no display to open the studio
/// on (DISPLAY is not set)".
std::string noDisplayReason();

/// Set up the application (OpenGL 4.3 core shared contexts, the dark palette, the frame cache
/// budget from the preferences), open the main window on `files` (projects, photos, clips) and
/// run until it closes. Returns the exit status.
int runStudio(const std::vector<std::string>& files);

/// For runStudio and the tests, before QApplication exists: the default surface format (OpenGL
/// 4.3 core) and context sharing.
void configureOpenGl();
/// For runStudio and the tests, once QApplication exists: the Fusion style with timelight's dark
/// palette, and the application's names (QSettings, QStandardPaths).
void applyStudioLook();

}  // namespace tl::app
