// The shutter page's items (mode "shutter"): the default shutter, the further shutters (by name,
// each in a colour of its own) with their weights keyed in time, and each shutter's annotations —
// scribbles (the brush; their width the brush's) and lassos — keyed in time, where that shutter
// applies. An annotation goes into the selected shutter (the first shutter is made when there is
// none). The timeline walks the output's frames (each at its input frame M(i)), the preview
// renders them through one ShutterFrameRenderer kept across frames and edits, the "Coefficients"
// overlay blends the shutters' colours by the diffused coefficients at the page's time, "Reach"
// outlines how far each annotation reaches, and the probe (X) shows a pixel's interpolated shutter.
#include <QPainter>
#include <QPainterPath>
#include <QPainterPathStroker>

#include <cmath>
#include <mutex>
#include <optional>

#include "app/editing/edit_model.h"
#include "app/editors/editors.h"
#include "core/document/fields.h"
#include "core/io/frame_source.h"
#include "shutter/coefficients.h"
#include "shutter/document.h"
#include "shutter/frame_renderer.h"
#include "shutter/full_exposure.h"
#include "shutter/presets.h"
#include "temporal/interpolation.h"
#include "temporal/temporal_sum.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

namespace {

/// Shutter i's colour (−1: the default shutter, a light grey).
QColor shutterColour(int index) {
    static const QColor palette[] = {QColor(255, 160, 50), QColor(70, 200, 255), QColor(255, 90, 200), QColor(120, 230, 100),
                                     QColor(170, 130, 255), QColor(240, 225, 80), QColor(255, 90, 80), QColor(60, 220, 190)};
    if (index < 0) return QColor(200, 200, 200);
    return palette[index % 8];
}

/// The document as the render reads it, parsed once per state of the root.
std::optional<shutter::ShutterDocument> parsedDocument(const json& root) {
    struct Cached {
        std::string key;
        std::optional<shutter::ShutterDocument> doc;
    };
    static Cached cached;
    std::string key = root.dump();
    if (key != cached.key) {
        json fields = root;
        fields.erase("timelight");
        fields.erase("mode");
        auto d = shutter::parseShutterDocument(fields, JsonLocation{"the document", ""});
        cached.key = std::move(key);
        cached.doc = d ? std::optional<shutter::ShutterDocument>(std::move(*d)) : std::nullopt;
    }
    return cached.doc;
}

/// The input clip's size and length, looked up once per path.
struct ClipSize {
    int width = 0, height = 0, frames = 0;
};
std::optional<ClipSize> clipSize(const LoadedDocument& doc) {
    static std::string path;
    static std::optional<ClipSize> size;
    const json in = doc.root.value("input", json::object());
    const std::string p = in.is_object() && in.contains("path") && in["path"].is_string() ? doc.resolve(in["path"].get<std::string>()) : "";
    if (p != path) {
        path = p;
        size.reset();
        if (auto src = openFrameSource(p)) size = ClipSize{(*src)->info().width, (*src)->info().height, (*src)->info().frameCount};
    }
    return size;
}

/// k + 1: prepared (fully exposed) frames per input frame.
int timeFactor(const shutter::ShutterDocument& d) { return shutter::inBetweenFrames(d.source) + 1; }

/// One annotation as the engine reads it ("infinite" radii included).
std::optional<shutter::Annotation> annotationOf(const json& item) {
    if (!item.is_object()) return std::nullopt;
    json j = item;
    if (j.contains("influence_radius") && j["influence_radius"].is_string()) j["influence_radius"] = shutter::kInfiniteRadius;
    shutter::Annotation a;
    if (!readFields(j, a, JsonLocation{"the annotation", ""})) return std::nullopt;
    if (a.keys.empty()) return std::nullopt;
    return a;
}

/// The coefficients at time t as the render computes them, kept while the shapes stay.
struct Coefficients {
    shutter::CoefficientCache cache;
    const temporal::CoefficientMap* map = nullptr;
    int solves = -1;
    QImage blend;  // the overlay's picture of `map`
    bool aggregate = false;
};
Coefficients& coefficientsAt(const shutter::ShutterDocument& d, const ClipSize& size, double t) {
    static Coefficients c;
    SilentProgress quiet;
    shutter::ShapeSet shapes = shutter::activeShapes(d, t, size.width, size.height);
    auto map = c.cache.get(shapes, size.width, size.height, d.interpolation.aggregate2x2, d.diffusion, quiet);
    c.map = map ? *map : nullptr;
    c.aggregate = d.interpolation.aggregate2x2;
    return c;
}

/// The overlay's picture: each pixel the shutters' colours mixed by its coefficients.
const QImage& blendImage(Coefficients& c) {
    if (!c.map) {
        c.blend = QImage();
        return c.blend;
    }
    if (c.cache.solves() == c.solves && !c.blend.isNull() && c.blend.width() == c.map->width) return c.blend;
    c.solves = c.cache.solves();
    const temporal::CoefficientMap& m = *c.map;
    QImage img(m.width, m.height, QImage::Format_ARGB32);
    std::vector<QColor> colours;
    for (int i = 0; i < m.count; ++i) colours.push_back(shutterColour(i - 1));
    for (int y = 0; y < m.height; ++y) {
        auto* row = reinterpret_cast<QRgb*>(img.scanLine(y));
        for (int x = 0; x < m.width; ++x) {
            const float* cv = m.at(x, y);
            double r = 0, g = 0, b = 0;
            for (int i = 0; i < m.count; ++i) {
                r += cv[i] * colours[std::size_t(i)].red();
                g += cv[i] * colours[std::size_t(i)].green();
                b += cv[i] * colours[std::size_t(i)].blue();
            }
            row[x] = qRgba(std::clamp(int(std::lround(r)), 0, 255), std::clamp(int(std::lround(g)), 0, 255),
                           std::clamp(int(std::lround(b)), 0, 255), 255);
        }
    }
    c.blend = std::move(img);
    return c.blend;
}

/// The shutters (default first) evaluated at time t.
std::vector<temporal::ShutterFunction> shuttersAt(const shutter::ShutterDocument& d, double t) {
    const temporal::InterpolationParams ip{d.interpolation.iterations, d.interpolation.method != temporal::InterpolationMethod::Naive};
    std::vector<temporal::ShutterFunction> out{shutter::evaluateShutter(d.defaultShutter, t, ip)};
    for (const shutter::Shutter& s : d.shutters) out.push_back(shutter::evaluateShutter(s, t, ip));
    return out;
}

std::vector<float> windowWeights(const json& root, const json& shutterItem) {
    // A shutter given by its preset gets the preset's weights for the window.
    const int window = root.value("window", 16);
    if (shutterItem.is_object() && shutterItem.contains("weights") && shutterItem["weights"].is_array() && !shutterItem["weights"].empty())
        return shutterItem["weights"].get<std::vector<float>>();
    if (shutterItem.is_object() && shutterItem.value("preset", "") != "")
        if (auto p = shutter::findPreset(shutterItem["preset"].get<std::string>()))
            if (auto f = shutter::generateShutter(*p, window)) return f->weights;
    return std::vector<float>(std::size_t(std::max(1, window)), 1.0f);
}

json roundedWeights(const std::vector<float>& w) {
    json out = json::array();
    for (float x : w) out.push_back(std::round(double(x) * 1e6) / 1e6);
    return out;
}

/// A shutter's kind: weights keyed in time (K sets a key of the weights shown at the frame).
ItemKind shutterKind(QString id, QString title, std::string pointer, bool single) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    k.single = single;
    k.nameKey = "name";
    k.keyed = KeyedProperty{"Weights", "keys", "t", ""};
    k.geometry = [](const json&, double) { return Geometry{}; };  // drawn through its annotations
    k.setGeometry = [](json& item, const Geometry&, double frame) {
        // The key at this frame: the weights as they are there (keys interpolated by displacement).
        if (!item.is_object()) return;
        json& keys = item["keys"];
        if (!keys.is_array()) keys = json::array();
        // The window: the static weights' length, else a key's (a preset alone: 16, the default).
        std::size_t window = item.value("weights", json::array()).size();
        if (window == 0 && !keys.empty()) window = keys[0].value("weights", json::array()).size();
        std::vector<float> w = windowWeights(json{{"window", window > 0 ? int(window) : 16}}, item);
        if (!keys.empty()) {
            json fields = item;
            fields.erase("annotations");
            shutter::Shutter s;
            if (readFields(fields, s, JsonLocation{"the shutter", ""})) {
                if (s.weights.empty()) s.weights = w;
                w = shutter::evaluateShutter(s, frame).weights;
            }
        }
        std::size_t i = 0;
        while (i < keys.size() && keys[i].value("t", 0.0) < frame) ++i;
        if (i < keys.size() && keys[i].value("t", 0.0) == frame) keys[i]["weights"] = roundedWeights(w);
        else keys.insert(keys.begin() + std::ptrdiff_t(i), json{{"t", std::llround(frame)}, {"weights", roundedWeights(w)}});
    };
    k.create = [](const Gesture&, double) { return json{{"name", "shutter"}}; };
    return k;
}

}  // namespace

std::vector<ValuesPreset> shutterWeightPresets(int window) {
    std::vector<ValuesPreset> out;
    auto presets = shutter::listPresets();
    if (!presets) return out;
    for (const shutter::Preset& p : *presets) {
        if (p.generator == "setup") continue;  // a whole configuration, not one shutter's weights
        auto f = shutter::generateShutter(p, window);
        if (f) out.push_back({QString::fromStdString(p.label), QString::fromStdString(p.description), f->weights});
    }
    return out;
}

void registerShutterEditor() {
    EditorSpec spec;
    ItemKind fallback = shutterKind("default", "Default shutter", "/default_shutter", true);
    fallback.colourIn = [](const json&, const ItemRef&) { return shutterColour(-1); };
    spec.kinds.push_back(fallback);
    ItemKind shutterItems = shutterKind("shutter", "Shutters", "/shutters", false);
    shutterItems.colourIn = [](const json&, const ItemRef& r) { return shutterColour(r.index); };
    spec.kinds.push_back(shutterItems);

    // Annotations: their shape at a frame as the engine evaluates it (points, position, scale,
    // rotation and width keyed); drawn in their shutter's colour.
    ItemKind annotation = keyedShapeKind("annotation", "Annotations", "/shutters/*/annotations", Shape::Polyline);
    const auto keyedSet = annotation.setGeometry;
    annotation.geometry = [](const json& item, double t) {
        Geometry g;
        const bool lasso = item.is_object() && item.value("kind", "scribble") == "lasso";
        g.shape = lasso ? Shape::Polygon : Shape::Polyline;
        auto a = annotationOf(item);
        if (!a) return g;
        const shutter::AnnotationShape s = shutter::evaluateAnnotation(*a, t, 1, 1);
        for (const glm::vec2& p : s.points) g.points.emplace_back(p.x, p.y);
        if (!lasso) g.width = s.width;
        return g;
    };
    annotation.setGeometry = [keyedSet](json& item, const Geometry& g, double t) {
        // The shape shown at t becomes the key at t as it is (its transform reset), so a move, a
        // reshape or K keeps exactly what the user sees; the width too.
        keyedSet(item, g, t);
        for (json& key : item["keys"])
            if (key.value("t", 0.0) == t) {
                key.erase("position");
                key.erase("scale");
                key.erase("rotation");
                if (g.shape == Shape::Polyline && g.width > 0) key["width"] = std::round(g.width * 1000) / 1000;
            }
    };
    // V's moves, scales and rotations, and K, key the transform at the frame: the key there (one
    // made from the annotation as it is at that frame when there is none) gets its position,
    // scale and rotation changed, so between keys a turn turns and a shift slides.
    annotation.transform = [](json& item, const ShapeTransform& tr, double t) {
        auto a = annotationOf(item);
        if (!a) return;
        json& keys = item["keys"];
        std::size_t i = 0;
        while (i < keys.size() && keys[i].value("t", 0.0) < t) ++i;
        if (i == keys.size() || keys[i].value("t", 0.0) != t) {
            const shutter::AnnotationKey k = shutter::interpolatedKey(*a, t);
            json points = json::array();
            for (const auto& q : k.points) points.push_back({std::round(q[0] * 1000.0) / 1000, std::round(q[1] * 1000.0) / 1000});
            json key = {{"t", t == std::round(t) ? json(std::llround(t)) : json(t)},
                        {"points", points},
                        {"position", {k.position[0], k.position[1]}},
                        {"scale", k.scale},
                        {"rotation", k.rotation},
                        {"interp", k.interp == shutter::KeyInterp::Step ? "step" : k.interp == shutter::KeyInterp::Smooth ? "smooth" : "linear"}};
            if (a->kind == shutter::AnnotationKind::Scribble) key["width"] = *k.width;
            keys.insert(keys.begin() + std::ptrdiff_t(i), key);
        }
        json& key = keys[i];
        const json pos = key.value("position", json::array({0.0, 0.0}));
        key["position"] = {std::round((pos[0].get<double>() + tr.translate.x()) * 1000) / 1000,
                           std::round((pos[1].get<double>() + tr.translate.y()) * 1000) / 1000};
        key["scale"] = std::round(key.value("scale", 1.0) * tr.scale * 1e6) / 1e6;
        key["rotation"] = std::round((key.value("rotation", 0.0) + tr.rotationDeg) * 1000) / 1000;
    };
    annotation.colourIn = [](const json&, const ItemRef& r) { return shutterColour(r.parent); };
    spec.kinds.push_back(annotation);

    // New annotations go into the selected shutter; the first one is made when there is none.
    auto addAnnotation = [](const char* kind) {
        return [kind](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
            const json shutters = doc.root.value("shutters", json::array());
            const int n = shutters.is_array() ? int(shutters.size()) : 0;
            int parent = g.parent >= 0 && g.parent < n ? g.parent : n == 1 ? 0 : -1;
            json key = {{"t", std::llround(g.time)}, {"points", pointsToJson(g.points)}, {"interp", "linear"}};
            json a = {{"kind", kind}, {"keys", json::array({key})}};
            if (std::string(kind) == "scribble") a["width"] = std::round(g.width * 1000) / 1000;
            DocumentEdit e;
            if (n == 0) {
                const int window = doc.root.value("window", 16);
                e.values.push_back({"/shutters", json::array({json{{"name", "shutter 1"},
                                                                     {"weights", roundedWeights(std::vector<float>(std::size_t(window), 1.0f))},
                                                                     {"annotations", json::array({a})}}})});
                e.text = "New shutter and its annotation";
                e.select = ItemRef{"annotation", 0, 0};
                return e;
            }
            if (parent < 0) return Error::badInput("Select the shutter this annotation is for (in the outliner) first");
            json list = shutters[std::size_t(parent)].value("annotations", json::array());
            list.push_back(a);
            e.values.push_back({"/shutters/" + std::to_string(parent) + "/annotations", list});
            e.text = std::string(kind) == "lasso" ? "Lasso" : "Scribble";
            e.select = ItemRef{"annotation", int(list.size()) - 1, parent};
            return e;
        };
    };
    ToolBinding scribble{ToolId::Brush, "annotation", {{"kind", "scribble"}}, "Drag a scribble where the selected shutter applies"};
    scribble.edit = addAnnotation("scribble");
    ToolBinding lasso{ToolId::Lasso, "annotation", {{"kind", "lasso"}}, "Drag around where the selected shutter applies"};
    lasso.edit = addAnnotation("lasso");
    ToolBinding probe{ToolId::Probe, "", json::object(), "Click a pixel to see its interpolated shutter"};
    spec.tools = {scribble, lasso, probe};

    // The weights' bar graphs offer the preset library (resources/shutters), made for the window.
    spec.valuesPresets = shutterWeightPresets;

    // A shutter named by its preset alone gets its weights written out, to edit them as bars.
    ItemAction editWeights;
    editWeights.id = "edit-weights";
    editWeights.kind = "shutter";
    editWeights.label = [](const ItemRef&, const LoadedDocument&) { return QString("Weights as bars"); };
    editWeights.tip = "Write the preset's weights into the shutter, to edit them in the bar graph";
    editWeights.apply = [](const ItemRef& r, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const std::string ptr = r.kind == "default" ? "/default_shutter" : "/shutters/" + std::to_string(r.index);
        const json item = doc.root.value(json::json_pointer(ptr), json::object());
        DocumentEdit e;
        e.values.push_back({ptr + "/weights", roundedWeights(windowWeights(doc.root, item))});
        e.text = "Weights from the preset";
        return e;
    };
    ItemAction editDefault = editWeights;
    editDefault.kind = "default";
    ItemAction newShutter;
    newShutter.id = "new-shutter";
    newShutter.kind = "shutter";
    newShutter.label = [](const ItemRef&, const LoadedDocument&) { return QString("New shutter"); };
    newShutter.tip = "Add a shutter (a box over the window) to annotate";
    newShutter.apply = [](const ItemRef&, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        json list = doc.root.value("shutters", json::array());
        const int window = doc.root.value("window", 16);
        list.push_back({{"name", "shutter " + std::to_string(list.size() + 1)},
                        {"weights", roundedWeights(std::vector<float>(std::size_t(window), 1.0f))}});
        DocumentEdit e;
        e.values.push_back({"/shutters", list});
        e.text = "New shutter";
        e.select = ItemRef{"shutter", int(list.size()) - 1, -1};
        return e;
    };
    ItemAction newFromDefault = newShutter;
    newFromDefault.kind = "default";
    spec.itemActions = {editWeights, editDefault, newShutter, newFromDefault};

    // The timeline walks the output: output frame i at input frame M(i) (of the prepared clip).
    OutputTimeline timeline;
    timeline.clip = [](const json& root, int inputFrames, double fps) -> std::pair<int, double> {
        auto d = parsedDocument(root);
        if (!d) return {inputFrames, fps};
        const int k1 = timeFactor(*d);
        const int prepared = k1 == 1 ? inputFrames : (inputFrames - 1) * k1 + 1;
        const double step = d->output.frames.size() > 1
                                ? double(d->output.frames.back() - d->output.frames.front()) / double(d->output.frames.size() - 1)
                                : double(d->output.step);
        const double srcFps = d->source.fps.value_or(fps);
        return {shutter::outputFrameCount(*d, prepared), d->output.fps.value_or(srcFps > 0 ? srcFps * k1 / step : 24.0)};
    };
    timeline.itemTime = [](const json& root, int i) -> double {
        auto d = parsedDocument(root);
        if (!d) return i;
        if (d->output.frames.empty()) return double(d->output.first) + double(i) * d->output.step;
        const auto& f = d->output.frames;
        const int n = int(f.size());
        if (i < 0) return f.front() + double(i) * (n > 1 ? (f[1] - f[0]) : 1);
        if (i >= n) return f.back() + double(i - n + 1) * (n > 1 ? (f[std::size_t(n - 1)] - f[std::size_t(n - 2)]) : 1);
        return f[std::size_t(i)];
    };
    timeline.itemTimeOfInput = [](const json& root, int f) -> double {
        auto d = parsedDocument(root);
        return d ? double(f) * timeFactor(*d) : f;
    };
    timeline.inputFrameOf = [](const json& root, double t) {
        auto d = parsedDocument(root);
        return int(std::lround(d ? t / timeFactor(*d) : t));
    };
    timeline.rootAtTime = [](json root, double t) {
        root["output"] = json{{"frames", json::array({std::max(0ll, std::llround(t))})}};
        return root;
    };
    spec.outputTimeline = timeline;

    // The preview: one renderer kept across the timeline's frames and the edits.
    struct Renderer : FrameRenderer {
        shutter::ShutterFrameRenderer renderer;
        std::string key;
        Expected<Image> render(const LoadedDocument& doc, int frame, const RenderOptions& o, Progress& p) override {
            const std::string k = doc.path + "\n" + o.gpu + "\n" + doc.root.dump();
            if (k != key) {
                key.clear();
                if (Status s = renderer.setDocument(doc, o, p); !s) return s.error();
                key = k;
            }
            if (frame < 0 || frame >= renderer.outputFrames())
                return Error::usage("output frame " + std::to_string(frame) + " is not in the render (it has " +
                                    std::to_string(renderer.outputFrames()) + ")");
            Image out;
            if (Status s = renderer.render(frame, out); !s) return s.error();
            return out;
        }
        std::string lastUpdate() const override { return renderer.lastUpdate(); }
    };
    spec.frameRenderer = [] { return std::make_unique<Renderer>(); };

    // Where each shutter applies now: the coefficients' blend of the shutters' colours.
    OverlayLayer coefficients;
    coefficients.id = "coefficients";
    coefficients.label = "Coefficients";
    coefficients.tip = "Each pixel in the blend of the shutters' colours by its diffused coefficients";
    coefficients.shownByDefault = false;
    coefficients.adjustableOpacity = true;
    coefficients.defaultOpacity = 0.55;
    coefficients.drawAt = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, double time) {
        auto d = parsedDocument(doc.root);
        auto size = clipSize(doc);
        if (!d || !size) return;
        Coefficients& c = coefficientsAt(*d, *size, time);
        const QImage& img = blendImage(c);
        if (img.isNull()) return;
        p.save();
        p.setTransform(t, true);
        p.setRenderHint(QPainter::SmoothPixmapTransform);
        p.drawImage(QRectF(0, 0, size->width, size->height), img);
        p.restore();
    };
    // How far each annotation reaches (beyond it the default shutter holds): a faint outline.
    OverlayLayer reach;
    reach.id = "reach";
    reach.label = "Reach";
    reach.tip = "The influence radius around each annotation: beyond it the default shutter applies";
    reach.drawAt = [](QPainter& p, const QTransform& t, const LoadedDocument& doc, double time) {
        auto d = parsedDocument(doc.root);
        auto size = clipSize(doc);
        if (!d || !size) return;
        p.setRenderHint(QPainter::Antialiasing);
        p.setClipRect(t.mapRect(QRectF(0, 0, size->width, size->height)));
        for (std::size_t i = 0; i < d->shutters.size(); ++i)
            for (const shutter::Annotation& a : d->shutters[i].annotations) {
                if (!shutter::annotationActive(a, time) || a.infinite()) continue;
                const shutter::AnnotationShape s = shutter::evaluateAnnotation(a, time, size->width, size->height);
                if (s.points.empty()) continue;
                QPainterPath shape;
                shape.moveTo(s.points[0].x, s.points[0].y);
                for (std::size_t k = 1; k < s.points.size(); ++k) shape.lineTo(s.points[k].x, s.points[k].y);
                if (s.kind == shutter::AnnotationKind::Lasso) shape.closeSubpath();
                QPainterPathStroker grow;
                grow.setCapStyle(Qt::RoundCap);
                grow.setJoinStyle(Qt::RoundJoin);
                grow.setWidth(2.0 * s.radiusPx + (s.kind == shutter::AnnotationKind::Scribble ? s.width : 0.0));
                QPainterPath reached = grow.createStroke(shape);
                if (s.kind == shutter::AnnotationKind::Lasso) reached = reached.united(shape);
                reached = reached.simplified();
                QColor c = shutterColour(int(i));
                c.setAlpha(150);
                p.setBrush(Qt::NoBrush);
                p.setPen(QPen(c, 1.0, Qt::DashLine));
                p.drawPath(t.map(reached));
            }
    };
    spec.overlays = {coefficients, reach};

    // The probe: the pixel's coefficients and its interpolated shutter q (the exact method; the
    // render's LUT is within 1/255 of it).
    spec.probe = [](const LoadedDocument& doc, QPointF at, double time) -> std::optional<ProbeReading> {
        auto d = parsedDocument(doc.root);
        auto size = clipSize(doc);
        if (!d || !size) return std::nullopt;
        const int x = int(std::floor(at.x())), y = int(std::floor(at.y()));
        if (x < 0 || y < 0 || x >= size->width || y >= size->height) return std::nullopt;
        Coefficients& c = coefficientsAt(*d, *size, time);
        const std::vector<temporal::ShutterFunction> shutters = shuttersAt(*d, time);
        const int n = int(shutters.size());
        std::vector<float> coef(std::size_t(n), 0.0f);
        if (c.map) {
            const float* cv = c.aggregate ? c.map->at(x / 2, y / 2) : c.map->at(x, y);
            std::copy(cv, cv + n, coef.begin());
        } else {
            coef[0] = 1.0f;  // no annotation active: the default everywhere
        }
        temporal::ShutterSet set(shutters);
        std::vector<float> q(std::size_t(d->window), 0.0f);
        temporal::TemporalSumParams params;
        params.method = temporal::InterpolationMethod::Exact;
        params.interpolation = {d->interpolation.iterations, true};
        params.normalize = d->normalize;
        const double e = temporal::pixelShutter(set, nullptr, coef.data(), q.data(), params);
        ProbeReading r;
        r.title = QString("Shutter at (%1, %2) · input frame %3").arg(x).arg(y).arg(time, 0, 'g', 6);
        r.values = q;
        QStringList parts;
        double red = 0, green = 0, blue = 0;
        for (int i = 0; i < n; ++i) {
            const QColor col = shutterColour(i - 1);
            red += coef[std::size_t(i)] * col.red();
            green += coef[std::size_t(i)] * col.green();
            blue += coef[std::size_t(i)] * col.blue();
            if (coef[std::size_t(i)] < 0.005f) continue;
            const std::string& name = i == 0 ? d->defaultShutter.name : d->shutters[std::size_t(i - 1)].name;
            parts << QString("%1 %2").arg(name.empty() ? (i == 0 ? QString("default") : QString("shutter %1").arg(i))
                                                       : QString::fromStdString(name))
                         .arg(coef[std::size_t(i)], 0, 'f', 2);
        }
        r.text = parts.join(" · ") + QString(" · exposure %1").arg(e, 0, 'g', 4);
        r.colour = QColor(std::clamp(int(red), 0, 255), std::clamp(int(green), 0, 255), std::clamp(int(blue), 0, 255));
        return r;
    };
    // How the clip was shot, asked when a new project is made on it: a high-frame-rate capture
    // (100 fps or more) is taken as fully exposed, anything else as a 180° shutter, by default.
    NewDocumentQuestion source;
    source.title = "How was this clip shot? (its shutter angle)";
    auto angles = [](const std::string& input) {
        double fps = 0;
        if (auto src = openFrameSource(input)) fps = (*src)->info().fps;
        std::vector<double> a = fps >= 100 ? std::vector<double>{360, 180, 270, 90, 45} : std::vector<double>{180, 360, 270, 90, 45};
        return a;
    };
    source.answers = [angles](const std::string& input) {
        QStringList out;
        for (double a : angles(input))
            out << (a >= 360 ? QString("Fully exposed (360°: a high-frame-rate capture, its shutter never closes)")
                             : QString("%1° (the in-between frames are synthesized first)").arg(a));
        return out;
    };
    source.apply = [angles](json& root, int answer, const std::string& input) {
        const std::vector<double> a = angles(input);
        const double angle = a[std::size_t(std::clamp(answer, 0, int(a.size()) - 1))];
        root["source"] = angle >= 360 ? json{{"fully_exposed", true}} : json{{"fully_exposed", false}, {"shutter_angle", angle}};
        // The default shutter as bars to edit at once: a box over the window, as when absent.
        if (!root.contains("default_shutter"))
            root["default_shutter"] = {{"name", "default"}, {"weights", roundedWeights(std::vector<float>(std::size_t(root.value("window", 16)), 1.0f))}};
    };
    spec.newDocumentQuestion = source;
    registerEditorSpec("shutter", spec);
}

}  // namespace tl::app::editors
