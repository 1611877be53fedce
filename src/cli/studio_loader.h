#pragma once
// The studio as the command line reaches it: a module (libtimelight-studio.so, beside the
// engine module) loaded with dlopen only when a command opens a window, so that `render`, the
// mode commands and `demo --batch` never load Qt. See docs/architecture.md, "Start-up".
#include "cli/commands.h"

namespace tl::cli {

/// The StudioEntry of the program: the display test needs no GUI library; open() loads the
/// studio module and runs it, or says on stderr why it could not be loaded (exit status 3).
const StudioEntry& loadableStudio();

}  // namespace tl::cli

/// The engine module's entry (libtimelight-engine.so), called by the `timelight` launcher:
/// cli::run with the loadable studio.
extern "C" int timelight_cli_main(int argc, char** argv);
