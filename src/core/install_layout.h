#pragma once
// Where an installed timelight keeps its data. A package installs the program as
//   PREFIX/bin/timelight                 the launcher
//   PREFIX/lib/timelight/*.so            the engine, studio and OpenImageIO modules
//   PREFIX/share/timelight/shaders       GLSL compute passes
//   PREFIX/share/timelight/resources     the shutter preset library
// so the data folders are found from the module holding this code, never from a path fixed at
// build time: the package can be unpacked under any root and works from there. A program of the
// build tree (build/lib/, a test) is not in such a layout and uses the build's folders instead.
#include <string>

namespace tl {

/// PREFIX/share/timelight/`name` when the module (or program) holding this code lies in a
/// PREFIX/lib/timelight/ folder and that data folder exists; else empty.
std::string installedDataDir(const std::string& name);

}  // namespace tl
