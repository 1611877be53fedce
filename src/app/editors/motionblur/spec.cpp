// The motion blur page (mode "motionblur", docs/motionblur.md "Editing in the studio").
//
// Selection: R GrabCut's rectangle, B scribbles with the label the tool options name (N steps
// it: layer 1 … 4, background), E background scribbles. The layers the last render segmented
// (motionblur/selection_session.h: incremental after each added scribble) are drawn as a tinted
// overlay with outlines and the objects' ids; its opacity is set beside its toggle.
//
// Motion: M drags a vector from an object (or from the background), P clicks a path from it, D
// drags a direction segment of a field motion (spins, zooms). The object is the segmented
// component under the gesture's first point: the document's object that picks it, else a new
// object picking it there. The arrow of a vector is drawn where its anchor puts the photo's
// object on it: from the object (start), through it (middle) or onto it (end).
//
// Effects: G draws an HDR region, X the mirror axis; Harris, trail and mirror_of are the
// selected object's fields in the inspector.
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <map>

#include "app/editing/edit_model.h"
#include "app/editors/editors.h"
#include "core/io/image_io.h"
#include "motionblur/document.h"
#include "motionblur/fields.h"
#include "motionblur/render.h"
#include "motionblur/selection_session.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

namespace {

/// Background red, the layers from far (cool) to near (warm).
QColor labelColour(int layer) {
    static const QColor colours[] = {QColor(255, 90, 90), QColor(90, 220, 120), QColor(90, 190, 255),
                                     QColor(200, 140, 255), QColor(255, 170, 60)};
    return colours[std::clamp(layer, 0, 4)];
}

int layerOfLabel(const std::string& label) {
    if (label.size() == 6 && label.rfind("layer", 0) == 0 && label[5] >= '1' && label[5] <= '4') return label[5] - '0';
    return label == "background" ? 0 : 1;
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
json pointJson(QPointF p) { return json::array({round3(p.x()), round3(p.y())}); }
QPointF pointOf(const json& j, QPointF fallback = {}) {
    return j.is_array() && j.size() == 2 && j[0].is_number() && j[1].is_number() ? QPointF(j[0].get<double>(), j[1].get<double>())
                                                                                : fallback;
}

/// Where a vector's arrow starts, for the point `at` the photo shows the object at.
QPointF arrowBase(QPointF at, QPointF v, const std::string& anchor) {
    if (anchor == "start") return at;
    if (anchor == "end") return at - v;
    return at - v / 2.0;
}

/// The object a gesture starting at an image point is about.
struct Target {
    int object = -1;  // index into /objects; −1: a new object (layer > 0) or the background
    int layer = 0;    // 0: the background
};

/// The object owning component `c` (motionblur::snapshotOwners, the render's own rule), or −1.
int ownerOf(const std::vector<int>& owners, int c) { return c >= 0 && c < int(owners.size()) ? owners[std::size_t(c)] : -1; }

Target targetAt(const LoadedDocument& doc, QPointF p) {
    const auto s = motionblur::lastSelection();
    if (!s) return {};
    const int c = motionblur::componentUnder(*s, int(std::floor(p.x())), int(std::floor(p.y())));
    if (c < 0) return {};
    return {ownerOf(motionblur::snapshotOwners(doc, *s), c), motionblur::componentInfo(*s, c).layer};
}

/// An id no object has yet: "object1", "object2"...
std::string newObjectId(const json& objects) {
    for (int n = 1;; ++n) {
        const std::string id = "object" + std::to_string(n);
        bool taken = false;
        for (const json& o : objects) taken = taken || (o.is_object() && o.value("id", "") == id);
        if (!taken) return id;
    }
}

/// Set the motion of what lies under `from`: the object there, a new object picking the
/// component there, or the background.
DocumentEdit motionEdit(const LoadedDocument& doc, QPointF from, const std::function<json(const json& old)>& motion,
                        const QString& what) {
    const json& root = doc.root;
    const Target t = targetAt(doc, from);
    if (t.layer == 0) {
        json bg = root.value("background", json::object());
        if (!bg.is_object()) bg = json::object();
        bg["motion"] = motion(bg.value("motion", json()));
        return {{{"/background", bg}}, what + " of the background", std::nullopt};
    }
    json objects = root.value("objects", json::array());
    if (!objects.is_array()) objects = json::array();
    if (t.object >= 0) {
        json o = objects[std::size_t(t.object)];
        o["motion"] = motion(o.value("motion", json()));
        objects[std::size_t(t.object)] = o;
        return {{{"/objects", objects}}, what + " of " + QString::fromStdString(o.value("id", "")), ItemRef{"object", t.object, -1}};
    }
    const std::string id = newObjectId(objects);
    objects.push_back({{"id", id}, {"layer", t.layer}, {"at", pointJson(from)}, {"motion", motion(json())}});
    DocumentEdit e{{{"/objects", objects}}, what + " of a new object " + QString::fromStdString(id),
                   ItemRef{"object", int(objects.size()) - 1, -1}};
    // A back-to-front order, when the document has one, names every object: the new one in front.
    if (json order = root.value("order", json()); order.is_array() && !order.empty()) {
        order.push_back(id);
        e.values.emplace_back("/order", order);
    }
    return e;
}

/// The object kind: its vector's arrow or its path, else the point that picks its component.
ItemKind objectKind() {
    ItemKind k;
    k.id = "object";
    k.title = "Objects";
    k.pointer = "/objects";
    k.nameKey = "id";
    k.orderPointer = "/order";  // the outliner's order is the back-to-front order
    k.geometry = [](const json& o, double) {
        Geometry g;
        g.shape = Shape::Point;
        if (!o.is_object()) return g;
        const json m = o.value("motion", json::object());
        const std::string type = m.is_object() ? m.value("type", "none") : "none";
        const QPointF at = pointOf(o.value("at", json()), QPointF(NAN, NAN));
        if (type == "vector" && !std::isnan(at.x())) {
            const QPointF v = pointOf(m.value("vector", json()));
            const QPointF base = arrowBase(at, v, m.value("anchor", "middle"));
            g.shape = Shape::Polyline;
            g.arrow = true;
            g.points = {base, base + v};
        } else if (type == "path") {
            g.shape = Shape::Polyline;
            g.arrow = true;
            g.points = pointsFromJson(m.value("path", json::array()));
            g.curve = m.value("curve", false);
        } else if (!std::isnan(at.x())) {
            g.points = {at};
        }
        return g;
    };
    k.setGeometry = [](json& o, const Geometry& g, double) {
        if (!o.is_object() || g.points.empty()) return;
        json m = o.value("motion", json::object());
        const std::string type = m.is_object() ? m.value("type", "none") : "none";
        if (type == "vector" && g.points.size() == 2) {
            // The arrow's ends give the vector; the anchor puts the object's point on it.
            const QPointF v = g.points[1] - g.points[0];
            const std::string anchor = m.value("anchor", "middle");
            const QPointF at = anchor == "start" ? g.points[0] : anchor == "end" ? g.points[1] : (g.points[0] + g.points[1]) / 2.0;
            m["vector"] = pointJson(v);
            o["motion"] = m;
            o["at"] = pointJson(at);
        } else if (type == "path") {
            m["path"] = pointsToJson(g.points);
            o["motion"] = m;
        } else {
            o["at"] = pointJson(g.points[0]);
        }
    };
    k.create = [](const Gesture& g, double) { return json{{"at", pointJson(g.points.front())}}; };
    return k;
}

/// A field motion's direction segments: in their object ("/objects/*/motion/segments"), or the
/// background's.
ItemKind segmentKind(QString id, QString title, std::string pointer) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    k.geometry = [](const json& s, double) {
        Geometry g;
        g.shape = Shape::Polyline;
        g.arrow = true;
        if (!s.is_object()) return g;
        g.points = {pointOf(s.value("from", json())), pointOf(s.value("to", json()))};
        return g;
    };
    k.setGeometry = [](json& s, const Geometry& g, double) {
        if (g.points.size() != 2) return;
        s["from"] = pointJson(g.points[0]);
        s["to"] = pointJson(g.points[1]);
    };
    k.create = [](const Gesture& g, double) {
        return json{{"from", pointJson(g.points.front())}, {"to", pointJson(g.points.back())}};
    };
    k.colour = [](const json&) { return QColor(120, 255, 220); };
    return k;
}

/// The tint of every layer, its outlines opaque: made once per label image.
const QImage& tintOf(const motionblur::SelectionSnapshot& s) {
    static std::shared_ptr<const Image> made;
    static QImage tint;
    if (made == s.labels) return tint;
    made = s.labels;
    const Image& l = *s.labels;
    tint = QImage(l.width(), l.height(), QImage::Format_ARGB32_Premultiplied);
    for (int y = 0; y < l.height(); ++y) {
        auto* row = reinterpret_cast<QRgb*>(tint.scanLine(y));
        for (int x = 0; x < l.width(); ++x) {
            const int k = l.at<std::uint8_t>(x, y);
            if (k == 0) {
                row[x] = 0;
                continue;
            }
            // An edge pixel: a 4-neighbour of another layer.
            const bool edge = (x > 0 && l.at<std::uint8_t>(x - 1, y) != k) || (x + 1 < l.width() && l.at<std::uint8_t>(x + 1, y) != k) ||
                              (y > 0 && l.at<std::uint8_t>(x, y - 1) != k) || (y + 1 < l.height() && l.at<std::uint8_t>(x, y + 1) != k);
            const QColor c = labelColour(k);
            const int a = edge ? 255 : 96;
            row[x] = qRgba(c.red() * a / 255, c.green() * a / 255, c.blue() * a / 255, a);
        }
    }
    return tint;
}

/// The selection as the last render segmented it: each layer tinted, outlined, and each object
/// named at its centre. A selection older than the document (segmenting) is drawn faded.
void drawSelection(QPainter& p, const QTransform& t, const LoadedDocument& doc) {
    const auto s = motionblur::lastSelection();
    if (!s || !s->labels || s->labels->empty()) return;
    bool current = false;
    if (auto d = motionblur::readMotionBlurDocument(doc)) current = motionblur::labelsCacheKey(*d, doc).value() == s->key;
    const QImage& tint = tintOf(*s);
    p.save();
    if (!current) p.setOpacity(p.opacity() * 0.4);
    p.setTransform(t, true);
    p.drawImage(QRectF(0, 0, tint.width(), tint.height()), tint);
    p.restore();
    // Names at a constant screen size: the object that picks a component, else its layer.
    QFont f = p.font();
    f.setPixelSize(12);
    f.setBold(true);
    p.setFont(f);
    const int minArea = doc.root.value("min_object_px", 16);
    const std::vector<int> owners = motionblur::snapshotOwners(doc, *s);
    for (int c = 0; c < motionblur::componentCount(*s); ++c) {
        const motionblur::Component& info = motionblur::componentInfo(*s, c);
        if (info.area < minArea) continue;
        const int o = ownerOf(owners, c);
        const json objects = doc.root.value("objects", json::array());
        const QString name = o >= 0 ? QString::fromStdString(objects[std::size_t(o)].value("id", ""))
                                    : QString("layer %1").arg(info.layer);
        const QPointF at = t.map(QPointF(info.centre.x, info.centre.y));
        const QRectF box(at.x() - 60, at.y() - 9, 120, 18);
        p.setPen(QColor(0, 0, 0, 200));
        p.drawText(box.translated(1, 1), Qt::AlignCenter, name);
        p.setPen(labelColour(info.layer).lighter(140));
        p.drawText(box, Qt::AlignCenter, name);
    }
}

/// Every field motion's streamlines (motionblur::fieldStreamlines): the background's over the
/// photo, an object's over its component's box; the arrowhead at the end of each line gives the
/// direction. Kept per motion and region: they are diffused once, not at every repaint.
void drawDirectionFields(QPainter& p, const QTransform& t, const LoadedDocument& doc) {
    const auto s = motionblur::lastSelection();
    if (!s || !s->labels || s->labels->empty()) return;
    auto d = motionblur::readMotionBlurDocument(doc);
    if (!d) return;
    const int w = s->labels->width(), h = s->labels->height();
    static std::map<std::string, std::vector<Polyline>> cache;  // by motion and region
    auto draw = [&](const motionblur::Motion& motion, PixelRect region) {
        if (motion.type != motionblur::MotionType::Field) return;
        const std::string key = writeFields(motion).dump() + " " + std::to_string(w) + "x" + std::to_string(h) + " " +
                                std::to_string(region.x0) + "," + std::to_string(region.y0) + "," + std::to_string(region.x1) +
                                "," + std::to_string(region.y1);
        auto it = cache.find(key);
        if (it == cache.end()) {
            if (cache.size() > 64) cache.clear();
            auto lines = motionblur::fieldStreamlines(w, h, motionblur::fieldAnnotations(motion), region);
            it = cache.emplace(key, lines ? std::move(*lines) : std::vector<Polyline>{}).first;
        }
        p.setRenderHint(QPainter::Antialiasing);
        for (const Polyline& line : it->second) {
            QPolygonF on;
            for (const glm::vec2& q : line) on << t.map(QPointF(q.x, q.y));
            p.setPen(QPen(QColor(0, 0, 0, 90), 3.0));
            p.drawPolyline(on);
            p.setPen(QPen(QColor(230, 255, 250, 200), 1.2));
            p.drawPolyline(on);
            const QLineF last(on.back(), on[on.size() - 2]);
            if (last.length() < 0.5) continue;
            for (double turn : {-30.0, 30.0}) {
                QLineF barb = QLineF::fromPolar(5.0, last.angle() + turn);
                barb.translate(on.back());
                p.drawLine(barb);
            }
        }
    };
    draw(d->background.motion, {0, 0, w, h});
    const std::vector<int> owners = motionblur::snapshotOwners(doc, *s);
    for (std::size_t i = 0; i < d->objects.size(); ++i) {
        PixelRect region{0, 0, w, h};
        for (int c = 0; c < motionblur::componentCount(*s); ++c)
            if (ownerOf(owners, c) == int(i)) {
                region = motionblur::componentInfo(*s, c).bounds;
                break;
            }
        draw(d->objects[i].motion, region);
    }
}

/// The outliner's "Layers": the background, then each segmented layer with its components — the
/// object that picks one by name (selecting the row selects it), the others static — and the
/// pieces below min_object_px, joined to the object whose component's box (+8 px) holds them.
std::vector<DerivedGroup> layerRows(const LoadedDocument& doc) {
    const auto s = motionblur::lastSelection();
    if (!s || !s->labels || s->labels->empty()) return {};
    bool current = false;
    if (auto d = motionblur::readMotionBlurDocument(doc)) current = motionblur::labelsCacheKey(*d, doc).value() == s->key;
    DerivedGroup g{current ? "Layers" : "Layers (segmenting…)", {}};
    const json objects = doc.root.value("objects", json::array());
    auto objectName = [&](int o) { return QString::fromStdString(objects[std::size_t(o)].value("id", "")); };
    const int minArea = doc.root.value("min_object_px", 16);
    const int n = motionblur::componentCount(*s);
    const std::vector<int> owners = motionblur::snapshotOwners(doc, *s);  // small pieces joined as the render does
    g.rows.push_back({"Background", labelColour(0), "Every pixel no layer holds", std::nullopt, 0});
    for (int layer = 1; layer <= 4; ++layer) {
        std::vector<DerivedRow> rows;
        std::map<QString, int> joined;  // small pieces per object they join ("" : they stay put)
        for (int c = 0; c < n; ++c) {
            const motionblur::Component& info = motionblur::componentInfo(*s, c);
            if (info.layer != layer) continue;
            if (info.area >= minArea) {
                const int o = ownerOf(owners, c);
                const QString tip = QString("%1 px, box %2,%3 – %4,%5").arg(info.area).arg(info.bounds.x0).arg(info.bounds.y0)
                                        .arg(info.bounds.x1).arg(info.bounds.y1);
                rows.push_back({o >= 0 ? objectName(o) : QString("component %1 (static)").arg(c + 1), labelColour(layer), tip,
                                o >= 0 ? std::optional<ItemRef>(ItemRef{"object", o, -1}) : std::nullopt, 1});
                continue;
            }
            const int o = ownerOf(owners, c);
            ++joined[o >= 0 ? objectName(o) : QString()];
        }
        if (rows.empty() && joined.empty()) continue;
        g.rows.push_back({QString("Layer %1").arg(layer), labelColour(layer), "", std::nullopt, 0});
        for (DerivedRow& r : rows) g.rows.push_back(std::move(r));
        for (const auto& [into, count] : joined)
            g.rows.push_back({into.isEmpty() ? QString("%1 small piece%2 (static)").arg(count).arg(count == 1 ? "" : "s")
                                             : QString("%1 small piece%2 joined to %3").arg(count).arg(count == 1 ? "" : "s").arg(into),
                              labelColour(layer).darker(130), QString("Below min_object_px (%1 px)").arg(minArea), std::nullopt, 1});
    }
    return {g};
}

json anchorOption() {
    return {{"key", "anchor"}, {"label", "Anchor"}, {"kind", "choice"}, {"default", "middle"},
            {"values", json::array({{{"value", "start"}, {"label", "start"}},
                                    {{"value", "middle"}, {"label", "middle"}},
                                    {{"value", "end"}, {"label", "end"}}})},
            {"description", "Where in the exposure the photo shows the object: the motion starts, passes or ends there"}};
}

}  // namespace

void registerMotionBlurEditor() {
    EditorSpec spec;
    ItemKind rect = rectKind("rect", "Rectangle", "/rect", "", true);
    rect.colour = [](const json&) { return QColor(255, 220, 90); };
    spec.kinds.push_back(rect);
    ItemKind scribble = pointListKind("scribble", "Scribbles", "/scribbles", "points", "width_px");
    scribble.colour = [](const json& s) { return labelColour(layerOfLabel(s.is_object() ? s.value("label", "layer1") : "layer1")); };
    scribble.create = [base = scribble.create](const Gesture& g, double f) {
        json item = base(g, f);
        if (g.options.contains("label")) item["label"] = g.options["label"];
        return item;
    };
    spec.kinds.push_back(scribble);
    spec.kinds.push_back(objectKind());
    spec.kinds.push_back(segmentKind("segment", "Direction segments", "/objects/*/motion/segments"));
    spec.kinds.push_back(segmentKind("backgroundSegment", "Background directions", "/background/motion/segments"));
    ItemKind hdr = rectKind("hdr", "HDR regions", "/hdr", "rect");
    hdr.colour = [](const json&) { return QColor(255, 255, 160); };
    spec.kinds.push_back(hdr);
    ItemKind mirror;
    mirror.id = "mirror";
    mirror.title = "Mirror axis";
    mirror.pointer = "/mirror";
    mirror.single = true;
    mirror.geometry = [](const json& m, double) {
        Geometry g;
        if (m.is_object()) g.points = {pointOf(m.value("from", json())), pointOf(m.value("to", json()))};
        return g;
    };
    mirror.setGeometry = [](json& m, const Geometry& g, double) {
        if (g.points.size() != 2) return;
        m["from"] = pointJson(g.points[0]);
        m["to"] = pointJson(g.points[1]);
    };
    mirror.create = [](const Gesture& g, double) { return json{{"from", pointJson(g.points.front())}, {"to", pointJson(g.points.back())}}; };
    mirror.colour = [](const json&) { return QColor(200, 200, 255); };
    spec.kinds.push_back(mirror);

    ToolBinding box{ToolId::Rectangle, "rect", json::object(), "Drag the rectangle around the objects"};
    box.title = "Selection rectangle";
    ToolBinding brush{ToolId::Brush, "scribble", json::object(), "Drag over an object of the chosen layer (N: the next label)"};
    brush.title = "Scribble";
    brush.options = json::array({{{"key", "label"}, {"label", "Label"}, {"kind", "choice"}, {"default", "layer1"},
                                  {"values", json::array({{{"value", "layer1"}, {"label", "layer 1"}},
                                                          {{"value", "layer2"}, {"label", "layer 2"}},
                                                          {{"value", "layer3"}, {"label", "layer 3"}},
                                                          {{"value", "layer4"}, {"label", "layer 4"}},
                                                          {{"value", "background"}, {"label", "background"}}})},
                                  {"description", "What the scribble marks: a depth layer (1 farthest … 4 nearest) or background  (N)"}}});
    brush.cycleKey = 'N';
    brush.cycleOption = "label";
    ToolBinding erase{ToolId::Erase, "scribble", {{"label", "background"}}, "Drag over background"};
    erase.title = "Background scribble";

    ToolBinding vector{ToolId::Line, "object", json::object(), "Drag from an object (or the background) along its motion"};
    vector.name = "vector";
    vector.title = "Motion vector";
    vector.key = 'M';
    vector.options = json::array({anchorOption()});
    vector.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const QPointF v = g.points.back() - g.points.front();
        const std::string anchor = g.options.value("anchor", "middle");
        return motionEdit(doc, g.points.front(), [&](const json&) {
            return json{{"type", "vector"}, {"vector", pointJson(v)}, {"anchor", anchor}};
        }, "Motion vector");
    };
    ToolBinding path{ToolId::Pen, "object", json::object(), "Click the path from an object (drag a point: curved)"};
    path.name = "path";
    path.title = "Motion path";
    path.options = json::array({anchorOption(), {{"key", "curve"}, {"label", "Curve"}, {"kind", "bool"}, {"default", false},
                                                 {"description", "A smooth curve through the points instead of straight segments"}}});
    path.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const std::vector<QPointF>& pts = g.controlPoints.empty() ? g.points : g.controlPoints;
        const bool curve = g.options.value("curve", false) || !g.curved.empty();
        const std::string anchor = g.options.value("anchor", "middle");
        return motionEdit(doc, pts.front(), [&](const json&) {
            return json{{"type", "path"}, {"path", pointsToJson(pts)}, {"curve", curve}, {"anchor", anchor}};
        }, "Motion path");
    };
    ToolBinding field{ToolId::Line, "segment", json::object(), "Drag a direction over an object (spins, zooms: several)"};
    field.name = "field";
    field.title = "Direction";
    field.key = 'D';
    field.options = json::array({{{"key", "width_px"}, {"label", "Width"}, {"kind", "number"}, {"default", 3.0}, {"min", 1.0},
                                  {"max", 256.0}, {"step", 1.0}, {"description", "Width of the band the segment constrains (px)"}}});
    field.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const json segment = {{"from", pointJson(g.points.front())}, {"to", pointJson(g.points.back())},
                              {"width_px", g.options.value("width_px", 3.0)}};
        return motionEdit(doc, g.points.front(), [&](const json& old) {
            // Another segment of the same field, or a field replacing another kind of motion.
            json m = old.is_object() && old.value("type", "") == "field" ? old : json{{"type", "field"}, {"segments", json::array()}};
            if (!m["segments"].is_array()) m["segments"] = json::array();
            m["segments"].push_back(segment);
            return m;
        }, "Direction");
    };
    // U: the area a direction constrains, brushed (a spinning wheel's rim): it goes to the last
    // direction segment of the object (or the background) under the brush's first point.
    ToolBinding area{ToolId::Brush, "segment", json::object(), "Brush the area the last direction of this object constrains"};
    area.name = "direction-area";
    area.title = "Direction area";
    area.key = 'U';
    area.edit = [](const Gesture& g, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        const Target t = targetAt(doc, g.points.front());
        const std::string pointer = t.layer == 0 ? "/background/motion" : t.object >= 0 ? "/objects/" + std::to_string(t.object) + "/motion" : "";
        const json motion = pointer.empty() ? json() : doc.root.value(json::json_pointer(pointer), json());
        if (!motion.is_object() || motion.value("type", "") != "field" || !motion.value("segments", json()).is_array() ||
            motion["segments"].empty())
            return Error::badInput("Draw a direction (D) on it first; the brush gives that direction its area");
        json m = motion;
        json& last = m["segments"].back();
        last["brush"] = pointsToJson(g.points);
        last["brush_width_px"] = std::round(std::clamp(g.width, 1.0, 1024.0) * 1000) / 1000;
        return DocumentEdit{{{pointer, m}}, "Brush a direction's area", std::nullopt};
    };
    ToolBinding hdrTool{ToolId::Rectangle, "hdr", json::object(), "Drag over clipped highlights to expand them"};
    hdrTool.name = "hdr";
    hdrTool.title = "HDR region";
    hdrTool.key = 'G';
    ToolBinding axis{ToolId::Line, "mirror", json::object(), "Drag the mirror axis of reflections"};
    axis.name = "mirror";
    axis.title = "Mirror axis";
    axis.key = 'X';
    spec.tools = {box, brush, erase, vector, path, field, area, hdrTool, axis};

    // File › Import…: a mask for a layer, the photo's size, replacing that layer's segmentation.
    ImportAction mask;
    mask.label = "Layer mask";
    mask.filter = "Images (*.png *.tif *.tiff *.exr *.jpg *.jpeg)";
    mask.choiceTitle = "The layer the mask defines";
    mask.choices = {"Layer 1 (farthest)", "Layer 2", "Layer 3", "Layer 4 (nearest)"};
    mask.apply = [](const std::string& file, int choice, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        auto spec = readImageSpec(file);
        if (!spec) return spec.error();
        auto d = motionblur::readMotionBlurDocument(doc);
        if (!d) return d.error();
        auto photo = readImageSpec(doc.resolve(d->photo.path));
        if (!photo) return photo.error();
        if (spec->width != photo->width || spec->height != photo->height)
            return Error::badInput(quoted(file) + " is " + std::to_string(spec->width) + "x" + std::to_string(spec->height) +
                                   "; a mask must be the photo's size, " + std::to_string(photo->width) + "x" +
                                   std::to_string(photo->height) + ".");
        const int layer = std::clamp(choice, 0, 3) + 1;
        json masks = json::array();
        for (const json& m : doc.root.value("masks", json::array()))
            if (m.is_object() && m.value("layer", 1) != layer) masks.push_back(m);
        masks.push_back({{"layer", layer}, {"mask", {{"path", file}}}});
        return DocumentEdit{{{"/masks", masks}}, QString("Import the mask of layer %1").arg(layer), std::nullopt};
    };
    spec.imports = {mask};

    // A click on an object's segmented region selects it.
    spec.pick = [](const LoadedDocument& doc, QPointF at) -> std::optional<ItemRef> {
        const Target t = targetAt(doc, at);
        if (t.object < 0) return std::nullopt;
        return ItemRef{"object", t.object, -1};
    };
    OverlayLayer selection{"selection", "Selection",
                           "The layers as last segmented (green layer 1, blue 2, violet 3, orange 4), outlined, with "
                           "each object's id; faded while a new selection is being segmented",
                           true, drawSelection};
    selection.adjustableOpacity = true;
    selection.defaultOpacity = 0.7;
    OverlayLayer fields{"fields", "Direction fields",
                        "The direction field of every field motion, diffused from its segments as the render does, "
                        "drawn as streamlines",
                        true, drawDirectionFields};
    spec.overlays = {selection, fields};
    spec.subscribe = [](std::function<void()> refresh) { motionblur::addSelectionListener(std::move(refresh)); };
    spec.derivedRows = layerRows;
    registerEditorSpec("motionblur", spec);
}

}  // namespace tl::app::editors
