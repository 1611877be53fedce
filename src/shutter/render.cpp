#include "shutter/render.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/cache/frame_cache.h"
#include "core/color/transfer.h"
#include "core/document/schema.h"
#include "core/document/output_settings.h"
#include "core/io/frame_sink.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "gpu/select.h"
#include "shutter/coefficients.h"
#include "shutter/frame_renderer.h"
#include "shutter/full_exposure.h"
#include "shutter/presets.h"
#include "shutter/sample_clip.h"
#include "temporal/gpu_temporal_sum.h"
#include "temporal/lut.h"
#include "temporal/temporal_sum.h"

namespace tl::shutter {

namespace fs = std::filesystem;

namespace {

const char* kSetupHelp =
    "usage: timelight shutter setup PRESET CLIP -o PROJECT.json [--window N] [--color-space CS] [--quiet]\n\n"
    "Writes a shutter project for CLIP with a set-up preset of resources/shutters applied at the clip's\n"
    "frame size: its default shutter and its shutters with their scribbles (the preset's coordinates are\n"
    "fractions of the frame). rolling-shutter: the top row sees the first frame of the window, the bottom\n"
    "row the last, the rows between in proportion (a rolling sensor reading out over the window; N = 16\n"
    "by default delays the last row by 15 frames). The clip is taken as fully exposed, in the colour space\n"
    "given (default linear); edit the project's \"source\" otherwise. An existing PROJECT.json is refused.";

Status setupCommand(const std::vector<std::string>& args, Progress&) {
    std::vector<std::string> positional;
    std::string out, colorSpace = "linear";
    int window = 16;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "-o" || a == "--output") {
            if (i + 1 >= args.size()) return Error::usage("-o needs a project file.");
            out = args[++i];
        } else if (a == "--window") {
            if (i + 1 >= args.size()) return Error::usage("--window needs a number of frames.");
            try {
                std::size_t used = 0;
                window = std::stoi(args[++i], &used);
                if (used != args[i].size() || window < 1 || window > 1024) throw std::invalid_argument("");
            } catch (...) {
                return Error::usage("--window needs a whole number of frames from 1 to 1024, not '" + args[i] + "'.");
            }
        } else if (a == "--color-space") {
            if (i + 1 >= args.size()) return Error::usage("--color-space needs a name.");
            colorSpace = args[++i];
            if (!parseColorSpace(colorSpace)) return Error::usage("unknown colour space '" + colorSpace + "'.");
        } else if (a == "--quiet" || a == "-q") {
            // Nothing to report: the command line chose the progress output.
        } else if (!a.empty() && a[0] == '-') {
            return Error::usage("unknown option '" + a + "'.");
        } else {
            positional.push_back(a);
        }
    }
    if (positional.size() != 2) return Error::usage("give a set-up preset and a clip (e.g. rolling-shutter shot.mp4).");
    if (out.empty()) return Error::usage("-o PROJECT.json is required.");
    std::error_code ec;
    if (fs::exists(out, ec)) return Error::badInput(quoted(out) + " exists; choose another project file.");
    auto preset = findPreset(positional[0]);
    if (!preset) return preset.error();
    if (preset->generator != "setup")
        return Error::badInput("shutter preset \"" + preset->name + "\" is one shutter's weights, not a set-up (set-ups: " +
                               [] {
                                   std::string names;
                                   if (auto all = listPresets())
                                       for (const auto& p : *all)
                                           if (p.generator == "setup") names += (names.empty() ? "" : ", ") + p.name;
                                   return names;
                               }() + ").");
    auto source = openFrameSource(positional[1]);
    if (!source) return source.error();
    const SourceInfo& info = (*source)->info();
    if (info.frameCount < window)
        return Error::badInput(quoted(positional[1]) + " has " + std::to_string(info.frameCount) + " frames, fewer than the window of " +
                               std::to_string(window) + ".");
    // The clip as the project's folder sees it.
    const fs::path folder = fs::absolute(fs::path(out)).parent_path();
    fs::path clip = fs::absolute(fs::path(positional[1]));
    if (fs::path rel = clip.lexically_relative(folder); !rel.empty()) clip = rel;
    nlohmann::json fields = {{"input", {{"path", clip.generic_string()}, {"color_space", colorSpace}}}, {"window", window}};
    if (Status s = applySetup(fields, *preset, info.width, info.height); !s) return s;
    // The document must read back: the set-up's fields are checked as any project's are.
    if (auto d = parseShutterDocument(fields, JsonLocation{out}); !d) return d.error();
    return saveDocument(out, "shutter", fields);
}

const ModeRegistrar kRegistrar(ModeInfo{"shutter",
                                        "per-pixel virtual shutters from scribbles, displacement-interpolated (chapter 4)",
                                        renderShutter, makeShutterDemo,
                                        {ModeCommand{"setup", "PRESET CLIP -o PROJECT.json [--window N] [--color-space CS] [--quiet]", kSetupHelp, setupCommand}},
                                        "/input",
                                        [] { return fieldSchema(ShutterDocument{}); }});


}  // namespace

Status renderShutter(const RenderJob& job, Progress& progress) {
    // Check the output before any preparation is made.
    {
        auto doc = readShutterDocument(job.document);
        if (!doc) return doc.error();
    }
    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    ShutterFrameRenderer renderer;
    if (Status s = renderer.setDocument(job.document, job.options, progress); !s) return s;
    const ShutterDocument& d = renderer.document();
    const SourceInfo& info = renderer.info();
    const PreparedClip& prepared = renderer.prepared();
    const int outCount = renderer.outputFrames();
    if (outCount == 0)
        return job.document.at("/window").error("is " + std::to_string(d.window) + " frames; " + quoted(d.input.path) +
                                                " has " + std::to_string(info.frameCount) +
                                                (prepared.factor > 1 ? " (fully exposed)" : "") +
                                                " frames, too few for one output frame from M(0) = " +
                                                std::to_string(outputToInput(d, 0)) + ".");
    auto frames = outputFrameRange(job, *kind == OutputKind::Still, outCount, d.stillFrame);
    if (!frames) return frames.error();
    const FrameRange range = *frames;
    const double step = d.output.frames.size() > 1
                            ? double(d.output.frames.back() - d.output.frames.front()) / double(d.output.frames.size() - 1)
                            : double(d.output.step);
    const double fps = d.output.fps.value_or(prepared.fps > 0 ? prepared.fps / step : 24.0);
    auto sink = openSink(job.document, job.output, info.width, info.height, fps);
    if (!sink) return sink.error();
    Image out(info.width, info.height, info.channels, PixelType::Float);
    const int total = range.last - range.first + 1;
    for (int i = range.first; i <= range.last; ++i) {
        if (Status st = renderer.render(i, out); !st) return st;
        if (Status st = (*sink)->write(i, out.view()); !st) return st;
        if (!progress.step("shutter", i - range.first + 1, total)) return Error::cancelled();
    }
    return (*sink)->finish();
}

nlohmann::json demoProjectFields(const std::string& media, int w, int h) {
    const double W = w, H = h;
    nlohmann::json rightHalf = {
        {"kind", "lasso"},
        {"keys", {{{"t", 0}, {"points", {{W * 0.62, -2.0}, {W + 2, -2.0}, {W + 2, H + 2}, {W * 0.62, H + 2}}}}}}};
    // The slow square (bottom left) leaves an echo trail: a keyframed scribble follows it.
    nlohmann::json follow = {
        {"kind", "scribble"},
        {"width", 34},
        {"influence_radius", 0.08},
        {"keys",
         {{{"t", 0}, {"points", {{W * 0.12, H * 0.72}, {W * 0.19, H * 0.72}}}, {"interp", "linear"}},
          {{"t", 80}, {"points", {{W * 0.26, H * 0.72}, {W * 0.30, H * 0.70}, {W * 0.33, H * 0.72}}}}}}};
    return {{"input", {{"path", media}, {"color_space", "linear"}}},
            {"source", {{"fully_exposed", true}, {"fps", 240.0}}},
            {"window", 16},
            {"output", {{"first", 0}, {"step", 8}}},
            {"still_frame", 6},
            {"default_shutter", {{"name", "sharp"}, {"preset", "delta-first"}}},
            {"shutters",
             {{{"name", "long exposure"}, {"preset", "box"}, {"annotations", {rightHalf}}},
              {{"name", "echo"}, {"preset", "echo"}, {"annotations", {follow}}}}}};
}

Expected<std::vector<DemoProject>> makeShutterDemo(const fs::path& folder, Progress& progress) {
    ShutterClipParams p;
    fs::path media = folder / "media";
    std::error_code ec;
    fs::create_directories(media, ec);
    if (ec) return Error::badInput(quoted(media.string()) + ": could not create the folder (" + ec.message() + ").");
    for (int f = 0; f < p.frames; ++f) {
        Image frame = renderShutterClipFrame(p, f);
        char name[64];
        std::snprintf(name, sizeof name, "speeds.%04d.exr", 1001 + f);
        if (Status s = writeImage((media / name).string(), convert(frame.view(), PixelType::Half)); !s) return s.error();
        if (!progress.step("demo clip", f + 1, p.frames)) return Error::cancelled();
    }
    std::string project = (folder / "shutter-speeds.json").string();
    if (Status s = saveDocument(project, "shutter", demoProjectFields("media/speeds.####.exr", p.width, p.height)); !s)
        return s.error();
    return std::vector<DemoProject>{{project, "shutter-speeds.mp4"}};
}

}  // namespace tl::shutter
