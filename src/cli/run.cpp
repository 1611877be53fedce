#include <cstdio>
#include <cstring>
#include <string>

#include "cli/commands.h"

namespace tl::cli {

namespace {
const char* kHelp =
    "usage: timelight COMMAND [ARGS]\n"
    "\n"
    "  render PROJECT.json -o OUT   render any mode to an image, a movie or a sequence pattern\n"
    "  demo [--batch] [-o DIR]      make the bundled sample inputs and render the demo projects\n"
    "  --version                    print the version\n"
    "  --help, COMMAND --help       print help\n";
}  // namespace

int run(int argc, char** argv) {
    if (argc < 2) {
        std::fputs(kHelp, stderr);
        return 2;
    }
    std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h") {
        std::fputs(kHelp, stdout);
        return 0;
    }
    if (cmd == "--version") {
        std::printf("timelight %s\n", TL_VERSION);
        return 0;
    }
    std::fprintf(stderr, "timelight: unknown command '%s' (see timelight --help)\n", cmd.c_str());
    return 2;
}

}  // namespace tl::cli
