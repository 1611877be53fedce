#include "retime/render.h"

#include <cstdio>

#include "core/document/output_settings.h"
#include "core/io/frame_sink.h"
#include "core/io/image_io.h"
#include "core/document/schema.h"
#include "retime/document.h"
#include "retime/masks/mask_store.h"
#include "retime/reconstruct/fill.h"
#include "retime/sample_scene.h"

namespace tl::retime {

namespace fs = std::filesystem;

namespace {

const char* kSegmentHelp =
    "usage: timelight retime segment PROJECT.json [--force] [--quiet]\n"
    "\n"
    "Propagates the masks of every object of a retime project through its clip (GrabCut on the\n"
    "object's first frame from its rectangle and scribbles, then flow-warped, refined and\n"
    "re-anchored frame by frame, corrections applied) into the project's cache folder, so that\n"
    "`timelight render PROJECT.json --no-prepare` can run on a farm. Objects whose masks are\n"
    "already cached for this clip and these settings are skipped unless --force.\n";

const ModeRegistrar kRegistrar(ModeInfo{
    "retime",
    "per-object time maps: masks through a clip, retimed objects composited, revealed areas filled",
    renderRetime,
    makeRetimeDemo,
    {ModeCommand{"segment", "PROJECT.json [--force] [--quiet]", kSegmentHelp, segmentCommand}},
    "/input",
    [] { return fieldSchema(RetimeDocument{}); }});

}  // namespace

Status renderRetime(const RenderJob& job, Progress& progress) {
    auto doc = readRetimeDocument(job.document);
    if (!doc) return doc.error();
    const RetimeDocument& d = *doc;
    auto clip = RetimeClip::open(job.document, d);
    if (!clip) return clip.error();
    const SourceInfo& info = (*clip)->info();
    const int n = info.frameCount;
    if (Status s = checkCoordinatesInFrame(d, info.width, info.height, job.document.at()); !s) return s;
    for (std::size_t i = 0; i < d.objects.size(); ++i)
        if (d.objects[i].startFrame >= n && !d.objects[i].masks && d.objects[i].source.empty())
            return job.document.at("/objects/" + std::to_string(i) + "/start_frame")
                .error("is " + std::to_string(d.objects[i].startFrame) + "; the clip has " + std::to_string(n) + " frames.");

    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    auto frames = outputFrameRange(job, *kind == OutputKind::Still, n, d.stillFrame);
    if (!frames) return frames.error();
    const FrameRange range = *frames;
    auto masks = MaskSet::open(job.document, d, **clip, job.options.noPrepare, progress);
    if (!masks) return masks.error();

    const double fps = d.fps.value_or(info.fps > 0 ? info.fps : 24.0);
    auto sink = openSink(job.document, job.output, info.width, info.height, fps);
    if (!sink) return sink.error();
    RetimeScene scene(d, **clip, *masks);
    BackgroundAligner aligner(scene, d.staticCamera);
    if (!d.staticCamera) scene.setAligner(&aligner);
    const int total = range.last - range.first + 1;
    for (int t = range.first; t <= range.last; ++t) {
        auto frame = renderFrame(scene, aligner, t, progress);
        if (!frame) return frame.error();
        if (Status s = (*sink)->write(t, frame->view()); !s) return s;
        if (!progress.step("retime", t - range.first + 1, total)) return Error::cancelled();
    }
    return (*sink)->finish();
}

Status segmentCommand(const std::vector<std::string>& args, Progress& progress) {
    std::string project;
    bool force = false, quiet = false;
    for (const std::string& a : args) {
        if (a == "--force") force = true;
        else if (a == "--quiet" || a == "-q") quiet = true;
        else if (!a.empty() && a[0] == '-') return Error::usage("unknown option '" + a + "'");
        else if (project.empty()) project = a;
        else return Error::usage("takes one project file; found also '" + a + "'");
    }
    if (project.empty()) return Error::usage("needs a project file (PROJECT.json)");
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    if (doc->mode != "retime")
        return doc->at("/mode").error("is \"" + doc->mode + "\"; `timelight retime segment` needs a retime project.");
    auto d = readRetimeDocument(*doc);
    if (!d) return d.error();
    auto clip = RetimeClip::open(*doc, *d);
    if (!clip) return clip.error();
    if (Status s = checkCoordinatesInFrame(*d, (*clip)->info().width, (*clip)->info().height, doc->at()); !s) return s;
    auto count = segmentObjects(*doc, *d, **clip, force, progress);
    if (!count) return count.error();
    if (!quiet)
        std::fprintf(stderr, "timelight retime segment: %d object%s propagated, masks in %s\n", *count, *count == 1 ? "" : "s",
                     quoted(projectCacheFolder(doc->path).string()).c_str());
    return {};
}

Expected<std::vector<DemoProject>> makeRetimeDemo(const fs::path& folder, Progress& progress) {
    SampleSceneParams p;
    const fs::path media = folder / "media";
    std::error_code ec;
    fs::create_directories(media, ec);
    if (ec) return Error::badInput(quoted(media.string()) + ": could not create the folder (" + ec.message() + ").");
    for (int f = 0; f < p.frames; ++f) {
        SampleFrame s = renderSampleScene(p, f, f, f);
        char name[64];
        std::snprintf(name, sizeof name, "crossing.%04d.exr", 1001 + f);
        if (Status st = writeImage((media / name).string(), convert(s.colour.view(), PixelType::Half)); !st) return st.error();
        if (!progress.step("demo clip", f + 1, p.frames)) return Error::cancelled();
    }
    // Rectangles around the two objects on frame 0, from the scene's own geometry.
    const glm::vec2 a = sampleObjectA(p, 0), b = sampleObjectB(p, 0);
    const int ra = int(kSampleDiscRadius) + 6, rb = int(kSampleSquareHalf) + 6;
    nlohmann::json project = {
        {"input", {{"path", "media/crossing.####.exr"}, {"color_space", "linear"}}},
        {"static_camera", true},
        {"fps", 24.0},
        {"objects",
         {{{"id", "disc"},
           {"name", "orange disc"},
           {"rect", {int(a.x) - ra, int(a.y) - ra, 2 * ra, 2 * ra}},
           {"time_map", {{{"t", 0}, {"shift", -12}, {"speed", 1}}}}},
          {{"id", "square"},
           {"name", "green square"},
           {"rect", {int(b.x) - rb, int(b.y) - rb, 2 * rb, 2 * rb}},
           {"time_map", {{{"t", 0}, {"shift", 0}, {"speed", 0.5}}}}}}}};
    const std::string path = (folder / "retime-crossing.json").string();
    if (Status s = saveDocument(path, "retime", project); !s) return s.error();
    return std::vector<DemoProject>{{path, "retime-crossing.mp4"}};
}

}  // namespace tl::retime
