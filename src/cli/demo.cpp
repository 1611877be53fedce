// timelight demo [--batch] [-o DIR]: make the bundled sample inputs and the demo projects of
// every mode in DIR/projects, then open the studio on them when a display exists; with --batch,
// or without a display, render every demo project into DIR (default ./demo-out).
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "cli/commands.h"
#include "core/document/mode_registry.h"
#include "core/progress.h"

namespace tl::cli {

namespace fs = std::filesystem;

int demoCommand(const Args& args, const StudioEntry* studio) {
    fs::path outDir = "demo-out";
    bool batch = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--help" || args[i] == "-h") {
            std::puts("usage: timelight demo [--batch] [-o DIR]\n\n"
                      "Makes the sample inputs and the demo projects in DIR/projects (DIR: ./demo-out by default)\n"
                      "and opens the studio on them; with --batch, or when no display is available,\n"
                      "renders every demo project into DIR instead.");
            return 0;
        } else if (args[i] == "--batch") {
            batch = true;
        } else if (args[i] == "-o" || args[i] == "--output") {
            if (i + 1 >= args.size()) return usage("demo", "-o needs a folder");
            outDir = args[++i];
        } else {
            return usage("demo", "unknown argument '" + args[i] + "'");
        }
    }
    const bool openStudio = !batch && studio && studio->hasDisplay();
    if (!batch && studio && !openStudio)
        std::fprintf(stderr, "timelight: %s; rendering the demo projects instead.\n", studio->noDisplayReason().c_str());
    std::error_code ec;
    fs::create_directories(outDir, ec);
    if (ec) return fail(Error::badInput(quoted(outDir.string()) + ": could not create the folder (" + ec.message() + ")."));

    TerminalProgress progress(true);
    InterruptGuard guard(progress);
    int rendered = 0;
    Args studioFiles;
    for (const ModeInfo* mode : registeredModes()) {
        if (!mode->makeDemo) continue;
        auto projects = mode->makeDemo(outDir / "projects", progress);
        if (!projects) return fail(projects.error());
        if (openStudio) {
            for (const DemoProject& p : *projects) studioFiles.push_back(p.project);
            continue;
        }
        for (const DemoProject& p : *projects) {
            auto doc = loadDocument(p.project);
            if (!doc) return fail(doc.error());
            std::string out = (outDir / p.output).string();
            Status s = mode->render(RenderJob{*doc, out, RenderOptions{}}, progress);
            if (!s) return fail(s.error());
            std::fprintf(stderr, "\n%s demo: %s -> %s\n", mode->name.c_str(), p.project.c_str(), out.c_str());
            ++rendered;
        }
    }
    if (openStudio) return studio->open(studioFiles);
    std::fprintf(stderr, "timelight demo: rendered %d project%s into %s\n", rendered, rendered == 1 ? "" : "s",
                 fs::absolute(outDir).string().c_str());
    return 0;
}

}  // namespace tl::cli
