#include "mix/render.h"

#include <filesystem>

#include "core/cache/frame_cache.h"
#include "core/color/transfer.h"
#include "core/image/weighted_sum.h"
#include "core/document/output_settings.h"
#include "core/io/frame_sink.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "gpu/select.h"
#include "gpu/weighted_sum.h"
#include "core/document/schema.h"
#include "mix/document.h"
#include "mix/sample_clip.h"

namespace tl::mix {

namespace fs = std::filesystem;

namespace {

const ModeRegistrar kRegistrar(ModeInfo{
    "mix", "a sliding weighted mix of a clip's frames (box-shutter long exposure)", renderMix, makeMixDemo, {}, "/input", [] { return fieldSchema(MixDocument{}); }});


}  // namespace

Status renderMix(const RenderJob& job, Progress& progress) {
    auto doc = readMixDocument(job.document);
    if (!doc) return doc.error();
    const MixDocument& d = *doc;
    std::string inputPath = job.document.resolve(d.input.path);
    auto source = openFrameSource(inputPath);
    if (!source) return source.error();
    FrameSource& src = **source;
    const SourceInfo& info = src.info();
    int outCount = outputFrameCount(d, info.frameCount);
    if (outCount == 0)
        return job.document.at("/window").error("needs " + std::to_string(d.first + d.window) + " input frames (first " +
                                                std::to_string(d.first) + " + window " + std::to_string(d.window) +
                                                "); " + quoted(d.input.path) + " has " +
                                                std::to_string(info.frameCount) + ".");

    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    auto frames = outputFrameRange(job, *kind == OutputKind::Still, outCount, d.stillFrame);
    if (!frames) return frames.error();
    const FrameRange range = *frames;

    double fps = d.fps.value_or(info.fps > 0 ? info.fps / d.step : 24.0);
    auto sink = openSink(job.document, job.output, info.width, info.height, fps);
    if (!sink) return sink.error();

    auto choice = gpu::parseGpuChoice(job.options.gpu);
    if (!choice) return choice.error();
    auto context = gpu::acquire(*choice, !job.options.quiet);  // null: the CPU path
    if (!context) return context.error();

    std::vector<float> weights = effectiveWeights(d);
    ColorSpace cs = d.input.effectiveColorSpace();
    Image out(info.width, info.height, info.channels, PixelType::Float);
    int total = range.last - range.first + 1;
    for (int i = range.first; i <= range.last; ++i) {
        std::vector<FramePtr> frames;
        std::vector<ConstImageView> views;
        std::vector<float> used;
        for (int k = 0; k < d.window; ++k) {
            if (weights[k] == 0.0f) continue;  // a zero weight reads nothing
            auto f = linearFrame(src, d.first + i * d.step + k, cs);
            if (!f) return f.error();
            frames.push_back(*f);
            views.push_back((*f)->view());
            used.push_back(weights[k]);
        }
        if (views.empty()) {
            out = Image(info.width, info.height, info.channels, PixelType::Float);
        } else if (*context) {
            if (Status s = gpu::weightedSum(**context, views, used, out.view()); !s) return s;
        } else if (!weightedSum(views, used, out.view())) {
            return Error::internal("mix: the frames of the window differ in size.");
        }
        if (Status s = (*sink)->write(i, out.view()); !s) return s;
        if (!progress.step("mix", i - range.first + 1, total)) return Error::cancelled();
    }
    return (*sink)->finish();
}

Expected<std::vector<DemoProject>> makeMixDemo(const fs::path& folder, Progress& progress) {
    SampleClipParams p;
    fs::path media = folder / "media";
    std::error_code ec;
    fs::create_directories(media, ec);
    if (ec) return Error::badInput(quoted(media.string()) + ": could not create the folder (" + ec.message() + ").");
    for (int f = 0; f < p.frames; ++f) {
        Image frame = renderSampleFrame(p, f, 4);  // 4 sub-frames: the camera's own 360° shutter
        char name[64];
        std::snprintf(name, sizeof name, "orbit.%04d.exr", 1001 + f);
        if (Status s = writeImage((media / name).string(), convert(frame.view(), PixelType::Half)); !s) return s.error();
        if (!progress.step("demo clip", f + 1, p.frames)) return Error::cancelled();
    }
    nlohmann::json longExposure = {{"input", {{"path", "media/orbit.####.exr"}, {"color_space", "linear"}}},
                                   {"window", p.frames}, {"step", p.frames}};
    nlohmann::json trail = {{"input", {{"path", "media/orbit.####.exr"}, {"color_space", "linear"}}},
                            {"window", 8}, {"step", 1}, {"fps", 24.0},
                            {"weights", {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0}}};
    std::vector<DemoProject> out;
    std::string a = (folder / "mix-long-exposure.json").string(), b = (folder / "mix-trail.json").string();
    if (Status s = saveDocument(a, "mix", longExposure); !s) return s.error();
    if (Status s = saveDocument(b, "mix", trail); !s) return s.error();
    out.push_back({a, "mix-long-exposure.png"});
    out.push_back({b, "mix-trail.mp4"});
    return out;
}

}  // namespace tl::mix
