// The light painting page's items (mode "lightpaint"): light strokes, drawn with the pen (a
// spline through the clicked points) or the brush (a polyline, lit while it is drawn), their
// control points objects {x, y, colour, intensity...}; and the drawings' placement rectangles
// [x, y, w, h]. The tool options give a new stroke its light: colour, intensity per light,
// visible thickness, spacing and trail; the brush's speed mode records when the pointer passed
// each point, so the slow parts are brighter, as in a real exposure.
#include <QFileInfo>
#include <QHeaderView>
#include <QPainter>
#include <QTimer>
#include <QTreeWidget>

#include <cmath>
#include <optional>


#include "app/editing/edit_model.h"
#include "app/editing/edit_session.h"
#include "app/project.h"
#include "app/editors/editors.h"
#include "core/io/image_io.h"
#include "lightpaint/coverage.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

namespace {

/// The options both stroke tools share; the brush adds its speed mode.
json strokeOptions(bool speed) {
    json o = json::array({
        {{"key", "color"}, {"label", "Colour"}, {"kind", "color"}, {"default", {1.0, 1.0, 1.0}},
         {"description", "Tint of the captured light (linear RGB)"}},
        {{"key", "intensity"}, {"label", "Intensity"}, {"kind", "number"}, {"default", 0.02}, {"min", 0.0}, {"max", 100.0},
         {"step", 0.05}, {"decimals", 3},
         {"description", "Light per sample, in frames of the capture's exposure (a light every spacing px)"}},
        {{"key", "thickness"}, {"label", "Thickness"}, {"kind", "number"}, {"default", 3.0}, {"min", 0.0}, {"max", 500.0},
         {"step", 0.5}, {"description", "Width of the visible trail (px)"}},
        {{"key", "spacing_px"}, {"label", "Spacing"}, {"kind", "number"}, {"default", 2.0}, {"min", 0.1}, {"max", 1000.0},
         {"step", 0.5}, {"description", "A point light every this many pixels along the stroke"}},
        {{"key", "trail"}, {"label", "Trail"}, {"kind", "number"}, {"default", 1.0}, {"min", 0.0}, {"max", 10000.0},
         {"step", 0.1}, {"description", "Brightness of the visible light trail (0: only the light it casts)"}},
    });
    if (speed) {
        o.push_back({{"key", "speed"}, {"label", "Speed mode"}, {"kind", "bool"}, {"default", false},
                     {"description", "Slow is brighter: the pointer's timing becomes each point's t"}});
        o.push_back({{"key", "speed_fps"}, {"label", "fps"}, {"kind", "number"}, {"default", 30.0}, {"min", 0.001},
                     {"max", 10000.0}, {"step", 1.0}, {"description", "Speed mode: frames of exposure per second of dwell"}});
    }
    return o;
}

/// A stroke from a gesture, its light from the tool's options.
json strokeOf(const Gesture& g) {
    const json& o = g.options;
    const bool speed = o.value("speed", false) && g.times.size() == g.points.size();
    json pts = json::array();
    for (std::size_t i = 0; i < g.points.size(); ++i) {
        json p = {{"x", std::round(g.points[i].x() * 1000) / 1000}, {"y", std::round(g.points[i].y() * 1000) / 1000}};
        if (o.contains("color")) p["color"] = o["color"];
        if (o.contains("intensity")) p["intensity"] = o["intensity"];
        if (o.contains("thickness")) p["thickness"] = o["thickness"];
        if (speed) p["t"] = std::round(g.times[i] * 1e4) / 1e4;
        pts.push_back(std::move(p));
    }
    json s = {{"points", pts}};
    for (const char* key : {"spacing_px", "trail"})
        if (o.contains(key)) s[key] = o[key];
    if (speed) {
        s["speed_sensitive"] = true;
        s["speed_fps"] = o.value("speed_fps", 30.0);
    }
    return s;
}

/// The capture's coverage for the overlay, looked up again when the capture's fields change, and
/// at every repaint while it is not prepared yet (a few file checks; the page repaints when the
/// preparation's preview arrives).
const lightpaint::CaptureCoverage* coverageFor(const LoadedDocument& doc) {
    struct Cached {
        std::string key;
        std::optional<lightpaint::CaptureCoverage> coverage;
    };
    static Cached cached;
    const std::string key = doc.path + "\n" + doc.root.value("capture", json()).dump();
    if (key != cached.key || !cached.coverage) {
        cached.key = key;
        cached.coverage.reset();
        if (auto bundle = lightpaint::preparedCapture(doc)) cached.coverage = lightpaint::captureCoverage(**bundle);
    }
    return cached.coverage ? &*cached.coverage : nullptr;
}

/// Every captured light (orange: the person on the left, cyan: on the right), the covered
/// region's outline, and the parts of strokes outside it hatched: their light is extrapolated.
void drawLightPositions(QPainter& p, const QTransform& t, const LoadedDocument& doc) {
    const lightpaint::CaptureCoverage* c = coverageFor(doc);
    if (!c) return;
    p.setRenderHint(QPainter::Antialiasing);
    if (c->hull.size() >= 3) {
        QPolygonF hull;
        for (const glm::vec2& q : c->hull) hull << t.map(QPointF(q.x, q.y));
        p.setBrush(QColor(255, 255, 255, 18));
        p.setPen(QPen(QColor(255, 255, 255, 150), 1.0, Qt::DashLine));
        p.drawPolygon(hull);
    }
    p.setPen(Qt::NoPen);
    for (std::size_t i = 0; i < c->positions.size(); ++i) {
        p.setBrush(c->person[i] == lightpaint::Side::Left ? QColor(255, 150, 40, 200) : QColor(60, 200, 255, 200));
        p.drawEllipse(t.map(QPointF(c->positions[i].x, c->positions[i].y)), 2.0, 2.0);
    }
    // A hatched band over the runs of each stroke outside the covered region.
    auto d = lightpaint::readLightpaintDocument(doc);
    if (!d) return;
    QPen hatch(QBrush(QColor(255, 70, 70, 220), Qt::BDiagPattern), 9.0, Qt::SolidLine, Qt::FlatCap, Qt::RoundJoin);
    p.setBrush(Qt::NoBrush);
    p.setPen(hatch);
    for (const lightpaint::Stroke& s : d->strokes)
        for (const std::vector<glm::vec2>& run : lightpaint::runsOutside(*c, s)) {
            QPolygonF line;
            for (const glm::vec2& q : run) line << t.map(QPointF(q.x, q.y));
            p.drawPolyline(line);
        }
}

}  // namespace

void registerLightpaintEditor() {
    EditorSpec spec;
    ItemKind stroke = pointObjectListKind("stroke", "Strokes", "/strokes");
    stroke.nameKey = "id";
    stroke.colour = [](const json&) { return QColor(255, 236, 170); };
    stroke.create = [](const Gesture& g, double) { return strokeOf(g); };
    spec.kinds.push_back(stroke);
    spec.kinds.push_back(rectKind("drawing", "Drawings", "/drawings", "rect", false, true));
    ToolBinding pen{ToolId::Pen, "stroke", {{"kind", "spline"}}, "Click the stroke's points (a smooth path)"};
    pen.options = strokeOptions(false);
    ToolBinding brush{ToolId::Brush, "stroke", {{"kind", "polyline"}}, "Drag to paint a light stroke"};
    brush.live = true;  // lit as it is drawn
    brush.options = strokeOptions(true);
    spec.tools = {pen, brush};
    spec.stopsFields = {{"/exposure", "Exposure", "The painting's exposure: the ambient image and every light", 1.0},
                        {"/ambient", "Ambient", "The ambient image's weight, in frames of ambient exposure", 1.0}};
    spec.overlays = {{"lights", "Light positions",
                      "Where the light was in the capture (orange: the person on the left, cyan: on the right), the "
                      "region it covers, and stroke parts outside it hatched (their light is extrapolated)",
                      true, drawLightPositions}};
    // File › Import…: a drawing (SVG or bitmap) placed in the middle of the frame, half its width,
    // with the bitmap's aspect (an SVG keeps its own inside the rectangle).
    ImportAction drawing;
    drawing.label = "Drawing";
    drawing.filter = "Drawings (*.svg *.png *.exr *.tif *.tiff *.jpg *.jpeg)";
    drawing.apply = [](const std::string& file, int, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        double aspect = 1.0;  // height / width
        if (QString::fromStdString(file).endsWith(".svg", Qt::CaseInsensitive)) {
            if (!QFileInfo(QString::fromStdString(file)).isFile()) return Error::badInput(quoted(file) + " is not a file.");
        } else {
            auto spec = readImageSpec(file);
            if (!spec) return spec.error();
            aspect = double(spec->height) / std::max(1, spec->width);
        }
        auto bundle = lightpaint::preparedCapture(doc);
        if (!bundle) return Error::badInput("Prepare the capture first: a drawing is placed on the capture's frame.");
        const double fw = (*bundle)->width(), fh = (*bundle)->height();
        double w = fw / 2, h = w * aspect;
        if (h > fh * 0.8) h = fh * 0.8, w = h / aspect;
        json drawings = doc.root.value("drawings", json::array());
        if (!drawings.is_array()) drawings = json::array();
        auto r3 = [](double v) { return std::round(v * 1000) / 1000; };
        drawings.push_back({{"path", file}, {"rect", {r3((fw - w) / 2), r3((fh - h) / 2), r3(w), r3(h)}}, {"step_px", 2}, {"intensity", 0.005}});
        return DocumentEdit{{{"/drawings", drawings}}, "Import a drawing", ItemRef{"drawing", int(drawings.size()) - 1, -1}};
    };
    spec.imports = {drawing};

    // A light moving along a stroke: the inspector's button on a selected stroke.
    auto animated = [](const ItemRef& r, const LoadedDocument& doc) {
        const json strokes = doc.root.value("strokes", json::array());
        const json animation = doc.root.value("animation", json());
        if (!strokes.is_array() || r.index >= int(strokes.size()) || !animation.is_object()) return false;
        const std::string id = strokes[std::size_t(r.index)].value("id", "");
        return !id.empty() && animation.value("stroke", "") == id;
    };
    ItemAction animate;
    animate.id = "animate";
    animate.kind = "stroke";
    animate.label = [animated](const ItemRef& r, const LoadedDocument& doc) {
        return animated(r, doc) ? QString("Stop the animation") : QString("Animate a light along this stroke");
    };
    animate.tip = "The output becomes a clip: a light moving along this stroke (frames, fps, output and its progress "
                  "curve in the inspector, with nothing selected); the timeline plays it";
    animate.apply = [animated](const ItemRef& r, const LoadedDocument& doc) -> Expected<DocumentEdit> {
        if (animated(r, doc)) return DocumentEdit{{{"/animation", json()}}, "Stop the animation", std::nullopt};
        json strokes = doc.root.value("strokes", json::array());
        if (!strokes.is_array() || r.index < 0 || r.index >= int(strokes.size())) return Error::badInput("No such stroke.");
        DocumentEdit e{{}, "Animate a light along a stroke", r};
        std::string id = strokes[std::size_t(r.index)].value("id", "");
        if (id.empty()) {
            // The animation names its stroke by id: give it one no other stroke has.
            for (int n = r.index + 1; id.empty(); ++n) {
                const std::string candidate = "stroke" + std::to_string(n);
                bool taken = false;
                for (const json& s : strokes) taken = taken || (s.is_object() && s.value("id", "") == candidate);
                if (!taken) id = candidate;
            }
            strokes[std::size_t(r.index)]["id"] = id;
            e.values.emplace_back("/strokes", strokes);
        }
        json animation = doc.root.value("animation", json());
        if (!animation.is_object()) animation = {{"frames", 48}, {"fps", 24.0}, {"output", "short"}};
        animation["stroke"] = id;
        e.values.emplace_back("/animation", animation);
        return e;
    };
    spec.itemActions = {animate};
    spec.outputClip = [](const json& root) -> std::optional<std::pair<int, double>> {
        const json a = root.value("animation", json());
        if (!a.is_object()) return std::nullopt;
        const json frames = a.value("frames", json(48)), fps = a.value("fps", json(24.0));
        return std::make_pair(frames.is_number_integer() ? std::max(1, frames.get<int>()) : 48,
                              fps.is_number() ? fps.get<double>() : 24.0);
    };
    // What the preparation noticed, with the frames concerned, in a window of its own.
    PageWindow problems;
    problems.id = "problems";
    problems.label = "Capture problems";
    problems.tip = "What the preparation noticed in the capture (the light lost or hidden, the person's side guessed), "
                   "with the frames concerned";
    problems.make = [](EditSession* session) -> QWidget* {
        auto* tree = new QTreeWidget;
        tree->setObjectName("captureProblems");
        tree->setColumnCount(2);
        tree->setHeaderLabels({"Problem", "Frames"});
        tree->header()->setStretchLastSection(false);
        tree->header()->setSectionResizeMode(0, QHeaderView::Stretch);
        tree->header()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
        tree->setRootIsDecorated(false);
        tree->setWordWrap(true);
        tree->setTextElideMode(Qt::ElideNone);
        tree->setMinimumSize(760, 200);
        // Filled from the prepared capture; looked at again every second while the capture is
        // being prepared, and when the document changes.
        auto* timer = new QTimer(tree);
        timer->setInterval(1000);
        auto refresh = [tree, session, timer] {
            const LoadedDocument doc = session->project()->loaded();
            auto bundle = lightpaint::preparedCapture(doc);
            tree->clear();
            if (!bundle) {
                tree->addTopLevelItem(new QTreeWidgetItem(QStringList{"The capture is not prepared yet.", ""}));
                timer->start();
                return;
            }
            timer->stop();
            const auto& list = (*bundle)->problems();
            if (list.empty()) tree->addTopLevelItem(new QTreeWidgetItem(QStringList{"No problems found.", ""}));
            for (const lightpaint::PreparationProblem& p : list) {
                QStringList frames;
                for (int f : p.frames) frames << QString::number(f);
                const QString video = (*bundle)->layers().size() > 1 ? QString("Video %1: ").arg(p.layer + 1) : QString();
                auto* item = new QTreeWidgetItem(QStringList{video + QString::fromStdString(p.message), frames.join(", ")});
                item->setData(0, Qt::UserRole, QString::fromStdString(p.kind));
                item->setToolTip(0, item->text(0));
                item->setToolTip(1, item->text(1));
                tree->addTopLevelItem(item);
            }
        };
        QObject::connect(timer, &QTimer::timeout, tree, refresh);
        QObject::connect(session->project(), &Project::changed, tree, [refresh](const QString& pointer) {
            if (pointer.startsWith("/capture") || pointer.isEmpty() || pointer == "/") refresh();
        });
        refresh();
        return tree;
    };
    spec.pageWindows = {problems};
    registerEditorSpec("lightpaint", spec);
}

}  // namespace tl::app::editors
