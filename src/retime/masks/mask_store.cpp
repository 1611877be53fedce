#include "retime/masks/mask_store.h"

#include <cstdio>

#include "core/color/transfer.h"
#include "core/geometry/raster.h"
#include "core/io/atomic_file.h"
#include "core/io/image_io.h"
#include "core/io/regular_file.h"

namespace tl::retime {

namespace fs = std::filesystem;

Expected<std::unique_ptr<RetimeClip>> RetimeClip::open(const LoadedDocument& doc, const RetimeDocument& d) {
    auto clip = std::unique_ptr<RetimeClip>(new RetimeClip);
    clip->m_path = doc.resolve(d.input.path);
    auto src = openFrameSource(clip->m_path);
    if (!src) return src.error();
    clip->m_source = std::move(*src);
    clip->m_cs = d.input.effectiveColorSpace();
    if (clip->m_source->info().channels < 3)
        return doc.at("/input").error("names " + quoted(d.input.path) + ", which has " +
                                      std::to_string(clip->m_source->info().channels) +
                                      " channels; retime needs colour (3 or 4 channels).");
    return clip;
}

Expected<FramePtr> RetimeClip::frame(int i) {
    i = std::clamp(i, 0, info().frameCount - 1);
    return linearFrame(*m_source, i, m_cs, PixelType::Float);
}

// The id is the user's text: encoded, it names one folder inside the cache whatever it holds.
std::string maskKind(std::string_view objectId) { return "retime-masks-" + pathSafeName(objectId); }

int objectLastFrame(const RetimeObject& o, int frameCount) {
    return std::min(frameCount - 1, o.endFrame.value_or(frameCount - 1));
}

namespace {

/// The key of everything but the corrections and lassos: masks with the same base key agree up to
/// the first frame whose corrections differ.
CacheKey baseKey(const RetimeClip& clip, const RetimeDocument& d, const RetimeObject& o) {
    CacheKey k;
    k.add(std::string_view("retime-masks/1"));
    k.add(clip.id());
    k.addMedia(clip.path());
    k.add(std::int64_t(clip.info().width)).add(std::int64_t(clip.info().height)).add(std::int64_t(clip.info().frameCount));
    k.add(std::string_view(colorSpaceName(clip.colorSpace())));
    nlohmann::json sel = {{"start", o.startFrame}, {"last", objectLastFrame(o, clip.info().frameCount)}, {"rect", o.rect},
                          {"scribbles", nlohmann::json::array()}};
    for (const Stroke& s : o.scribbles) sel["scribbles"].push_back(writeFields(s));
    k.addJson(sel);
    k.addJson(writeFields(d.propagation));
    return k;
}

/// The object's corrections and lassos as the manifest keeps them.
nlohmann::json correctionsJson(const RetimeObject& o) {
    nlohmann::json c = nlohmann::json::array(), l = nlohmann::json::array();
    for (const Correction& x : o.corrections) c.push_back(writeFields(x));
    for (const Lasso& x : o.lassos) l.push_back(writeFields(x));
    // Through text, as the manifest gives them back, so that the two compare equal.
    return nlohmann::json::parse(nlohmann::json{{"corrections", c}, {"lassos", l}}.dump());
}

/// What of `corrections` (correctionsJson) applies to frame f, in the order it is applied.
nlohmann::json appliedAt(const nlohmann::json& corrections, int f) {
    nlohmann::json out = nlohmann::json::array();
    for (const nlohmann::json& c : corrections.value("corrections", nlohmann::json::array()))
        if (c.value("frame", -1) == f) out.push_back(c);
    for (const nlohmann::json& l : corrections.value("lassos", nlohmann::json::array())) {
        const nlohmann::json keys = l.value("keys", nlohmann::json::array());
        if (keys.empty() || f < keys.front().value("frame", 0) || f > keys.back().value("frame", 0)) continue;
        out.push_back(l);
    }
    return out;
}

}  // namespace

CacheKey maskKey(const RetimeClip& clip, const RetimeDocument& d, const RetimeObject& o) {
    CacheKey k = baseKey(clip, d, o);
    k.addJson(correctionsJson(o));
    return k;
}

bool applyCorrections(const RetimeObject& o, int f, ImageView mask, bool feedBackOnly) {
    bool any = false;
    const int w = mask.width(), h = mask.height();
    for (const Correction& c : o.corrections) {
        if (c.frame != f || c.feedBack != feedBackOnly) continue;
        const auto pts = toVec2(c.stroke.points);
        std::vector<glm::vec2> line = pts;
        if (line.size() == 1) line.push_back(line[0] + glm::vec2(0.01f, 0.0f));
        Image m = strokeMask(w, h, line, c.stroke.width, PixelType::U8);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (m.at<std::uint8_t>(x, y) >= 128) mask.at<std::uint8_t>(x, y) = c.stroke.erase ? 0 : 255;
        any = true;
    }
    for (const Lasso& l : o.lassos) {
        if (l.feedBack != feedBackOnly) continue;
        const auto poly = lassoAt(l.keys, f);
        if (poly.size() < 3) continue;
        Image m = lassoMask(w, h, poly, FillRule::NonZero, PixelType::U8);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (m.at<std::uint8_t>(x, y) >= 128) mask.at<std::uint8_t>(x, y) = l.erase ? 0 : 255;
        any = true;
    }
    return any;
}

namespace {

std::string maskFileName(int f) {
    char b[32];
    std::snprintf(b, sizeof b, "%06d.png", f);
    return b;
}

/// The propagator's state after frame f (MaskPropagator::saveState).
std::string stateFileName(int f) {
    char b[32];
    std::snprintf(b, sizeof b, "state-%06d.zst", f);
    return b;
}

/// Where an object's older masks stop being valid: their entry was made from the same clip,
/// settings and first-frame selection, kept the propagation's state per frame, and nothing
/// applied to a frame before `from` has changed since.
struct ResumePoint {
    fs::path entry;
    int from = 0;
};
std::optional<ResumePoint> resumePoint(const fs::path& cacheFolder, const RetimeClip& clip, const RetimeDocument& d,
                                       const RetimeObject& o) {
    const auto entry = findCacheEntryOfKind(cacheFolder, maskKind(o));
    if (!entry) return std::nullopt;
    auto manifest = readCacheManifest(*entry);
    if (!manifest || !manifest->is_object()) return std::nullopt;
    const nlohmann::json info = manifest->value("info", nlohmann::json::object());
    const nlohmann::json resume = info.is_object() ? info.value("resume", nlohmann::json()) : nlohmann::json();
    if (!resume.is_object() || resume.value("base", "") != baseKey(clip, d, o).hex()) return std::nullopt;
    const nlohmann::json before = resume.value("corrections", nlohmann::json::object()), now = correctionsJson(o);
    const int first = o.startFrame, last = objectLastFrame(o, clip.info().frameCount);
    int from = first;
    while (from <= last && appliedAt(before, from) == appliedAt(now, from)) ++from;
    return ResumePoint{*entry, from};
}

std::vector<vision::Scribble> scribblesOf(const RetimeObject& o) {
    std::vector<vision::Scribble> out;
    for (const Stroke& s : o.scribbles)
        out.push_back({toVec2(s.points), s.width, s.erase ? vision::ScribbleLabel::Background : vision::ScribbleLabel::Foreground});
    return out;
}

}  // namespace

Status propagateObject(RetimeClip& clip, const RetimeDocument& d, const RetimeObject& o, const fs::path& cacheFolder,
                       Progress& progress, Reuse reuse, const FrameReady& ready) {
    const int n = clip.info().frameCount;
    const int first = o.startFrame, last = objectLastFrame(o, n);
    if (first >= n) return Error::badInput("retime: object \"" + o.id + "\" starts at frame " + std::to_string(first) +
                                           "; the clip has " + std::to_string(n) + " frames.");
    const std::optional<ResumePoint> resume =
        reuse == Reuse::EarlierFrames ? resumePoint(cacheFolder, clip, d, o) : std::nullopt;
    auto writer = CacheEntryWriter::begin(cacheFolder, maskKind(o), maskKey(clip, d, o));
    if (!writer) return writer.error();
    const std::string stage = "segment " + o.id;
    auto prop = makeFlowPropagator(d.propagation);
    bool statesKept = true;

    // The frames before the first changed one come from the older entry, and the propagation
    // goes on from its state after them.
    int from = first;
    if (resume && resume->from > first) {
        auto before = clip.frame(resume->from - 1);
        if (!before) return before.error();
        auto state = readRegularFile((resume->entry / stateFileName(resume->from - 1)).string(), 1ull << 30,
                                     "the saved propagation state is too large");
        if (state && prop->restoreState((*before)->view(), std::vector<std::uint8_t>(state->begin(), state->end()))) {
            for (int f = first; f < resume->from; ++f) {
                if (Status s = writer->take(resume->entry / maskFileName(f), maskFileName(f)); !s) return s;
                if (Status s = writer->take(resume->entry / stateFileName(f), stateFileName(f)); !s) return s;
                if (ready) ready(writer->dir() / maskFileName(f), f);
                if (!progress.step(stage, f - first + 1, last - first + 1)) return Error::cancelled();
            }
            from = resume->from;
        } else {
            prop = makeFlowPropagator(d.propagation);  // a damaged state: propagate from the start
        }
    }

    SilentProgress inner;
    Image mask;
    if (from == first) {
        auto f0 = clip.frame(first);
        if (!f0) return f0.error();
        const PixelRect rect{o.rect[0], o.rect[1], o.rect[0] + o.rect[2], o.rect[1] + o.rect[3]};
        auto m0 = segmentFirstFrame((*f0)->view(), rect, scribblesOf(o), d.propagation, inner);
        if (!m0) {
            if (m0.error().kind == ErrorKind::Cancelled) return m0.error();
            return Error::badInput("retime: object \"" + o.id + "\" could not be segmented on frame " + std::to_string(first) +
                                   " (" + m0.error().message + ").");
        }
        mask = std::move(*m0);
        applyCorrections(o, first, mask.view(), true);
        if (Status s = prop->start((*f0)->view(), mask.view()); !s) return s;
    }
    for (int f = from; f <= last; ++f) {
        if (f > first) {
            auto frame = clip.frame(f);
            if (!frame) return frame.error();
            auto m = prop->next((*frame)->view(), inner);
            if (!m) return m.error();
            mask = std::move(*m);
            if (applyCorrections(o, f, mask.view(), true)) prop->correct(mask.view());
        }
        // The propagation carries the tight mask; the stored one takes the object's edge along.
        // Every correction is applied after the spread, so that an erased stroke stays erased.
        Image stored = spreadMask(mask.view(), d.propagation.edgeSpreadPx);
        applyCorrections(o, f, stored.view(), true);
        applyCorrections(o, f, stored.view(), false);
        if (Status s = writeImage((writer->dir() / maskFileName(f)).string(), stored); !s) return s;
        if (statesKept) {
            const std::vector<std::uint8_t> state = prop->saveState();
            statesKept = !state.empty();
            if (statesKept)
                if (Status s = writeFileAtomically((writer->dir() / stateFileName(f)).string(),
                                                   std::string_view(reinterpret_cast<const char*>(state.data()), state.size()));
                    !s)
                    return s;
        }
        if (ready) ready(writer->dir() / maskFileName(f), f);
        if (!progress.step(stage, f - first + 1, last - first + 1) || inner.cancelled()) return Error::cancelled();
    }
    nlohmann::json info = {{"object", o.id}, {"first", first}, {"last", last}};
    if (statesKept) info["resume"] = {{"base", baseKey(clip, d, o).hex()}, {"corrections", correctionsJson(o)}};
    auto done = writer->commit(info);
    if (!done) return done.error();
    return {};
}

Expected<int> segmentObjects(const LoadedDocument& doc, const RetimeDocument& d, RetimeClip& clip, bool force,
                             Progress& progress) {
    const fs::path cache = documentCacheFolder(doc);
    int count = 0;
    for (const RetimeObject& o : d.objects) {
        if (o.masks || !o.source.empty()) continue;
        if (!force && findCacheEntry(cache, maskKind(o), maskKey(clip, d, o))) continue;
        if (Status s = propagateObject(clip, d, o, cache, progress, force ? Reuse::Nothing : Reuse::EarlierFrames); !s)
            return s.error();
        ++count;
    }
    return count;
}

Expected<MaskSet> MaskSet::open(const LoadedDocument& doc, const RetimeDocument& d, RetimeClip& clip, bool noPrepare,
                                Progress& progress) {
    MaskSet set;
    set.m_width = clip.info().width;
    set.m_height = clip.info().height;
    set.m_empty = std::make_shared<const Image>(set.m_width, set.m_height, 1, PixelType::U8);
    const fs::path cache = documentCacheFolder(doc);
    const int n = clip.info().frameCount;
    std::vector<Source> own(d.objects.size());
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const RetimeObject& o = d.objects[i];
        if (!o.source.empty()) continue;
        Source& s = own[i];
        if (o.masks) {
            const std::string path = doc.resolve(o.masks->path);
            auto src = openFrameSource(path);
            if (!src) return src.error();
            if ((*src)->info().width != set.m_width || (*src)->info().height != set.m_height)
                return doc.at("/objects/" + std::to_string(i) + "/masks").error(
                    "names " + quoted(o.masks->path) + ", whose size differs from the clip's.");
            s.external = std::shared_ptr<FrameSource>(std::move(*src));
            s.first = 0;
            s.last = std::min(n, s.external->info().frameCount) - 1;
            s.cacheId = s.external->id() + "|retime-mask";
            continue;
        }
        auto entry = findCacheEntry(cache, maskKind(o), maskKey(clip, d, o));
        if (!entry) {
            if (noPrepare)
                return Error::badInput(quoted(doc.path) + ": the masks of object \"" + o.id +
                                       "\" are not in the project's cache (or were made for another clip or other "
                                       "settings); run `timelight retime segment " + doc.path + "` first.");
            if (Status st = propagateObject(clip, d, o, cache, progress); !st) return st.error();
            entry = findCacheEntry(cache, maskKind(o), maskKey(clip, d, o));
            if (!entry) return Error::internal("retime: the masks of \"" + o.id + "\" were written but cannot be found.");
        }
        s.entry = *entry;
        s.first = o.startFrame;
        s.last = objectLastFrame(o, n);
        // The key too: a re-segmentation with other corrections or settings writes the same
        // folder, and frames read before must not be served from the frame cache.
        s.cacheId = entry->string() + "|" + maskKey(clip, d, o).hex() + "|retime-mask";
    }
    set.m_sources.resize(d.objects.size());
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const int owner = d.objects[i].source.empty() ? int(i) : findObject(d, d.objects[i].source);
        set.m_sources[i] = own[owner];
    }
    return set;
}

Expected<FramePtr> MaskSet::mask(int o, int f) {
    const Source& s = m_sources[o];
    if (f < s.first || f > s.last) return m_empty;
    return FrameCache::global().getOrLoad(s.cacheId, f, [&]() -> Expected<Image> {
        Expected<Image> im = s.external ? s.external->read(f) : readImage((s.entry / maskFileName(f)).string());
        if (!im) return im.error();
        if (im->width() != m_width || im->height() != m_height)
            return Error::badInput("retime: a mask of frame " + std::to_string(f) + " has the wrong size.");
        Image out(m_width, m_height, 1, PixelType::U8);
        for (int y = 0; y < m_height; ++y)
            for (int x = 0; x < m_width; ++x) out.at<std::uint8_t>(x, y) = sampleAsFloat(im->view(), x, y, 0) >= 0.5f ? 255 : 0;
        return out;
    });
}

}  // namespace tl::retime
