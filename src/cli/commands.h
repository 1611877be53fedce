#pragma once
// The command-line contract of DESIGN.md, one file per command. Each command returns the
// process exit status: 0 success, 1 bad input, 2 bad usage, 3 internal failure, 130 interrupted.
#include <string>
#include <vector>

#include "core/error.h"

namespace tl::cli {

int run(int argc, char** argv);

using Args = std::vector<std::string>;
int renderCommand(const Args& args);
int demoCommand(const Args& args);

/// Print "timelight: <message>" on stderr and return the exit status of its kind.
int fail(const Error& e);
/// A usage error: the message and a pointer to the command's --help.
int usage(const std::string& command, const std::string& message);

}  // namespace tl::cli
