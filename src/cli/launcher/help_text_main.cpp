// Build step: writes help_text.h, cli::helpText() as a C string, for the launcher (main.c), so
// that `timelight --help` prints the engine's own help without loading the engine.
#include <cstdio>
#include <string>

#include "cli/commands.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUT.h\n", argv[0]);
        return 2;
    }
    std::string out = "/* Generated from cli::helpText() at build time; do not edit. */\nstatic const char kHelpText[] =\n\"";
    for (unsigned char c : tl::cli::helpText()) {
        if (c == '\n') out += "\\n\"\n\"";
        else if (c == '"' || c == '\\') out += std::string("\\") + char(c);
        else if (c < 0x20 || c >= 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\%03o", c);
            out += buf;
        } else out += char(c);
    }
    out += "\";\n";
    std::FILE* f = std::fopen(argv[1], "wb");
    if (!f || std::fwrite(out.data(), 1, out.size(), f) != out.size() || std::fclose(f) != 0) {
        std::fprintf(stderr, "help_text: could not write %s\n", argv[1]);
        return 1;
    }
    return 0;
}
