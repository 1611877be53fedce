// The retime page's items (mode "retime"): the objects, each by its selection rectangle
// [x, y, w, h] in whole pixels on its start frame (each in a colour of its own); its scribbles on
// that frame (the brush: object, the erasing brush: background) and its corrections on other
// frames (the same brushes there: added to or removed from that frame's mask, fed back by
// default); its keyed lasso corrections (keys by input frame). Track (Ctrl+T, or the button)
// propagates the selected object's masks through the clip as a job; the timeline shows a strip
// per object of the frames that have masks and a strip of each frame's hole area; "Masks" tints
// each object's mask on the viewport, "Mismatches" shows the current frame's holes in red and the
// retimed objects' new places in green; the inspector shows the time-map curve; M drags a
// spatial shift keyed at the current frame.
#include <QPainter>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "app/editing/edit_model.h"
#include "app/editing/edit_session.h"
#include "app/project.h"
#include "app/editors/editors.h"
#include "app/editors/retime/mismatch_volume.h"
#include "app/editors/retime/time_map_editor.h"
#include "core/cache/disk_cache.h"
#include "core/io/image_io.h"
#include "retime/composite.h"
#include "retime/document.h"
#include "retime/drag.h"
#include "retime/masks/mask_store.h"
#include "retime/reconstruct/fill.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

namespace {

QColor objectColour(int index) {
    static const QColor palette[] = {QColor(255, 160, 50), QColor(70, 200, 255), QColor(255, 90, 200), QColor(120, 230, 100),
                                     QColor(170, 130, 255), QColor(240, 225, 80)};
    return palette[std::max(0, index) % 6];
}

/// Bumped when tracking made masks: what the pages know of the cache is looked up again.
std::atomic<int> g_generation{0};

/// Listeners of the page (EditorSpec::subscribe): called when tracking or the survey advanced.
std::mutex g_listenersMutex;
std::vector<std::function<void()>> g_listeners;
void notifyPages() {
    std::vector<std::function<void()>> copy;
    {
        std::lock_guard lock(g_listenersMutex);
        copy = g_listeners;
    }
    for (auto& f : copy) f();
}

/// Tracking in progress: per project and object id, how many of the object's frames are done.
struct Tracking {
    std::mutex mutex;
    std::map<std::string, std::pair<int, int>> done;  // "project\nid" → (first frame, frames done)
    // "project\nid" → input frame → its mask file in the entry being written, shown before the
    // entry is complete (a re-track after a correction: the corrected frame at once).
    std::map<std::string, std::map<int, std::filesystem::path>> fresh;
};
Tracking& tracking() {
    static Tracking t;
    return t;
}

/// The document read as the render reads it, its clip, and which objects have masks in the
/// project's cache, for the GUI thread (reopened when the document changes).
struct Engine {
    std::string key;
    std::optional<retime::RetimeDocument> d;
    std::unique_ptr<retime::RetimeClip> clip;
    std::vector<bool> masked;                  // per object: its masks are in the cache
    std::optional<retime::MaskSet> masks;      // every object's, when all are there
    std::optional<retime::MaskSet> someMasks;  // those of `someObjects`
    retime::RetimeDocument someDoc;            // the document with only the masked objects
    std::vector<int> someObjects;              // their indices in the document
    std::optional<std::chrono::steady_clock::time_point> checked;
    int generation = -1;
};

Engine& engineFor(const LoadedDocument& doc) {
    static Engine e;
    const std::string key = doc.path + "\n" + doc.folder.string() + "\n" + doc.root.dump();
    if (key != e.key) {
        e = Engine{};
        e.key = key;
        auto d = retime::readRetimeDocument(doc);
        if (!d) return e;
        e.d = std::move(*d);
        auto clip = retime::RetimeClip::open(doc, *e.d);
        if (!clip) return e;
        e.clip = std::move(*clip);
    }
    if (!e.d || !e.clip) return e;
    // Which objects have masks: looked up again (a few file checks: the clip's identity and the
    // cache entries) at most every 300 ms, or at once after tracking, since tracking and the
    // preview's render make them without an edit.
    const auto now = std::chrono::steady_clock::now();
    const int generation = g_generation.load();
    if (e.checked && now - *e.checked < std::chrono::milliseconds(300) && generation == e.generation) return e;
    e.checked = now;
    e.generation = generation;
    const std::filesystem::path cache = documentCacheFolder(doc);
    std::vector<bool> masked;
    for (const retime::RetimeObject& o : e.d->objects) {
        const retime::RetimeObject* owner = &o;
        for (const auto& x : e.d->objects)
            if (!o.source.empty() && x.id == o.source) owner = &x;
        masked.push_back(owner->masks.has_value() ||
                         findCacheEntry(cache, retime::maskKind(*owner), retime::maskKey(*e.clip, *e.d, *owner)).has_value());
    }
    if (masked == e.masked && (e.masks || e.someMasks || e.d->objects.empty())) return e;
    e.masked = masked;
    e.masks.reset();
    e.someMasks.reset();
    e.someObjects.clear();
    e.someDoc = *e.d;
    e.someDoc.objects.clear();
    bool all = true;
    for (std::size_t i = 0; i < e.d->objects.size(); ++i) {
        all = all && masked[i];
        if (masked[i] && e.d->objects[i].source.empty()) {
            e.someDoc.objects.push_back(e.d->objects[i]);
            e.someObjects.push_back(int(i));
        }
    }
    SilentProgress quiet;
    if (all)
        if (auto m = retime::MaskSet::open(doc, *e.d, *e.clip, true, quiet)) e.masks = std::move(*m);
    if (!e.someObjects.empty())
        if (auto m = retime::MaskSet::open(doc, e.someDoc, *e.clip, true, quiet)) e.someMasks = std::move(*m);
    return e;
}

/// The holes of every output frame, surveyed on a thread of its own for the timeline's strip
/// (areas as fractions of the frame), started again when the document changes.
class HoleSurvey {
public:
    ~HoleSurvey() { stop(); }
    /// The areas found so far for this document (NaN: not yet), starting a survey if needed.
    std::vector<float> areas(const LoadedDocument& doc, int frames) {
        const std::string key = doc.path + "\n" + std::to_string(frames) + "\n" + doc.root.dump();
        std::lock_guard lock(m_mutex);
        if (key != m_key) {
            m_stop = true;
            if (m_thread.joinable()) {
                m_mutex.unlock();
                m_thread.join();
                m_mutex.lock();
            }
            m_key = key;
            m_areas.assign(std::size_t(std::max(0, frames)), std::nanf(""));
            m_volume = VolumeSlices{};
            m_stop = false;
            m_thread = std::thread([this, doc, frames] { run(doc, frames); });
        }
        return m_areas;
    }
    void stop() {
        m_stop = true;
        if (m_thread.joinable()) m_thread.join();
    }

private:
    void run(LoadedDocument doc, int frames) {
        auto d = retime::readRetimeDocument(doc);
        if (!d) return;
        auto clip = retime::RetimeClip::open(doc, *d);
        if (!clip) return;
        SilentProgress quiet;
        auto masks = retime::MaskSet::open(doc, *d, **clip, true, quiet);  // never propagates here
        if (!masks) return;
        retime::RetimeScene scene(*d, **clip, *masks);
        retime::BackgroundAligner aligner(scene, d->staticCamera);
        if (!d->staticCamera) scene.setAligner(&aligner);
        const int w = (*clip)->info().width, h = (*clip)->info().height;
        const double pixels = double(w) * h;
        // The volume's slices: every frame at most 96 pixels wide.
        const int step = std::max(1, (w + 95) / 96);
        const int vw = (w + step - 1) / step, vh = (h + step - 1) / step;
        auto reduced = [&](const Image& m, auto&& on) {
            std::vector<std::uint8_t> out(std::size_t(vw) * std::size_t(vh), 0);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    if (on(m, x, y)) out[std::size_t(y / step) * std::size_t(vw) + std::size_t(x / step)] = 255;
            return out;
        };
        {
            std::lock_guard lock(m_mutex);
            m_volume = VolumeSlices{vw, vh, frames, std::vector<std::vector<std::uint8_t>>(std::size_t(frames)),
                                    std::vector<std::vector<std::vector<std::uint8_t>>>(d->objects.size(),
                                                                                        std::vector<std::vector<std::uint8_t>>(std::size_t(frames))),
                                    std::vector<bool>(std::size_t(frames), false)};
        }
        for (int t = 0; t < frames && !m_stop; ++t) {
            auto c = scene.mismatchSlice(t, -1, quiet);
            if (!c) return;
            long holes = 0;
            const Image& m = c->mismatch;
            for (int y = 0; y < m.height(); ++y) {
                const std::uint8_t* row = m.row<std::uint8_t>(y);
                for (int x = 0; x < m.width(); ++x) holes += row[x] > 127;
            }
            auto u8 = [](const Image& im, int x, int y) { return im.at<std::uint8_t>(x, y) > 127; };
            std::vector<std::uint8_t> holeSlice = reduced(m, u8);
            std::vector<std::vector<std::uint8_t>> objectSlices;
            for (int o = 0; o < int(d->objects.size()); ++o) {
                auto layer = scene.layer(o, t, quiet);
                if (!layer) return;
                const Image a = layer->alphaImage();
                objectSlices.push_back(reduced(a, [](const Image& im, int x, int y) { return im.at<float>(x, y) >= 0.5f; }));
            }
            {
                std::lock_guard lock(m_mutex);
                if (m_stop) return;
                m_areas[std::size_t(t)] = float(double(holes) / pixels);
                m_volume.holes[std::size_t(t)] = std::move(holeSlice);
                for (std::size_t o = 0; o < objectSlices.size(); ++o) m_volume.objects[o][std::size_t(t)] = std::move(objectSlices[o]);
                m_volume.ready[std::size_t(t)] = true;
            }
            if (t % 4 == 3 || t == frames - 1) notifyPages();
        }
    }

public:
    /// The volume's slices surveyed so far (a copy).
    std::shared_ptr<const VolumeSlices> volume() {
        std::lock_guard lock(m_mutex);
        return m_volume.frames > 0 ? std::make_shared<const VolumeSlices>(m_volume) : nullptr;
    }

private:
    std::mutex m_mutex;
    std::string m_key;
    std::vector<float> m_areas;
    VolumeSlices m_volume;
    std::atomic<bool> m_stop{false};
    std::thread m_thread;
};
HoleSurvey& holeSurvey() {
    static HoleSurvey s;
    return s;
}

/// A progress that also records how many frames of an object are done, for its strip.
class TrackingProgress : public Progress {
public:
    TrackingProgress(Progress& outer, std::string key, int first, int frames)
        : m_outer(outer), m_key(std::move(key)), m_first(first), m_frames(frames) {}

protected:
    void show(const std::string& stage, double fraction) override {
        {
            std::lock_guard lock(tracking().mutex);
            tracking().done[m_key] = {m_first, int(std::lround(fraction * m_frames))};
        }
        if (!m_outer.step(stage, fraction, 1.0)) cancel();
        notifyPages();
    }

private:
    Progress& m_outer;
    std::string m_key;
    int m_first, m_frames;
};

/// A correction of object `o` fed back: when the object was tracked, the edit runs Track after
/// itself, which propagates again from the first frame the correction changes.
void retrackIfTracked(DocumentEdit& e, const LoadedDocument& doc, int o) {
    const json objects = doc.root.value("objects", json::array());
    if (!objects.is_array() || o < 0 || o >= int(objects.size()) || !objects[std::size_t(o)].is_object()) return;
    if (findCacheEntryOfKind(documentCacheFolder(doc), retime::maskKind(objects[std::size_t(o)].value("id", ""))))
        e.thenRun = std::make_pair(QString("track"), ItemRef{"object", o, -1});
}

/// `keys` (objects with a time "t", in time order) with `key` put at its time, replacing a key
/// there: a shift or a time-map key set at a frame.
json withKeyAt(const json& keys, const json& key) {
    const double t = key.value("t", 0.0);
    json out = json::array();
    bool placed = false;
    for (const json& k : keys.is_array() ? keys : json::array()) {
        const double kt = k.value("t", 0.0);
        if (kt == t) continue;
        if (!placed && kt > t) out.push_back(key), placed = true;
        out.push_back(k);
    }
    if (!placed) out.push_back(key);
    return out;
}

/// The object shown at an image point on output frame t, or −1.
int objectAt(Engine& e, QPointF at, int t) {
    if (!e.d || !e.masks) return -1;
    retime::RetimeScene scene(*e.d, *e.clip, *e.masks);
    SilentProgress quiet;
    auto o = retime::objectAt(scene, t, int(at.x()), int(at.y()), quiet);
    return o ? *o : -1;
}

/// A brush stroke as the document stores it.
json strokeOf(const Gesture& g, bool erase) {
    return {{"points", pointsToJson(g.points)}, {"width", std::round(g.width * 1000) / 1000}, {"erase", erase}};
}

}  // namespace

void registerRetimeEditor() {
    EditorSpec spec;
    ItemKind object = rectKind("object", "Objects", "/objects", "rect", false, true, true);
    object.nameKey = "id";
    const auto boxCreate = object.create;
    // The box selects the object on the frame it was drawn on; ids stay unique.
    object.create = [boxCreate](const Gesture& g, double frame) {
        json o = boxCreate(g, frame);
        o["start_frame"] = int(std::lround(frame));
        return o;
    };
    object.colourIn = [](const json&, const ItemRef& r) { return objectColour(r.index); };
    // A duplicate shares the original's masks (`source`) and starts with its timing and place.
    object.duplicate = [](const json& original, const json& copy) {
        json d = {{"id", copy.value("id", "")}, {"source", original.value("source", "") != "" ? original["source"] : original.value("id", json(""))}};
        if (original.contains("name") && original["name"].is_string() && !original["name"].get<std::string>().empty())
            d["name"] = original["name"].get<std::string>() + " (copy)";
        for (const char* key : {"time_map", "sampling", "shift", "shutter"})
            if (original.contains(key)) d[key] = original[key];
        return d;
    };
    // The rectangle is where the object was selected: drawn on its start frame only.
    const auto boxGeometry = object.geometry;
    object.geometry = [boxGeometry](const json& o, double frame) {
        if (o.is_object() && int(std::lround(frame)) != o.value("start_frame", 0)) return Geometry{};
        return boxGeometry(o, frame);
    };
    spec.kinds.push_back(object);

    ItemKind scribble = pointListKind("scribble", "Scribbles", "/objects/*/scribbles", "points", "width");
    scribble.colour = [](const json& s) { return s.is_object() && s.value("erase", false) ? QColor(255, 90, 90) : QColor(90, 220, 120); };
    spec.kinds.push_back(scribble);
    // A correction is drawn on its own frame only.
    ItemKind correction;
    correction.id = "correction";
    correction.title = "Corrections";
    correction.pointer = "/objects/*/corrections";
    correction.geometry = [](const json& c, double frame) {
        Geometry g;
        if (!c.is_object() || int(std::lround(frame)) != c.value("frame", -1)) return g;
        const json s = c.value("stroke", json::object());
        g.points = pointsFromJson(s.value("points", json::array()));
        g.width = s.value("width", 8.0);
        return g;
    };
    correction.setGeometry = [](json& c, const Geometry& g, double) {
        c["stroke"]["points"] = pointsToJson(g.points);
        if (g.width > 0) c["stroke"]["width"] = g.width;
    };
    correction.create = [](const Gesture& g, double frame) {
        return json{{"frame", int(std::lround(frame))}, {"stroke", strokeOf(g, false)}, {"feed_back", true}};
    };
    correction.colour = [](const json& c) {
        return c.is_object() && c.value("stroke", json::object()).value("erase", false) ? QColor(255, 90, 90) : QColor(90, 220, 120);
    };
    spec.kinds.push_back(correction);
    const ItemKind lassoKind = keyedShapeKind("lasso", "Lassos", "/objects/*/lassos", Shape::Polygon, "keys", "frame", "points", "");
    spec.kinds.push_back(lassoKind);

    // B / E: on the object's start frame a scribble of its selection; on any other frame a
    // correction of that frame's mask (fed back onwards by default).
    auto brush = [](bool erase) {
        return [erase](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
            const json objects = doc.root.value("objects", json::array());
            const int n = objects.is_array() ? int(objects.size()) : 0;
            const int o = g.parent >= 0 && g.parent < n ? g.parent : n == 1 ? 0 : -1;
            if (o < 0) return Error::badInput(n == 0 ? "Draw the object's rectangle (R) first" : "Select the object to correct first");
            const int frame = int(std::lround(g.time));
            const json& obj = objects[std::size_t(o)];
            DocumentEdit e;
            const std::string base = "/objects/" + std::to_string(o);
            if (frame == obj.value("start_frame", 0)) {
                json list = obj.value("scribbles", json::array());
                list.push_back(strokeOf(g, erase));
                e.values.push_back({base + "/scribbles", list});
                e.text = erase ? "Background scribble" : "Object scribble";
                e.select = ItemRef{"scribble", int(list.size()) - 1, o};
            } else {
                json list = obj.value("corrections", json::array());
                list.push_back({{"frame", frame}, {"stroke", strokeOf(g, erase)}, {"feed_back", true}});
                e.values.push_back({base + "/corrections", list});
                e.text = erase ? "Correction: remove" : "Correction: add";
                e.select = ItemRef{"correction", int(list.size()) - 1, o};
                retrackIfTracked(e, doc, o);
            }
            return e;
        };
    };
    ToolBinding box{ToolId::Rectangle, "object", json::object(), "Drag a box around the object on this frame"};
    // A new object: its box in whole pixels on this frame, and an id no other object has.
    box.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const QRectF r = QRectF(g.points.front(), g.points.back()).normalized();
        const int x0 = int(std::lround(r.left())), y0 = int(std::lround(r.top()));
        const int w = int(std::lround(r.right())) - x0, h = int(std::lround(r.bottom())) - y0;
        if (w < 1 || h < 1) return Error::badInput("The box is too small");
        json list = doc.root.value("objects", json::array());
        std::set<std::string> ids;
        for (const json& o : list)
            if (o.is_object()) ids.insert(o.value("id", ""));
        int n = 1;
        while (ids.count("obj" + std::to_string(n))) ++n;
        list.push_back({{"id", "obj" + std::to_string(n)}, {"start_frame", int(std::lround(g.time))}, {"rect", {x0, y0, w, h}}});
        DocumentEdit e;
        e.values.push_back({"/objects", list});
        e.text = "New object";
        e.select = ItemRef{"object", int(list.size()) - 1, -1};
        return e;
    };
    ToolBinding add{ToolId::Brush, "scribble", json::object(), "Drag over the object (on another frame: a correction)"};
    add.edit = brush(false);
    ToolBinding remove{ToolId::Erase, "scribble", json::object(), "Drag over background near the object (on another frame: a correction)"};
    remove.edit = brush(true);
    ToolBinding lasso{ToolId::Lasso, "lasso", json::object(), "Drag around a correction of the selected object's mask"};
    // Q: a keyed lasso of the selected object (fed back: a tracked object is tracked again).
    lasso.edit = [lassoKind](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const json objects = doc.root.value("objects", json::array());
        const int n = objects.is_array() ? int(objects.size()) : 0;
        const int o = g.parent >= 0 && g.parent < n ? g.parent : n == 1 ? 0 : -1;
        if (o < 0) return Error::badInput(n == 0 ? "Draw the object's rectangle (R) first" : "Select the object to correct first");
        json list = objects[std::size_t(o)].value("lassos", json::array());
        list.push_back(lassoKind.create(g, g.time));
        DocumentEdit e;
        e.values.push_back({"/objects/" + std::to_string(o) + "/lassos", list});
        e.text = "Lasso";
        e.select = ItemRef{"lasso", int(list.size()) - 1, o};
        retrackIfTracked(e, doc, o);
        return e;
    };
    // M: a spatial shift of the selected object, keyed at this frame.
    ToolBinding move{ToolId::Line, "object", json::object(), "Drag the selected object to a new place (its shift, keyed at this frame)"};
    move.name = "shift";
    move.title = "Shift";
    move.key = 'M';
    move.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const json objects = doc.root.value("objects", json::array());
        const int n = objects.is_array() ? int(objects.size()) : 0;
        int o = g.parent >= 0 && g.parent < n ? g.parent : n == 1 ? 0 : -1;
        if (o < 0 && n > 0) o = objectAt(engineFor(doc), g.points.front(), int(std::lround(g.time)));  // the one under the drag
        if (o < 0) return Error::badInput("Select the object to move (or start the drag on it)");
        auto d = retime::readRetimeDocument(doc);
        if (!d) return d.error();
        const double t = std::round(g.time);
        const glm::vec2 now = retime::evaluateShift(d->objects[std::size_t(o)].shift, t);
        const QPointF delta = g.points.back() - g.points.front();
        const json key = {{"t", std::llround(t)}, {"x", std::round((now.x + delta.x()) * 1000) / 1000}, {"y", std::round((now.y + delta.y()) * 1000) / 1000}};
        const json out = withKeyAt(objects[std::size_t(o)].value("shift", json::array()), key);
        DocumentEdit e;
        e.values.push_back({"/objects/" + std::to_string(o) + "/shift", out});
        e.text = "Shift";
        e.select = ItemRef{"object", o, -1};
        return e;
    };
    // Fills: a lasso around the area to rebuild on this frame (the range it propagates over, its
    // propagation and valid pixels in the inspector). G: from the other frames (temporal); C: a
    // patch copied from elsewhere; U then drags from the selected patch to where it copies from,
    // on the frame shown (its src_frame and offset).
    ItemKind fill;
    fill.id = "fill";
    fill.title = "Fills";
    fill.pointer = "/fills";
    fill.geometry = [](const json& f, double frame) {
        Geometry g;
        g.shape = Shape::Polygon;
        if (!f.is_object()) return g;
        const int first = f.value("frame", 0), last = f.value("last", first);
        if (frame < first || frame > last) return g;
        g.points = pointsFromJson(f.value("region", json::array()));
        return g;
    };
    fill.setGeometry = [](json& f, const Geometry& g, double) { f["region"] = pointsToJson(g.points); };
    fill.create = [](const Gesture& g, double frame) {
        return json{{"frame", int(std::lround(frame))}, {"region", pointsToJson(g.points)}, {"propagate", "as_is"}};
    };
    fill.colour = [](const json& f) {
        return f.is_object() && f.value("kind", "temporal") == "patch" ? QColor(255, 230, 90) : QColor(255, 120, 200);
    };
    spec.kinds.push_back(fill);
    ToolBinding temporalFill{ToolId::Lasso, "fill", {{"kind", "temporal"}}, "Click a hole, or drag around one, to fill it from the other frames"};
    // A lasso is the region; a click takes the hole under it (its outline, from the frame's
    // mismatches as the render finds them).
    temporalFill.clicks = true;
    temporalFill.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const int frame = int(std::lround(g.time));
        json region = pointsToJson(g.points);
        if (g.points.size() == 1) {
            Engine& e = engineFor(doc);
            if (!e.masks) return Error::badInput("Track the objects first (Ctrl+T)");
            retime::RetimeScene scene(*e.d, *e.clip, *e.masks);
            retime::BackgroundAligner aligner(scene, e.d->staticCamera);
            if (!e.d->staticCamera) scene.setAligner(&aligner);
            SilentProgress quiet;
            auto c = scene.composite(frame, quiet);
            if (!c) return c.error();
            const auto hole = retime::holeOutline(c->mismatch.view(), int(g.points[0].x()), int(g.points[0].y()));
            if (hole.empty()) return Error::badInput("No hole there on this frame (Mismatches shows them)");
            std::vector<QPointF> outline;
            for (const glm::vec2& q : hole) outline.emplace_back(q.x, q.y);
            region = pointsToJson(outline);
        }
        json fills = doc.root.value("fills", json::array());
        fills.push_back({{"kind", "temporal"}, {"frame", frame}, {"region", region}, {"propagate", "as_is"}});
        DocumentEdit e;
        e.values.push_back({"/fills", fills});
        e.text = "Temporal fill";
        e.select = ItemRef{"fill", int(fills.size()) - 1, -1};
        return e;
    };
    temporalFill.name = "temporal-fill";
    temporalFill.title = "Temporal fill";
    temporalFill.key = 'G';
    ToolBinding patchFill{ToolId::Lasso, "fill", {{"kind", "patch"}, {"offset", {0, 0}}}, "Drag around a hole to fill it with a patch (then U: where from)"};
    patchFill.name = "patch-fill";
    patchFill.title = "Patch fill";
    patchFill.key = 'C';
    ToolBinding patchSource{ToolId::Line, "fill", json::object(), "Drag from the selected patch to where it copies from, on this frame"};
    patchSource.name = "patch-source";
    patchSource.title = "Patch source";
    patchSource.key = 'U';
    // While dragging, the patch's region follows the cursor: what it will copy, on this frame.
    patchSource.drawGesture = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, const Gesture& g) {
        const json fills = doc.root.value("fills", json::array());
        if (g.parent < 0 || g.parent >= int(fills.size()) || g.points.size() < 2) return;
        const QPointF d(std::lround(g.points.back().x() - g.points.front().x()), std::lround(g.points.back().y() - g.points.front().y()));
        QPolygonF poly;
        for (const QPointF& q : pointsFromJson(fills[std::size_t(g.parent)].value("region", json::array()))) poly << t.map(q + d);
        p.setRenderHint(QPainter::Antialiasing);
        p.setBrush(QColor(255, 230, 90, 40));
        p.setPen(QPen(QColor(255, 230, 90), 1.5));
        p.drawPolygon(poly);
    };
    patchSource.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const json fills = doc.root.value("fills", json::array());
        if (g.parent < 0 || g.parent >= int(fills.size()) || fills[std::size_t(g.parent)].value("kind", "temporal") != "patch")
            return Error::badInput("Select a patch fill first (C draws one)");
        // Whole pixels: the patch is a copy, never resampled.
        const QPointF d = g.points.back() - g.points.front();
        json f = fills[std::size_t(g.parent)];
        f["src_frame"] = int(std::lround(g.time));
        f["offset"] = {std::lround(d.x()), std::lround(d.y())};
        DocumentEdit e;
        e.values.push_back({"/fills/" + std::to_string(g.parent), f});
        e.text = "Patch source";
        e.select = ItemRef{"fill", g.parent, -1};
        return e;
    };
    // N: an anchor pair, dragged from a point in a hole to the point it copies from on the frame
    // shown; into the selected anchor fill, else a new one over every hole of this frame.
    ToolBinding anchor{ToolId::Line, "fill", json::object(), "Drag from a point in a hole to where it copies from (an anchor pair)"};
    anchor.name = "anchor";
    anchor.title = "Anchor fill";
    anchor.key = 'N';
    anchor.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        json fills = doc.root.value("fills", json::array());
        const int frame = int(std::lround(g.time));
        auto point = [](QPointF q) { return json{std::round(q.x() * 1000) / 1000, std::round(q.y() * 1000) / 1000}; };
        const json pair = {{"dst", point(g.points.front())}, {"src", point(g.points.back())}, {"src_frame", frame}};
        DocumentEdit e;
        if (g.parent >= 0 && g.parent < int(fills.size()) && fills[std::size_t(g.parent)].value("kind", "temporal") == "anchors") {
            json f = fills[std::size_t(g.parent)];
            f["anchors"].push_back(pair);
            e.values.push_back({"/fills/" + std::to_string(g.parent), f});
            e.select = ItemRef{"fill", g.parent, -1};
        } else {
            fills.push_back({{"kind", "anchors"}, {"frame", frame}, {"anchors", json::array({pair})}, {"propagate", "as_is"}});
            e.values.push_back({"/fills", fills});
            e.select = ItemRef{"fill", int(fills.size()) - 1, -1};
        }
        e.text = "Anchor pair";
        return e;
    };
    // D: drag the object along its own motion to retime it (the engine compares the drag with the
    // object's motion there: δ from how far along, ρ kept), keyed at this frame.
    ToolBinding retimeDrag{ToolId::Line, "object", json::object(), "Drag the object along its motion to move it in time"};
    retimeDrag.name = "retime-drag";
    retimeDrag.title = "Drag in time";
    retimeDrag.key = 'D';
    // Alt+drag with the select tool does the same; B follows the mouse (the edit as it would be).
    retimeDrag.dragModifiers = Qt::AltModifier;
    retimeDrag.live = true;
    retimeDrag.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        Engine& e = engineFor(doc);
        if (!e.d || !e.masks) return Error::badInput("Track the objects first (Ctrl+T)");
        const int n = int(e.d->objects.size());
        const int t = int(std::lround(g.time));
        retime::RetimeScene scene(*e.d, *e.clip, *e.masks);
        SilentProgress quiet;
        const int o = g.parent >= 0 && g.parent < n ? g.parent : objectAt(e, g.points.front(), t);
        if (o < 0) return Error::badInput("Start the drag on an object (or select it)");
        const QPointF d = g.points.back() - g.points.front();
        const retime::DragSample sample{double(t), glm::vec2(float(d.x()), float(d.y()))};
        auto r = retime::retimeFromDrag(scene, o, std::span<const retime::DragSample>(&sample, 1), quiet);
        if (!r) return r.error();
        const json key = {{"t", t}, {"shift", std::round(r->key.shift * 1000) / 1000}, {"speed", std::round(r->key.speed * 1000) / 1000}};
        const json out = withKeyAt(doc.root["objects"][std::size_t(o)].value("time_map", json::array()), key);
        DocumentEdit edit;
        edit.values.push_back({"/objects/" + std::to_string(o) + "/time_map", out});
        edit.text = "Drag in time";
        edit.select = ItemRef{"object", o, -1};
        return edit;
    };
    spec.tools = {box, add, remove, lasso, move, temporalFill, patchFill, patchSource, anchor, retimeDrag};

    // Track: the object's masks through the clip, as a job with a progress bar and Cancel.
    ItemAction track;
    track.id = "track";
    track.kind = "object";
    track.label = [](const ItemRef&, const LoadedDocument&) { return QString("Track (Ctrl+T)"); };
    track.tip = "Propagate the object's mask through the clip from its start frame";
    track.jobTitle = "Tracking the object";
    track.key = 'T';
    track.ctrlKey = true;
    track.job = [](const ItemRef& r, const LoadedDocument& doc, Progress& progress) -> Status {
        auto d = retime::readRetimeDocument(doc);
        if (!d) return d.error();
        if (r.index < 0 || r.index >= int(d->objects.size())) return Error::badInput("The object is gone.");
        const retime::RetimeObject& o = d->objects[std::size_t(r.index)];
        if (o.masks || !o.source.empty()) return Error::badInput("\"" + o.id + "\" takes its masks from " + (o.masks ? "its mask files" : "\"" + o.source + "\"") + ": nothing to track.");
        auto clip = retime::RetimeClip::open(doc, *d);
        if (!clip) return clip.error();
        const int first = o.startFrame, last = retime::objectLastFrame(o, (*clip)->info().frameCount);
        const std::string key = doc.path + "\n" + o.id;
        TrackingProgress p(progress, key, first, last - first + 1);
        const auto ready = [&key](const std::filesystem::path& file, int f) {
            {
                std::lock_guard lock(tracking().mutex);
                tracking().fresh[key][f] = file;
            }
            notifyPages();
        };
        Status s = retime::propagateObject(**clip, *d, o, documentCacheFolder(doc), p, retime::Reuse::EarlierFrames, ready);
        {
            std::lock_guard lock(tracking().mutex);
            tracking().done.erase(key);
            tracking().fresh.erase(key);
        }
        ++g_generation;
        notifyPages();
        return s;
    };
    // The object's own shutter (5.3.4): a box over three frames to start from, its weights then
    // a bar graph in the inspector with the shutter library's presets.
    ItemAction objectShutter;
    objectShutter.id = "object-shutter";
    objectShutter.kind = "object";
    const auto hasShutter = [](const ItemRef& r, const LoadedDocument& doc) {
        const json objects = doc.root.value("objects", json::array());
        if (!objects.is_array() || r.index < 0 || r.index >= int(objects.size()) || !objects[std::size_t(r.index)].is_object())
            return false;
        const json shutter = objects[std::size_t(r.index)].value("shutter", json::object());
        return shutter.is_object() && !shutter.value("weights", json::array()).empty();
    };
    objectShutter.label = [hasShutter](const ItemRef& r, const LoadedDocument& doc) {
        return hasShutter(r, doc) ? QString("Remove its shutter") : QString("Add a shutter");
    };
    objectShutter.tip = "The object's own shutter: its frames summed over a window around its time (a box over three "
                        "frames to start; edit the bars or pick a preset)";
    objectShutter.apply = [hasShutter](const ItemRef& r, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const std::string ptr = "/objects/" + std::to_string(r.index) + "/shutter";
        if (hasShutter(r, doc)) return DocumentEdit{{{ptr + "/weights", json::array()}}, "Remove the object's shutter", r};
        return DocumentEdit{{{ptr, json{{"weights", {1.0, 1.0, 1.0}}}}}, "Add a shutter to the object", r};
    };
    spec.itemActions = {track, objectShutter};
    spec.valuesPresets = shutterWeightPresets;
    spec.subscribe = [](std::function<void()> refresh) {
        std::lock_guard lock(g_listenersMutex);
        g_listeners.push_back(std::move(refresh));
    };

    // The strips: each object's frames with masks (growing while it is tracked), and the holes.
    spec.timelineStrips = [](const LoadedDocument& doc, int frames) {
        std::vector<TimelineStrip> out;
        Engine& e = engineFor(doc);
        if (!e.d || !e.clip) return out;
        const int n = e.clip->info().frameCount;
        for (std::size_t i = 0; i < e.d->objects.size(); ++i) {
            const retime::RetimeObject& o = e.d->objects[i];
            TimelineStrip s{QString::fromStdString(o.name.empty() ? o.id : o.name), objectColour(int(i)),
                            std::vector<float>(std::size_t(std::max(0, frames)), 0.0f)};
            int first = o.startFrame, upTo = -1;
            if (e.masked[i]) upTo = retime::objectLastFrame(o, n);
            {
                std::lock_guard lock(tracking().mutex);
                if (auto it = tracking().done.find(doc.path + "\n" + o.id); it != tracking().done.end())
                    first = it->second.first, upTo = it->second.first + it->second.second - 1;
            }
            for (int f = std::max(0, first); f <= upTo && f < frames; ++f) s.values[std::size_t(f)] = 1.0f;
            out.push_back(std::move(s));
        }
        if (e.masks) {
            // The hole area of each frame, scaled so the largest fills the row (a tenth of the
            // frame or more is a full bar).
            std::vector<float> a = holeSurvey().areas(doc, frames);
            float top = 0.0f;
            for (float v : a)
                if (!std::isnan(v)) top = std::max(top, v);
            const float scale = top > 0 ? 1.0f / std::min(top, 0.1f) : 0.0f;
            for (float& v : a) v = std::isnan(v) ? 0.0f : std::min(1.0f, v * scale);
            out.push_back({"Holes", QColor(255, 70, 70), a});
        }
        return out;
    };

    // Each object's mask at the frame, tinted in its colour.
    OverlayLayer masks;
    masks.id = "masks";
    masks.label = "Masks";
    masks.tip = "Each tracked object's mask on this frame, in its colour";
    masks.adjustableOpacity = true;
    masks.defaultOpacity = 0.45;
    masks.drawAt = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, double time) {
        Engine& e = engineFor(doc);
        if (!e.d) return;
        const int f = int(std::lround(time));
        const auto draw = [&p](const Image& mask, const QColor& c) {
            QImage img(mask.width(), mask.height(), QImage::Format_ARGB32_Premultiplied);
            img.fill(Qt::transparent);
            for (int y = 0; y < mask.height(); ++y) {
                const std::uint8_t* row = mask.row<std::uint8_t>(y);
                auto* out = reinterpret_cast<QRgb*>(img.scanLine(y));
                for (int x = 0; x < mask.width(); ++x)
                    if (row[x] > 127) out[x] = qRgba(c.red(), c.green(), c.blue(), 255);
            }
            p.drawImage(QPointF(0, 0), img);
        };
        p.save();
        p.setTransform(t, true);
        std::set<int> drawn;
        if (e.someMasks)
            for (std::size_t k = 0; k < e.someObjects.size(); ++k)
                if (auto m = e.someMasks->mask(int(k), f)) {
                    draw(**m, objectColour(e.someObjects[k]));
                    drawn.insert(e.someObjects[k]);
                }
        // An object being tracked: the frames its job has written so far.
        for (std::size_t i = 0; i < e.d->objects.size(); ++i) {
            if (drawn.count(int(i))) continue;
            std::filesystem::path file;
            {
                std::lock_guard lock(tracking().mutex);
                auto it = tracking().fresh.find(doc.path + "\n" + e.d->objects[i].id);
                if (it == tracking().fresh.end()) continue;
                auto at = it->second.find(f);
                if (at == it->second.end()) continue;
                file = at->second;
            }
            if (auto m = readImage(file.string()); m && m->channels() == 1 && m->type() == PixelType::U8) draw(*m, objectColour(int(i)));
        }
        p.restore();
    };
    // The current output frame's holes (red) and the objects' new places (green).
    OverlayLayer mismatches;
    mismatches.id = "mismatches";
    mismatches.label = "Mismatches";
    mismatches.tip = "Holes the edit leaves on this frame (red) and the retimed objects' new places (green)";
    mismatches.shownByDefault = false;
    mismatches.adjustableOpacity = true;
    mismatches.defaultOpacity = 0.6;
    mismatches.drawAt = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, double time) {
        struct Cached {
            std::string key;
            QImage picture;
        };
        static Cached cached;
        Engine& e = engineFor(doc);
        if (!e.masks) return;
        const std::string key = e.key + "\n" + std::to_string(std::lround(time));
        if (key != cached.key) {
            cached.key = key;
            cached.picture = QImage();
            retime::RetimeScene scene(*e.d, *e.clip, *e.masks);
            retime::BackgroundAligner aligner(scene, e.d->staticCamera);
            if (!e.d->staticCamera) scene.setAligner(&aligner);
            SilentProgress quiet;
            auto slice = scene.mismatchSlice(int(std::lround(time)), -1, quiet);
            if (slice) {
                const Image& holes = slice->mismatch;
                const Image& objects = slice->objects;
                QImage img(holes.width(), holes.height(), QImage::Format_ARGB32_Premultiplied);
                img.fill(Qt::transparent);
                for (int y = 0; y < holes.height(); ++y) {
                    auto* out = reinterpret_cast<QRgb*>(img.scanLine(y));
                    for (int x = 0; x < holes.width(); ++x) {
                        if (holes.at<std::uint8_t>(x, y) > 127) out[x] = qRgba(255, 40, 40, 255);
                        else if (objects.at<std::uint8_t>(x, y) > 127) out[x] = qRgba(60, 230, 90, 255);
                    }
                }
                cached.picture = std::move(img);
            }
        }
        if (cached.picture.isNull()) return;
        p.save();
        p.setTransform(t, true);
        p.drawImage(QPointF(0, 0), cached.picture);
        p.restore();
    };
    // Where each patch copies from, on the frames it fills: its region moved by its offset.
    OverlayLayer sources;
    sources.id = "fill-sources";
    sources.label = "Fill sources";
    sources.tip = "Where each patch fill copies from (its region moved by its offset) and each anchor pair (destination red, source blue)";
    sources.drawAt = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, double time) {
        const json fills = doc.root.value("fills", json::array());
        if (!fills.is_array()) return;
        p.setRenderHint(QPainter::Antialiasing);
        for (const json& f : fills) {
            if (!f.is_object() || f.value("kind", "temporal") != "patch") continue;
            const int first = f.value("frame", 0), last = f.value("last", first);
            if (time < first || time > last) continue;
            const json o = f.value("offset", json::array({0, 0}));
            if (!o.is_array() || o.size() != 2) continue;
            QPolygonF poly;
            for (const QPointF& q : pointsFromJson(f.value("region", json::array())))
                poly << t.map(q + QPointF(o[0].get<double>(), o[1].get<double>()));
            p.setBrush(Qt::NoBrush);
            p.setPen(QPen(QColor(255, 230, 90, 200), 1.2, Qt::DashLine));
            p.drawPolygon(poly);
            p.drawText(poly.boundingRect().topLeft() + QPointF(2, -3), QString("source · frame %1").arg(f.value("src_frame", 0)));
        }
        // Anchor pairs: a line from each destination to its source.
        for (const json& f : fills) {
            if (!f.is_object() || f.value("kind", "temporal") != "anchors") continue;
            const int first = f.value("frame", 0), last = f.value("last", first);
            if (time < first || time > last) continue;
            for (const json& a : f.value("anchors", json::array())) {
                if (!a.is_object() || !a.contains("dst") || !a.contains("src")) continue;
                const QPointF dst = t.map(QPointF(a["dst"][0].get<double>(), a["dst"][1].get<double>()));
                const QPointF src = t.map(QPointF(a["src"][0].get<double>(), a["src"][1].get<double>()));
                p.setPen(QPen(QColor(120, 220, 255, 220), 1.2, Qt::DashLine));
                p.drawLine(dst, src);
                p.setPen(Qt::NoPen);
                p.setBrush(QColor(255, 90, 90));
                p.drawEllipse(dst, 3, 3);
                p.setBrush(QColor(120, 220, 255));
                p.drawEllipse(src, 3, 3);
            }
        }
    };
    spec.overlays = {masks, mismatches, sources};

    // The page's frames: one scene kept across frames and edits (its clip, masks and the
    // background's homographies), the complete frame as the render makes it, or the early
    // preview (the objects over the incomplete background, holes black) while playing.
    struct Renderer : FrameRenderer {
        std::string key;
        std::optional<retime::RetimeDocument> d;
        std::unique_ptr<retime::RetimeClip> clip;
        std::optional<retime::MaskSet> masks;
        std::unique_ptr<retime::RetimeScene> scene;
        std::unique_ptr<retime::BackgroundAligner> aligner;
        std::string last;
        Status open(const LoadedDocument& doc, const RenderOptions& o, Progress& p) {
            const std::string k = doc.path + "\n" + doc.root.dump();
            if (k == key && scene) return {};
            key.clear();
            aligner.reset();
            scene.reset();
            masks.reset();
            auto rd = retime::readRetimeDocument(doc);
            if (!rd) return rd.error();
            d = std::move(*rd);
            auto c = retime::RetimeClip::open(doc, *d);
            if (!c) return c.error();
            clip = std::move(*c);
            if (Status s = retime::checkCoordinatesInFrame(*d, clip->info().width, clip->info().height, doc.at()); !s) return s;
            auto m = retime::MaskSet::open(doc, *d, *clip, o.noPrepare, p);  // propagates what is missing, as the render
            if (!m) return m.error();
            masks = std::move(*m);
            scene = std::make_unique<retime::RetimeScene>(*d, *clip, *masks);
            aligner = std::make_unique<retime::BackgroundAligner>(*scene, d->staticCamera);
            if (!d->staticCamera) scene->setAligner(aligner.get());
            key = k;
            ++g_generation;  // the masks may be new
            return {};
        }
        Status inRange(int frame) const {
            const int n = clip->info().frameCount;
            if (frame < 0 || frame >= n)
                return Error::usage("output frame " + std::to_string(frame) + " is not in the clip (" + std::to_string(n) + " frames)");
            return {};
        }
        Expected<Image> render(const LoadedDocument& doc, int frame, const RenderOptions& o, Progress& p) override {
            if (Status s = open(doc, o, p); !s) return s.error();
            if (Status s = inRange(frame); !s) return s.error();
            last = "complete";
            return retime::renderFrame(*scene, *aligner, frame, p);
        }
        Expected<Image> renderQuick(const LoadedDocument& doc, int frame, const RenderOptions& o, Progress& p) override {
            if (Status s = open(doc, o, p); !s) return s.error();
            if (Status s = inRange(frame); !s) return s.error();
            auto c = scene->composite(frame, p);
            if (!c) return c.error();
            last = "early preview";
            return std::move(c->preview);
        }
        std::string lastUpdate() const override { return last; }
    };
    spec.frameRenderer = [] { return std::make_unique<Renderer>(); };
    spec.quickPreviewLabel = "Early preview";

    // The selected object's time map, as a curve.
    ItemPanel timeMap;
    timeMap.kind = "object";
    timeMap.make = [](EditSession* session, const ItemRef& r, const LoadedDocument& doc) -> QWidget* {
        Engine& e = engineFor(doc);
        const int frames = e.clip ? e.clip->info().frameCount : 2;
        return new TimeMapEditor(session, r, frames);
    };
    spec.itemPanels = {timeMap};

    // The mismatch volume, in a window of its own.
    PageWindow volume;
    volume.id = "volume";
    volume.label = "Volume";
    volume.tip = "The mismatch volume: the clip's frames stacked in 3D, holes red, objects grey, the selected one green";
    volume.make = [](EditSession* session) -> QWidget* {
        return new MismatchVolume(
            [session]() -> std::shared_ptr<const VolumeSlices> {
                const LoadedDocument doc = session->project()->loaded();
                Engine& e = engineFor(doc);
                if (!e.masks || !e.clip) return nullptr;
                holeSurvey().areas(doc, e.clip->info().frameCount);  // surveys this document
                return holeSurvey().volume();
            },
            [session] {
                for (const ItemRef& r : session->selection())
                    if (r.kind == "object") return r.index;
                return -1;
            });
    };
    spec.pageWindows = {volume};
    registerEditorSpec("retime", spec);
}

}  // namespace tl::app::editors
