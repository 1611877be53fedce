// libtimelight-engine.so: every layer below app/ and the command line, whose static libraries
// the build links into this module whole (src/cli/CMakeLists.txt). Its entry for the launcher,
// timelight_cli_main, is in cli/studio_loader.cpp; this file only gives the module a source.
#include "cli/studio_loader.h"
