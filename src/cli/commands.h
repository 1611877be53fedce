#pragma once
// The command-line contract of DESIGN.md, one file per command. Each command returns the
// process exit status: 0 success, 1 bad input, 2 bad usage, 3 internal failure, 130 interrupted.
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"

namespace tl::cli {

using Args = std::vector<std::string>;

/// The studio as the command line sees it (app/ provides it; the command line never includes Qt):
/// whether a display exists to open it on, why not, and opening it on some files (projects,
/// photos, clips), returning the exit status when its window closes.
struct StudioEntry {
    std::function<bool()> hasDisplay;
    std::function<std::string()> noDisplayReason;
    std::function<int(const Args& files)> open;
};

/// `studio` may be null (a build without the studio): the bare command then prints the usage.
int run(int argc, char** argv, const StudioEntry* studio = nullptr);

/// `timelight --help`: the commands, every mode's commands and the project modes. The launcher
/// prints a copy of it made at build time (cli/launcher/), so that --help loads no library.
std::string helpText();

int renderCommand(const Args& args);
int demoCommand(const Args& args, const StudioEntry* studio);

/// Print "timelight: <message>" on stderr and return the exit status of its kind.
int fail(const Error& e);
/// A usage error: the message and a pointer to the command's --help.
int usage(const std::string& command, const std::string& message);

}  // namespace tl::cli
