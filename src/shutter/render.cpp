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
#include "shutter/full_exposure.h"
#include "shutter/sample_clip.h"
#include "temporal/gpu_temporal_sum.h"
#include "temporal/lut.h"
#include "temporal/temporal_sum.h"

namespace tl::shutter {

namespace fs = std::filesystem;

namespace {

const ModeRegistrar kRegistrar(ModeInfo{"shutter",
                                        "per-pixel virtual shutters from scribbles, displacement-interpolated (chapter 4)",
                                        renderShutter, makeShutterDemo, {}, "/input",
                                        [] { return fieldSchema(ShutterDocument{}); }});


}  // namespace

Status renderShutter(const RenderJob& job, Progress& progress) {
    auto doc = readShutterDocument(job.document);
    if (!doc) return doc.error();
    const ShutterDocument& d = *doc;
    // Check the output before any preparation is made.
    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    {
        auto probe = openFrameSource(job.document.resolve(d.input.path));
        if (!probe) return probe.error();
        const SourceInfo& in = (*probe)->info();
        if (Status s = checkCoordinatesInFrame(d, in.width, in.height, job.document.at()); !s) return s;
    }
    auto prepared = prepareFullExposure(job.document, d, job.options.noPrepare, job.options.quiet, progress);
    if (!prepared) return prepared.error();
    auto source = openFrameSource(prepared->path);
    if (!source) return source.error();
    FrameSource& src = **source;
    const SourceInfo& info = src.info();
    const int outCount = outputFrameCount(d, info.frameCount);
    if (outCount == 0)
        return job.document.at("/window").error("is " + std::to_string(d.window) + " frames; " + quoted(d.input.path) +
                                                " has " + std::to_string(info.frameCount) +
                                                (prepared->factor > 1 ? " (fully exposed)" : "") +
                                                " frames, too few for one output frame from M(0) = " +
                                                std::to_string(outputToInput(d, 0)) + ".");
    auto frames = outputFrameRange(job, *kind == OutputKind::Still, outCount, d.stillFrame);
    if (!frames) return frames.error();
    const FrameRange range = *frames;
    const double step = d.output.frames.size() > 1
                            ? double(d.output.frames.back() - d.output.frames.front()) / double(d.output.frames.size() - 1)
                            : double(d.output.step);
    const double fps = d.output.fps.value_or(prepared->fps > 0 ? prepared->fps / step : 24.0);
    auto sink = openSink(job.document, job.output, info.width, info.height, fps);
    if (!sink) return sink.error();

    auto choice = gpu::parseGpuChoice(job.options.gpu);
    if (!choice) return choice.error();
    auto context = gpu::acquire(*choice, !job.options.quiet);
    if (!context) return context.error();
    std::unique_ptr<temporal::GpuTemporalSum> gpuSum;
    if (*context) {
        auto r = temporal::GpuTemporalSum::create();
        if (!r) return r.error();
        gpuSum = std::make_unique<temporal::GpuTemporalSum>(std::move(*r));
    }

    const int W = d.window, N = static_cast<int>(d.shutters.size()) + 1;
    temporal::InterpolationParams ip{d.interpolation.iterations, d.interpolation.method != temporal::InterpolationMethod::Naive};
    temporal::TemporalSumParams sp{d.interpolation.method, ip, d.normalize};
    CoefficientCache coefficients;
    std::vector<temporal::ShutterFunction> current;
    std::unique_ptr<temporal::ShutterSet> set;
    std::unique_ptr<temporal::ShutterLut> lut;
    std::unique_ptr<temporal::BoxRunningSum> box;
    // Static annotations and shutters (the map and the set as the frame before): the per-pixel
    // weights are computed once and reused, leaving each frame only the sum.
    std::unique_ptr<temporal::PixelWeights> weights;
    int lastSolve = -1, lastSetVersion = -1, setVersion = 0;
    constexpr std::size_t kWeightBudget = std::size_t(512) << 20;
    Image out(info.width, info.height, info.channels, PixelType::Float);
    const int total = range.last - range.first + 1;
    SilentProgress solverProgress;
    for (int i = range.first; i <= range.last; ++i) {
        const int t = outputToInput(d, i);
        std::vector<temporal::ShutterFunction> shutters;
        shutters.push_back(evaluateShutter(d.defaultShutter, t, ip));
        for (const auto& s : d.shutters) shutters.push_back(evaluateShutter(s, t, ip));
        ShapeSet shapes = activeShapes(d, t, info.width, info.height);
        bool uniform = true;
        for (int k = 1; k < N; ++k) uniform &= shapes[static_cast<std::size_t>(k)].empty();

        if (uniform) {
            const temporal::ShutterFunction& s = shutters[0];
            int first = 0, len = 0;
            const bool isBox = temporal::isBoxShutter(s, &first, &len) && len >= 8;
            if (isBox) {
                // Running sum over time: exact in fixed point, so any path gives the same bits.
                const int start = t + first;
                if (!box || box->width() != len) box = std::make_unique<temporal::BoxRunningSum>(len);
                std::vector<FramePtr> keep;
                auto views = [&](int a, int n) -> Expected<std::vector<ConstImageView>> {
                    std::vector<ConstImageView> v;
                    for (int k = a; k < a + n; ++k) {
                        auto f = linearFrame(src, k, prepared->colorSpace);
                        if (!f) return f.error();
                        keep.push_back(*f);
                        v.push_back((*f)->view());
                    }
                    return v;
                };
                const int adv = start - box->start();
                if (box->start() >= 0 && adv > 0 && 2 * adv < len) {
                    auto leaving = views(box->start(), adv);
                    if (!leaving) return leaving.error();
                    auto entering = views(box->start() + len, adv);
                    if (!entering) return entering.error();
                    if (Status st = box->advance(*leaving, *entering); !st) return st;
                } else if (box->start() != start) {
                    auto all = views(start, len);
                    if (!all) return all.error();
                    if (Status st = box->reset(start, *all); !st) return st;
                }
                const double scale = d.normalize ? 1.0 / len : s.weights[static_cast<std::size_t>(first)];
                if (Status st = box->write(out.view(), scale); !st) return st;
            } else {
                std::vector<FramePtr> frames;
                std::vector<ConstImageView> views;
                for (int k = 0; k < W; ++k) {
                    if (s.weights[static_cast<std::size_t>(k)] == 0.f) {  // a zero weight reads nothing
                        views.push_back(ConstImageView());
                        continue;
                    }
                    auto f = linearFrame(src, t + k, prepared->colorSpace);
                    if (!f) return f.error();
                    frames.push_back(*f);
                    views.push_back((*f)->view());
                }
                // shutterSum skips zero weights; give it a real view there of the right shape.
                for (auto& v : views)
                    if (v.empty()) v = frames.empty() ? ConstImageView() : frames.front()->view();
                if (frames.empty()) {
                    out = Image(info.width, info.height, info.channels, PixelType::Float);
                } else if (Status st = temporal::shutterSum(s, views, out.view(), d.normalize); !st) {
                    return st;
                }
            }
        } else {
            if (!set || current != shutters) {
                set = std::make_unique<temporal::ShutterSet>(shutters);
                lut.reset();
                if (d.interpolation.method == temporal::InterpolationMethod::Lut && N <= temporal::ShutterLut::kMaxShutters)
                    lut = std::make_unique<temporal::ShutterLut>(*set, d.interpolation.lutResolution, ip);
                current = shutters;
                ++setVersion;
                weights.reset();
            }
            auto map = coefficients.get(shapes, info.width, info.height, d.interpolation.aggregate2x2, d.diffusion, solverProgress);
            if (!map) return map.error();
            std::vector<FramePtr> frames;
            std::vector<ConstImageView> views;
            for (int k = 0; k < W; ++k) {
                auto f = linearFrame(src, t + k, prepared->colorSpace);
                if (!f) return f.error();
                frames.push_back(*f);
                views.push_back((*f)->view());
            }
            const bool same = coefficients.solves() == lastSolve && setVersion == lastSetVersion;
            if (!same) weights.reset();
            lastSolve = coefficients.solves();
            lastSetVersion = setVersion;
            if (gpuSum) {
                if (Status st = gpuSum->run(*set, **map, views, t, out.view(), sp); !st) return st;
            } else {
                const std::size_t need = static_cast<std::size_t>((*map)->width) * (*map)->height * W * sizeof(float) * 2;
                if (same && !weights && need <= kWeightBudget) {
                    auto pw = temporal::precomputeWeights(*set, **map, info.width, info.height, sp, lut.get());
                    if (!pw) return pw.error();
                    weights = std::make_unique<temporal::PixelWeights>(std::move(*pw));
                }
                if (weights) {
                    if (Status st = temporal::temporalSum(*weights, views, out.view()); !st) return st;
                } else if (Status st = temporal::temporalSum(*set, **map, views, out.view(), sp, lut.get()); !st) {
                    return st;
                }
            }
        }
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
