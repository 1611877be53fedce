#pragma once
// The command-line contract of DESIGN.md. run() returns the process exit status:
// 0 success, 1 bad input, 2 bad usage, 3 internal failure, 130 interrupted.
namespace tl::cli {

int run(int argc, char** argv);

}  // namespace tl::cli
