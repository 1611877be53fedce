#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "cli/commands.h"
#include "core/document/mode_registry.h"
#include "core/progress.h"

namespace tl::cli {

std::string helpText() {
    std::string modes, modeCommands;
    for (const ModeInfo* m : registeredModes()) {
        modes += "  " + m->name + std::string(12 - std::min<std::size_t>(m->name.size(), 11), ' ') + m->summary + "\n";
        for (const ModeCommand& c : m->commands) modeCommands += "  " + m->name + " " + c.name + " " + c.synopsis + "\n";
    }
    return "usage: timelight COMMAND [ARGS]\n"
           "\n"
           "commands:\n"
           "  (none), FILE...              open the studio (on projects, photos or clips)\n"
           "  render PROJECT.json -o OUT   render a project: OUT is an image (.png .tif .exr .jpg),\n"
           "                               a movie (.mp4 .mov .mkv) or a sequence (out_%05d.exr)\n"
           "      [--frames A-B] [--gpu auto|osmesa|none] [--threads N] [--quiet] [--no-prepare]\n"
           "  demo [--batch] [-o DIR]      make the sample inputs and open the studio on the demo\n"
           "                               projects; with --batch (or no display) render them\n"
           "                               to DIR (default ./demo-out)\n"
           + modeCommands +
           "  --version                    print the version\n"
           "  --help, COMMAND --help       print help\n"
           "\n"
           "project modes:\n" + modes +
           "\n"
           "exit status: 0 done, 1 bad input, 2 bad usage, 3 internal failure, 130 interrupted\n";
}

int fail(const Error& e) {
    std::fprintf(stderr, "timelight: %s\n", e.message.c_str());
    return exitStatus(e.kind);
}

int usage(const std::string& command, const std::string& message) {
    std::fprintf(stderr, "timelight %s: %s (see timelight %s --help)\n", command.c_str(), message.c_str(), command.c_str());
    return 2;
}

namespace {
/// `timelight` and `timelight FILE`: the studio, or one line saying why it cannot open.
int openStudio(const StudioEntry* studio, const Args& files) {
    if (!studio) {
        std::fputs(helpText().c_str(), stderr);
        return 2;
    }
    if (!studio->hasDisplay()) {
        std::fprintf(stderr, "timelight: %s; use `timelight render` or `timelight demo --batch`.\n",
                     studio->noDisplayReason().c_str());
        return 2;
    }
    return studio->open(files);
}

/// `timelight MODE COMMAND ARGS...`: a command a mode registered.
int modeCommand(const ModeInfo& mode, const Args& args) {
    const std::string name = mode.name;
    auto list = [&] {
        std::string s;
        for (const ModeCommand& c : mode.commands) s += (s.empty() ? "" : ", ") + c.name;
        return s;
    };
    if (args.empty()) return usage(name, "needs a command (" + list() + ")");
    if (args[0] == "--help" || args[0] == "-h") {
        std::printf("usage: timelight %s COMMAND [ARGS]\n\ncommands:\n", name.c_str());
        for (const ModeCommand& c : mode.commands) std::printf("  %s %s\n", c.name.c_str(), c.synopsis.c_str());
        std::printf("\nsee timelight %s COMMAND --help\n", name.c_str());
        return 0;
    }
    for (const ModeCommand& c : mode.commands) {
        if (c.name != args[0]) continue;
        const std::string full = name + " " + c.name;
        Args rest(args.begin() + 1, args.end());
        for (const std::string& a : rest)
            if (a == "--help" || a == "-h") {
                std::fputs(c.help.c_str(), stdout);
                return 0;
            }
        bool quiet = false;
        for (const std::string& a : rest) quiet = quiet || a == "--quiet" || a == "-q";
        TerminalProgress progress(!quiet);
        InterruptGuard guard(progress);
        Status s = c.run(rest, progress);
        if (s) return 0;
        if (s.error().kind == ErrorKind::Usage) return usage(full, s.error().message);
        if (s.error().kind == ErrorKind::Cancelled) {
            std::fprintf(stderr, "\ntimelight %s: interrupted; nothing was left half-written.\n", full.c_str());
            return InterruptGuard::exitStatus();
        }
        return fail(s.error());
    }
    return usage(name, "unknown command '" + args[0] + "' (" + name + " has: " + list() + ")");
}

bool looksLikeFile(const std::string& arg) {
    return arg.find('.') != std::string::npos || arg.find('/') != std::string::npos;
}
}  // namespace

namespace {
int dispatch(int argc, char** argv, const StudioEntry* studio) {
    if (argc < 2) return openStudio(studio, {});
    std::string cmd = argv[1];
    Args rest(argv + 2, argv + argc);
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        std::fputs(helpText().c_str(), stdout);
        return 0;
    }
    if (cmd == "--version") {
        std::printf("timelight %s\n", TL_VERSION);
        return 0;
    }
    if (cmd == "render") return renderCommand(rest);
    if (cmd == "demo") return demoCommand(rest, studio);
    if (const ModeInfo* mode = findMode(cmd); mode && !mode->commands.empty()) return modeCommand(*mode, rest);
    if (cmd[0] != '-' && looksLikeFile(cmd)) return openStudio(studio, Args(argv + 1, argv + argc));
    std::fprintf(stderr, "timelight: unknown command '%s' (see timelight --help)\n", cmd.c_str());
    return 2;
}
}  // namespace

int run(int argc, char** argv, const StudioEntry* studio) {
    // Errors are values inside timelight; an exception reaching here is a bug or an exhausted
    // resource, and gets the one line and exit status of an internal failure, never an abort.
    try {
        return dispatch(argc, argv, studio);
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "timelight: out of memory.\n");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "timelight: internal error (%s).\n", e.what());
    } catch (...) {
        std::fprintf(stderr, "timelight: internal error (an unknown exception).\n");
    }
    return 3;
}

}  // namespace tl::cli
