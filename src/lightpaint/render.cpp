#include "lightpaint/render.h"

#include <cstdio>
#include <filesystem>

#include "core/cache/disk_cache.h"
#include "core/document/output_settings.h"
#include "core/io/frame_sink.h"
#include "core/io/regular_file.h"
#include "core/io/frame_source.h"
#include "core/parallel.h"
#include "gpu/select.h"
#include "lightpaint/preview.h"
#include "lightpaint/sample_capture.h"
#include "lightpaint/starburst.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

namespace {

const char* kPrepareHelp =
    "usage: timelight lightpaint prepare VIDEO... -o CAPTURE_DIR [--ambient-frames N] [--color-space CS] [--quiet]\n\n"
    "Prepares a light-painting capture: linearizes the frames (a gamma fit), measures the ambient light\n"
    "from the frames before the light appears (or the first N with --ambient-frames), tracks the light,\n"
    "removes it from every frame (a guided Poisson fill) and writes the lighting images, their light\n"
    "positions, passes and person sides into CAPTURE_DIR (a bundle a project's \"capture\": {\"bundle\": ...}\n"
    "can name). Several videos make one bundle of depth layers (3D light sculpting), one video per layer.\n"
    "CAPTURE_DIR appears only when complete; Ctrl+C leaves nothing behind.";

const ModeRegistrar kRegistrar(ModeInfo{
    "lightpaint",
    "light painting: strokes drawn with the light of a captured video (a long exposure or an animation)",
    renderLightpaint,
    makeLightpaintDemo,
    {ModeCommand{"prepare", "VIDEO... -o CAPTURE_DIR [--ambient-frames N] [--color-space CS] [--quiet]", kPrepareHelp, prepareCommand}},
    "/capture/videos/0",
    lightpaintDocumentSchema,
    [](const LoadedDocument& doc) { return !doc.root.contains("animation") || doc.root["animation"].is_null(); },
    0.0,  // no proxy: the preview is incremental
    [] { return std::make_unique<LightpaintPreview>(); }});

std::vector<std::string> videoPaths(const LoadedDocument& doc, const LightpaintDocument& d) {
    std::vector<std::string> v;
    for (const MediaRef& m : d.capture.videos) v.push_back(doc.resolve(m.path));
    return v;
}

PrepareParams paramsFor(const LightpaintDocument& d) {
    PrepareParams p = d.capture.prepare;
    if (!p.colorSpace && !d.capture.videos.empty() && d.capture.videos[0].colorSpace)
        p.colorSpace = d.capture.videos[0].colorSpace;
    return p;
}

}  // namespace

CacheKey captureCacheKey(const LoadedDocument& doc, const LightpaintDocument& d) {
    CacheKey key;
    key.add(std::string_view(prepareKeyText(videoPaths(doc, d), paramsFor(d))));
    return key;
}

Expected<std::shared_ptr<CaptureBundle>> captureFor(const LoadedDocument& doc, const LightpaintDocument& d,
                                                    bool noPrepare, Progress& progress) {
    if (d.capture.bundle) {
        auto b = CaptureBundle::open(doc.resolve(*d.capture.bundle));
        if (!b) return b.error();
        return *b;
    }
    const std::vector<std::string> videos = videoPaths(doc, d);
    for (std::size_t i = 0; i < videos.size(); ++i)
        if (Status s = checkRegularFile(videos[i]); !s)
            return doc.at("/capture/videos/" + std::to_string(i) + "/path").error("names a file that cannot be read: " + s.error().message);
    const PrepareParams params = paramsFor(d);
    const CacheKey key = captureCacheKey(doc, d);
    const fs::path cache = documentCacheFolder(doc);
    if (auto found = findCacheEntry(cache, kCaptureCacheKind, key)) {
        auto b = CaptureBundle::open(*found);
        if (b) return *b;
        // A damaged or older entry: rebuilt below.
    }
    // The preparation depends on the videos and the parameters alone: another project beside
    // this one (a Save As copy, a second painting on the same capture) may have made it. It
    // becomes this project's entry too (hard links), so either project's cache can go.
    if (auto other = findCacheEntryBeside(cache, kCaptureCacheKind, key)) {
        if (auto adopted = adoptCacheEntry(*other, cache)) {
            auto b = CaptureBundle::open(*adopted);
            if (b) return *b;
        }
    }
    if (noPrepare) {
        std::string cmd = "timelight lightpaint prepare";
        for (const auto& v : videos) cmd += " " + v;
        return Error::badInput(quoted(doc.path) + ": the capture is not prepared (--no-prepare); run `" + cmd +
                               " -o DIR` and set \"capture\": {\"bundle\": \"DIR\"}, or render without --no-prepare.");
    }
    auto writer = CacheEntryWriter::begin(cache, kCaptureCacheKind, key);
    if (!writer) return writer.error();
    if (Status s = prepareCapture(videos, params, writer->dir(), progress); !s) return s.error();
    auto entry = writer->commit({{"videos", videos}});
    if (!entry) return entry.error();
    auto b = CaptureBundle::open(*entry);
    if (!b) return b.error();
    return *b;
}

namespace {

/// acc += the coefficients' images, on the GPU when there is a context.
Status sumInto(gpu::Context* context, const CaptureBundle& bundle, const Coefficients& c, ImageView acc) {
    return context ? accumulateGpu(*context, bundle, c, acc) : accumulate(bundle, c, acc);
}

}  // namespace

Painting::Painting(std::shared_ptr<const Relighter> r, gpu::Context* context)
    : m_relighter(std::move(r)), m_context(context), m_total(m_relighter->width()) {
    m_acc = Image(m_relighter->width(), m_relighter->height(), 3, PixelType::Float);
    m_trail = Image(m_relighter->width(), m_relighter->height(), 3, PixelType::Float);
}

Painting Painting::clone() const {
    Painting p(m_relighter, m_context);
    p.m_acc = m_acc.clone();
    p.m_trail = m_trail.clone();
    p.m_total = m_total;
    return p;
}

Coefficients Painting::coefficients(std::span<const LightSample> samples) const {
    Coefficients c(m_relighter->width());
    for (const LightSample& s : samples) m_relighter->addLight(s.position, s.depth, s.emission, c);
    return c;
}

Status Painting::add(std::span<const LightSample> samples, bool withTrail) {
    Coefficients c = coefficients(samples);
    if (Status s = sumInto(m_context, m_relighter->bundle(), c, m_acc.view()); !s) return s;
    m_total.add(c);
    if (withTrail) drawTrail(samples, m_trail.view());
    return {};
}

Status Painting::remove(std::span<const LightSample> samples) {
    Coefficients c(m_relighter->width());
    for (const LightSample& s : samples) m_relighter->addLight(s.position, s.depth, -s.emission, c);
    if (Status s = sumInto(m_context, m_relighter->bundle(), c, m_acc.view()); !s) return s;
    m_total.add(c);
    return {};  // the trail image is redrawn by whoever keeps the strokes (it is a max, not a sum)
}

Status Painting::add(const std::vector<std::vector<LightSample>>& strokes) {
    Coefficients c(m_relighter->width());
    for (const auto& g : strokes)
        for (const LightSample& s : g) m_relighter->addLight(s.position, s.depth, s.emission, c);
    if (Status s = sumInto(m_context, m_relighter->bundle(), c, m_acc.view()); !s) return s;
    m_total.add(c);
    for (const auto& g : strokes) drawTrail(g, m_trail.view());
    return {};
}

Image Painting::compose(float exposure, float ambient, const Starburst& flare) const {
    const Image& A = m_relighter->bundle().ambient();
    Image out = Image::uninitialized({m_acc.width(), m_acc.height(), 3, PixelType::Float});
    const bool flared = flare.enabled && flare.strength > 0;
    const float k = flared ? 1.0f : exposure;  // with a flare, the exposure comes after it
    parallelFor(out.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* a = A.row<float>(y);
            const float* l = m_acc.row<float>(y);
            const float* t = m_trail.row<float>(y);
            float* o = out.row<float>(y);
            for (int x = 0; x < out.width() * 3; ++x) o[x] = k * (ambient * a[x] + l[x] + t[x]);
        }
    });
    if (flared) {
        addStarburst(m_trail.view(), flare, out.view());
        if (exposure != 1.0f)
            for (int y = 0; y < out.height(); ++y)
                for (int x = 0; x < out.width() * 3; ++x) out.row<float>(y)[x] *= exposure;
    }
    return out;
}

Status checkInsideFrame(const LoadedDocument& doc, const LightpaintDocument& d, int w, int h) {
    for (std::size_t i = 0; i < d.strokes.size(); ++i)
        for (std::size_t k = 0; k < d.strokes[i].points.size(); ++k) {
            const ControlPoint& p = d.strokes[i].points[k];
            if (p.x < 0 || p.y < 0 || p.x > w || p.y > h) {
                char buf[128];
                std::snprintf(buf, sizeof buf, "is at (%g, %g), outside the %dx%d frame of the capture.", p.x, p.y, w, h);
                return doc.at("/strokes/" + std::to_string(i) + "/points/" + std::to_string(k)).error(buf);
            }
        }
    return {};
}

namespace {

Expected<std::vector<std::vector<LightSample>>> staticSamples(const LoadedDocument& doc, const LightpaintDocument& d,
                                                              int w, int h, ImageView trail) {
    std::vector<std::vector<LightSample>> all;
    for (const Stroke& s : d.strokes) {
        if (d.animation && d.animation->stroke == s.id) continue;  // the animated path is drawn per frame
        all.push_back(sampleStroke(s));
    }
    for (std::size_t i = 0; i < d.drawings.size(); ++i) {
        auto v = drawingLights(doc, d, i, w, h, trail);
        if (!v) return v.error();
        all.push_back(std::move(*v));  // thickness 0: no trail of its own (the drawing is its image)
    }
    return all;
}

}  // namespace

Expected<std::vector<LightSample>> drawingLights(const LoadedDocument& doc, const LightpaintDocument& d, std::size_t i,
                                                 int w, int h, ImageView trail) {
    const std::string path = doc.resolve(d.drawings[i].path);
    if (Status s = checkRegularFile(path); !s)
        return doc.at("/drawings/" + std::to_string(i) + "/path").error("names a file that cannot be read: " + s.error().message);
    return sampleDrawing(d.drawings[i], path, w, h, trail);
}

Status renderLightpaint(const RenderJob& job, Progress& progress) {
    auto doc = readLightpaintDocument(job.document);
    if (!doc) return doc.error();
    const LightpaintDocument& d = *doc;
    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    if (*kind != OutputKind::Still && !d.animation)
        return Error::usage(quoted(job.document.path) + " has no \"animation\"; render it to a still image (.png .exr ...).");
    auto bundle = captureFor(job.document, d, job.options.noPrepare, progress);
    if (!bundle) return bundle.error();
    const int w = (*bundle)->width(), h = (*bundle)->height();
    if (Status s = checkInsideFrame(job.document, d, w, h); !s) return s;
    auto relighter = Relighter::create(*bundle, d.relight);
    if (!relighter) return relighter.error();

    auto choice = gpu::parseGpuChoice(job.options.gpu);
    if (!choice) return choice.error();
    auto context = gpu::acquire(*choice, !job.options.quiet);
    if (!context) return context.error();

    Painting painting(*relighter, *context);
    auto samples = staticSamples(job.document, d, w, h, painting.trail().view());
    if (!samples) return samples.error();
    if (Status s = painting.add(*samples); !s) return s;

    if (!d.animation) {
        auto sink = openSink(job.document, job.output, w, h, 24.0);
        if (!sink) return sink.error();
        Image out = painting.compose(d.exposure, d.ambient, d.starburst);
        if (Status s = (*sink)->write(0, out.view()); !s) return s;
        progress.step("lightpaint", 1, 1);
        return (*sink)->finish();
    }

    const Animation& a = *d.animation;
    const Stroke* stroke = nullptr;
    for (const Stroke& s : d.strokes)
        if (s.id == a.stroke) stroke = &s;
    auto frames = outputFrameRange(job, *kind == OutputKind::Still, a.frames, a.frames - 1);
    if (!frames) return frames.error();
    const FrameRange range = *frames;
    auto progressAt = [&](int f) {
        if (a.progress.empty()) return static_cast<float>(f) / a.frames;
        return a.progress.evaluate(f);
    };
    auto sink = openSink(job.document, job.output, w, h, a.fps);
    if (!sink) return sink.error();
    // Accumulating: frames before the range are summed first so a chunk equals a full render.
    const int start = a.output == AnimationOutput::Accumulate ? 0 : range.first;
    for (int f = start; f <= range.last; ++f) {
        auto seg = sampleStrokeRange(*stroke, progressAt(f), progressAt(f + 1), a.samplesPerFrame);
        if (a.output == AnimationOutput::Accumulate) {
            if (Status s = painting.add(seg); !s) return s;
            if (f < range.first) continue;
            Image out = painting.compose(d.exposure, d.ambient, d.starburst);
            if (Status s = (*sink)->write(f, out.view()); !s) return s;
        } else {
            Painting frame = painting.clone();  // the static strokes, plus this frame's light
            if (Status s = frame.add(seg); !s) return s;
            Image out = frame.compose(d.exposure, d.ambient, d.starburst);
            if (Status s = (*sink)->write(f, out.view()); !s) return s;
        }
        if (!progress.step("lightpaint", f - start + 1, range.last - start + 1)) return Error::cancelled();
    }
    return (*sink)->finish();
}

Status prepareCommand(const std::vector<std::string>& args, Progress& progress) {
    std::vector<std::string> videos;
    std::string out;
    PrepareParams p;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "-o" || a == "--output") {
            if (i + 1 >= args.size()) return Error::usage("-o needs a folder.");
            out = args[++i];
        } else if (a == "--ambient-frames") {
            if (i + 1 >= args.size()) return Error::usage("--ambient-frames needs a number.");
            try {
                std::size_t used = 0;
                const int n = std::stoi(args[++i], &used);
                if (used != args[i].size() || n < 1) throw std::invalid_argument("");
                p.ambientFrames = n;
            } catch (...) {
                return Error::usage("--ambient-frames needs a whole number ≥ 1, not '" + args[i] + "'.");
            }
        } else if (a == "--color-space") {
            if (i + 1 >= args.size()) return Error::usage("--color-space needs a name.");
            auto cs = parseColorSpace(args[++i]);
            if (!cs) return Error::usage("unknown colour space '" + args[i] + "'.");
            p.colorSpace = *cs;
        } else if (a == "--quiet") {
            // The command line's progress bar is chosen by the caller; nothing to do here.
        } else if (!a.empty() && a[0] == '-') {
            return Error::usage("unknown option '" + a + "'.");
        } else {
            videos.push_back(a);
        }
    }
    if (videos.empty()) return Error::usage("give at least one capture video.");
    if (out.empty()) return Error::usage("-o CAPTURE_DIR is required.");
    for (const std::string& v : videos)
        if (Status s = checkRegularFile(v); !s) return s;
    return exportCapture(videos, p, out, progress);
}

Expected<std::vector<DemoProject>> makeLightpaintDemo(const fs::path& folder, Progress& progress) {
    SampleCaptureParams p;
    p.width = 480;
    p.height = 270;
    p.passFrames = 56;
    std::error_code ec;
    fs::create_directories(folder / "media", ec);
    if (ec) return Error::badInput(quoted(folder.string()) + ": could not create the folder (" + ec.message() + ").");
    const std::string video = (folder / "media" / "lightpaint-capture.mkv").string();
    if (!fs::exists(video))
        if (Status s = writeSampleCapture(p, video); !s) return s.error();
    progress.step("demo capture", 1, 1);
    nlohmann::json capture = {{"videos", {{{"path", "media/lightpaint-capture.mkv"}, {"color_space", "gamma2.2"}}}}};
    // Intensities in frames of exposure per sample: ~200 samples of 0.01 add two frames' light.
    auto point = [](float x, float y, std::vector<float> c, float thick = 3.0f, float intensity = 0.01f) {
        return nlohmann::json{{"x", x}, {"y", y}, {"color", c}, {"intensity", intensity}, {"thickness", thick}};
    };
    nlohmann::json still = {
        {"capture", capture},
        {"exposure", 1.0},
        {"strokes",
         {{{"id", "wave"},
           {"kind", "spline"},
           {"spacing_px", 2.0},
           {"points",
            {point(60, 150, {1.0f, 0.35f, 0.1f}), point(160, 80, {1.0f, 0.8f, 0.2f}), point(260, 160, {0.3f, 1.0f, 0.4f}),
             point(360, 90, {0.2f, 0.5f, 1.0f}), point(430, 140, {0.8f, 0.3f, 1.0f})}}},
          {{"id", "line"},
           {"points", {point(80, 200, {1, 1, 1}, 2.0f), point(400, 205, {1, 1, 1}, 2.0f)}},
           {"spacing_px", 3.0}}}},
        {"starburst", {{"enabled", true}, {"blades", 6}, {"size_px", 32}, {"strength", 3.0}}}};
    nlohmann::json anim = {
        {"capture", capture},
        {"strokes",
         {{{"id", "path"},
           {"kind", "spline"},
           {"points", {point(60, 120, {1.0f, 0.6f, 0.2f}, 3.0f, 0.15f), point(240, 70, {1.0f, 0.6f, 0.2f}, 3.0f, 0.15f),
                       point(420, 130, {1.0f, 0.6f, 0.2f}, 3.0f, 0.15f)}}}}},
        {"animation", {{"stroke", "path"}, {"frames", 24}, {"fps", 24}, {"output", "accumulate"}, {"samples_per_frame", 8}}}};
    const std::string a = (folder / "lightpaint-still.json").string(), b = (folder / "lightpaint-animation.json").string();
    if (Status s = saveDocument(a, "lightpaint", still); !s) return s.error();
    if (Status s = saveDocument(b, "lightpaint", anim); !s) return s.error();
    return std::vector<DemoProject>{{a, "lightpaint-still.png"}, {b, "lightpaint-animation.mp4"}};
}

}  // namespace tl::lightpaint
