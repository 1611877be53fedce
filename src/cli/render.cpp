// timelight render PROJECT.json -o OUT [--frames A-B] [--gpu auto|osmesa|none] [--threads N]
//                  [--quiet] [--no-prepare]
#include <cstdio>

#include "cli/commands.h"
#include "core/document/mode_registry.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "gpu/select.h"

namespace tl::cli {

namespace {
const char* kRenderHelp =
    "usage: timelight render PROJECT.json -o OUT [options]\n"
    "\n"
    "Renders a project of any mode. OUT is an image (.png .tif .exr .jpg), a movie (.mp4 .mov\n"
    ".mkv) or an image sequence pattern (out_%05d.exr, out.####.png) named by output frame.\n"
    "\n"
    "  -o, --output OUT      where to write (required)\n"
    "  --frames A-B          only output frames A to B (for render farms; ignored for stills);\n"
    "                        with a sequence output the frames are bit-identical to a full render\n"
    "  --gpu auto|osmesa|none  auto: a real GPU if there is one, else the CPU (default auto)\n"
    "  --threads N           worker threads (default: all cores)\n"
    "  --quiet               no progress bar\n"
    "  --no-prepare          fail (exit 1) instead of running a missing preparation step\n";
}  // namespace

int renderCommand(const Args& args) {
    std::string project, output;
    RenderOptions options;
    int threads = 0;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&](const char* name) -> const std::string* {
            if (i + 1 >= args.size()) return nullptr;
            (void)name;
            return &args[++i];
        };
        if (a == "--help" || a == "-h") {
            std::fputs(kRenderHelp, stdout);
            return 0;
        } else if (a == "-o" || a == "--output") {
            auto v = value("-o");
            if (!v) return usage("render", a + " needs a path");
            output = *v;
        } else if (a == "--frames") {
            auto v = value("--frames");
            if (!v) return usage("render", "--frames needs a range A-B");
            auto r = parseFrameRange(*v);
            if (!r) return usage("render", "--frames '" + *v + "' is not a range A-B of frame numbers with A <= B");
            options.frames = r;
        } else if (a == "--gpu") {
            auto v = value("--gpu");
            if (!v) return usage("render", "--gpu needs auto, osmesa or none");
            auto g = gpu::parseGpuChoice(*v);
            if (!g) return usage("render", g.error().message);
            options.gpu = *v;
        } else if (a == "--threads") {
            auto v = value("--threads");
            char* end = nullptr;
            long n = v ? std::strtol(v->c_str(), &end, 10) : -1;
            if (!v || *end != '\0' || n < 1 || n > 1024) return usage("render", "--threads needs a number from 1 to 1024");
            threads = static_cast<int>(n);
        } else if (a == "--quiet" || a == "-q") {
            options.quiet = true;
        } else if (a == "--no-prepare") {
            options.noPrepare = true;
        } else if (!a.empty() && a[0] == '-') {
            return usage("render", "unknown option '" + a + "'");
        } else if (project.empty()) {
            project = a;
        } else {
            return usage("render", "one project at a time ('" + a + "' is extra)");
        }
    }
    if (project.empty()) return usage("render", "no project file given");
    if (output.empty()) return usage("render", "no output given (-o OUT)");
    setThreadCount(threads);

    auto doc = loadDocument(project);
    if (!doc) return fail(doc.error());
    const ModeInfo* mode = findMode(doc->mode);
    if (!mode) {
        std::string known;
        for (const ModeInfo* m : registeredModes()) known += (known.empty() ? "" : ", ") + m->name;
        return fail(doc->at("/mode").error("is \"" + doc->mode + "\", which this timelight cannot render (it knows: " + known + ")."));
    }
    if (Status spare = checkOutputSparesInputs(*doc, output); !spare) return fail(spare.error());
    TerminalProgress progress(!options.quiet);
    InterruptGuard guard(progress);
    Status s = mode->render(RenderJob{*doc, output, options}, progress);
    if (!s) {
        if (s.error().kind == ErrorKind::Cancelled) {
            std::fprintf(stderr, "\ntimelight: interrupted; %s was not written.\n", output.c_str());
            return InterruptGuard::exitStatus();
        }
        return fail(s.error());
    }
    if (!options.quiet) std::fprintf(stderr, "\nwrote %s\n", output.c_str());
    return 0;
}

}  // namespace tl::cli
