// timelight's command line: parse, dispatch to one file per command, map errors to exit status.
#include "cli/commands.h"

int main(int argc, char** argv) { return tl::cli::run(argc, argv); }
