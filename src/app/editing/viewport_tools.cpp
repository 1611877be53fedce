#include "app/editing/viewport_tools.h"

#include <QFontMetricsF>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QPointer>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "app/editing/edit_session.h"
#include "app/project.h"
#include "app/viewport.h"
#include "core/geometry/polyline.h"
#include "core/geometry/spline.h"

namespace tl::app::editing {

using nlohmann::json;

namespace {
constexpr double kHandlePx = 7.0;    // handle squares, screen pixels
constexpr double kHitPx = 6.0;       // how near a line or handle a click counts as on it
constexpr double kDragPx = 3.0;      // a press that moves less is a click
constexpr double kMinBrush = 0.5, kMaxBrush = 1000.0;

double distanceToSegment(QPointF q, QPointF a, QPointF b) {
    return tl::distanceToSegment(glm::vec2(q.x(), q.y()), glm::vec2(a.x(), a.y()), glm::vec2(b.x(), b.y()));
}

std::vector<glm::vec2> toGlm(const std::vector<QPointF>& p) {
    std::vector<glm::vec2> out;
    for (const QPointF& q : p) out.emplace_back(float(q.x()), float(q.y()));
    return out;
}

std::vector<QPointF> fromGlm(const std::vector<glm::vec2>& p) {
    std::vector<QPointF> out;
    for (const glm::vec2& q : p) out.emplace_back(q.x, q.y);
    return out;
}

QRectF rectOf(const Geometry& g) {
    if (g.points.size() < 2) return {};
    return QRectF(g.points[0], g.points[1]).normalized();
}
}  // namespace

ViewportTools::ViewportTools(Viewport* viewport, EditSession* session, QObject* parent)
    : QObject(parent), m_viewport(viewport), m_session(session) {
    m_viewport->installEventFilter(this);
    m_overlayId = m_viewport->addOverlay([this](QPainter& p, const QTransform& t) { paint(p, t); });
    connect(session, &EditSession::selectionChanged, this, &ViewportTools::changed);
    connect(session, &EditSession::viewStateChanged, this, &ViewportTools::changed);
    if (const EditorSpec* spec = session->spec(); spec && spec->subscribe)
        spec->subscribe([viewport = QPointer<Viewport>(viewport)] {
            // From any thread: the repaint is queued to the viewport's.
            if (viewport) QMetaObject::invokeMethod(viewport, [viewport] { if (viewport) viewport->update(); }, Qt::QueuedConnection);
        });
    setTool(ToolId::Select);
}

ViewportTools::~ViewportTools() {
    m_viewport->removeEventFilter(this);
    m_viewport->removeOverlay(m_overlayId);
}

QList<ToolId> ViewportTools::availableTools() const {
    QList<ToolId> out{ToolId::Select};
    for (ToolId t : {ToolId::Rectangle, ToolId::Brush, ToolId::Erase, ToolId::Pen, ToolId::Lasso, ToolId::Line, ToolId::Probe})
        if (m_session->spec() && m_session->spec()->binding(t)) out.push_back(t);
    out.push_back(ToolId::Hand);
    return out;
}

QList<ViewportTools::ToolEntry> ViewportTools::toolEntries() const {
    QList<ToolEntry> out{{ToolId::Select, -1, toolName(ToolId::Select), toolTitle(ToolId::Select), toolKey(ToolId::Select)}};
    if (const EditorSpec* spec = m_session->spec())
        for (int i = 0; i < int(spec->tools.size()); ++i) {
            const ToolBinding& b = spec->tools[std::size_t(i)];
            out.push_back({b.tool, i, b.toolName(), b.toolTitle(), b.shortcut()});
        }
    out.push_back({ToolId::Hand, -1, toolName(ToolId::Hand), toolTitle(ToolId::Hand), toolKey(ToolId::Hand)});
    return out;
}

const ToolBinding* ViewportTools::activeBinding() const {
    const EditorSpec* spec = m_session->spec();
    return spec && m_binding >= 0 && m_binding < int(spec->tools.size()) ? &spec->tools[std::size_t(m_binding)] : nullptr;
}

QString ViewportTools::toolNamed() const {
    if (const ToolBinding* b = activeBinding()) return b->toolName();
    return toolName(m_tool);
}

bool ViewportTools::setToolNamed(const QString& name) {
    for (const ToolEntry& e : toolEntries())
        if (e.name == name) {
            cancelGesture();
            m_tool = e.tool;
            m_binding = e.binding;
            m_viewport->setLeftButtonPans(m_tool == ToolId::Hand);
            updateCursor();
            emit toolChanged(m_tool);
            emit hintChanged(hint());
            changed();
            return true;
        }
    return false;
}

bool ViewportTools::setTool(ToolId t) {
    if (!availableTools().contains(t)) return false;
    for (const ToolEntry& e : toolEntries())
        if (e.tool == t) return setToolNamed(e.name);
    cancelGesture();
    m_tool = t;
    m_viewport->setLeftButtonPans(t == ToolId::Hand);
    updateCursor();
    emit toolChanged(t);
    emit hintChanged(hint());
    changed();
    return true;
}

void ViewportTools::setBrushWidth(double px) {
    m_brushWidth = std::clamp(px, kMinBrush, kMaxBrush);
    emit hintChanged(hint());
    changed();
}

QString ViewportTools::hint() const {
    const ToolBinding* b = activeBinding();
    const QString what = b && !b->hint.isEmpty() ? b->hint : QString();
    switch (m_tool) {
    case ToolId::Select:
        return "Click to select, drag to move · drag a point to move it · double-click a path to insert a point · "
               "Delete removes · arrows nudge (Shift: 10 px) · Ctrl+A / Ctrl+D all / none";
    case ToolId::Rectangle: return (what.isEmpty() ? "Drag to draw a rectangle" : what) + " · Esc cancels";
    case ToolId::Brush:
    case ToolId::Erase:
        return QString("%1 · [ ] size (%2 px) · Esc cancels")
            .arg(what.isEmpty() ? "Drag to paint" : what)
            .arg(m_brushWidth, 0, 'g', 4);
    case ToolId::Pen:
        return (what.isEmpty() ? "Click points" : what) +
               " · drag for a curved point · Enter or double-click finishes · Backspace removes the last point · Esc cancels";
    case ToolId::Lasso:
        return (what.isEmpty() ? "Drag around an area" : what) + " · Alt: click by click, Enter finishes · Esc cancels";
    case ToolId::Hand: return "Drag to pan · wheel zooms";
    case ToolId::Line: return (what.isEmpty() ? "Drag from one point to another" : what) + " · Esc cancels";
    case ToolId::Probe: return (what.isEmpty() ? "Click a pixel to read it" : what) + " · drag to follow · Esc hides";
    }
    return {};
}

bool ViewportTools::overlayShown(const QString& id) const {
    if (auto it = m_overlayShown.find(id); it != m_overlayShown.end()) return it.value();
    if (const EditorSpec* spec = m_session->spec())
        for (const OverlayLayer& o : spec->overlays)
            if (o.id == id) return o.shownByDefault;
    return false;
}

void ViewportTools::setOverlayShown(const QString& id, bool on) {
    m_overlayShown[id] = on;
    m_viewport->update();
}

double ViewportTools::overlayOpacity(const QString& id) const {
    if (auto it = m_overlayOpacity.find(id); it != m_overlayOpacity.end()) return it.value();
    if (const EditorSpec* spec = m_session->spec())
        for (const OverlayLayer& o : spec->overlays)
            if (o.id == id) return o.defaultOpacity;
    return 1.0;
}

void ViewportTools::setOverlayOpacity(const QString& id, double opacity) {
    m_overlayOpacity[id] = std::clamp(opacity, 0.0, 1.0);
    m_viewport->update();
}

json ViewportTools::options() const {
    const ToolBinding* b = activeBinding();
    json values = json::object();
    if (!b || !b->options.is_array()) return values;
    const auto set = m_options.find(m_binding);
    for (const json& f : b->options) {
        const std::string key = f.value("key", "");
        if (key.empty()) continue;
        values[key] = set != m_options.end() && set->second.contains(key) ? set->second[key] : f.value("default", json());
    }
    return values;
}

void ViewportTools::setOption(const std::string& key, const json& value) {
    m_options[m_binding][key] = value;
    emit optionsChanged();
}

void ViewportTools::cancelGesture() {
    if (m_mode == Mode::Idle) return;
    const bool wasLive = liveItem().has_value();
    m_mode = Mode::Idle;
    m_points.clear();
    m_times.clear();
    m_curved.clear();
    m_moveDelta = {};
    m_pointIndex = -1;
    m_polygonByClicks = false;
    const ToolBinding* b = activeBinding();
    const bool liveEdit = b && b->live && b->edit;
    returnBorrowedTool();
    changed();
    if (wasLive || liveEdit) emit liveItemChanged();
}

void ViewportTools::stepChoice(const ToolBinding& b, const std::string& key) {
    for (const json& f : b.options) {
        if (f.value("key", "") != key || !f.contains("values") || !f["values"].is_array() || f["values"].empty()) continue;
        const json& values = f["values"];
        const json now = options().value(key, json());
        std::size_t next = 0;
        for (std::size_t i = 0; i < values.size(); ++i)
            if (values[i].value("value", json()) == now) next = (i + 1) % values.size();
        setOption(key, values[next].value("value", json()));
        emit hintChanged(QString::fromStdString(f.value("label", key) + ": " + values[next].value("label", "")));
        return;
    }
}

void ViewportTools::updateCursor() {
    switch (m_tool) {
    case ToolId::Select: m_viewport->setCursor(Qt::ArrowCursor); break;
    case ToolId::Hand: m_viewport->setCursor(Qt::OpenHandCursor); break;
    default: m_viewport->setCursor(Qt::CrossCursor); break;
    }
}

void ViewportTools::changed() { m_viewport->update(); }

QPointF ViewportTools::toImage(QPointF w) const { return m_viewport->imageToWidget(Viewport::A).inverted().map(w); }

bool ViewportTools::eventFilter(QObject* watched, QEvent* event) {
    if (watched != m_viewport) return false;
    const QEvent::Type type = event->type();
    if (type == QEvent::Leave) {
        m_hover.reset();
        changed();
        return false;
    }
    if (type != QEvent::MouseButtonPress && type != QEvent::MouseMove && type != QEvent::MouseButtonRelease &&
        type != QEvent::MouseButtonDblClick)
        return false;
    auto* raw = static_cast<QMouseEvent*>(event);
    // Over the render (side by side) a tool works as over the input: the same image point.
    QMouseEvent e(type, overA(raw->position()), raw->globalPosition(), raw->button(), raw->buttons(), raw->modifiers());
    switch (type) {
    case QEvent::MouseButtonPress:
        if (e.button() != Qt::LeftButton || m_tool == ToolId::Hand) return false;
        if (m_mode == Mode::Idle && m_viewport->isOnWipeDivider(raw->position())) return false;
        press(&e);
        return true;
    case QEvent::MouseMove:
        m_hover = raw->position();
        move(&e);
        changed();
        return false;  // the viewport keeps its readout and middle-button pan
    case QEvent::MouseButtonRelease:
        if (e.button() != Qt::LeftButton || m_tool == ToolId::Hand || m_mode == Mode::Idle) return false;
        release(&e);
        return true;
    default:  // double-click
        if (e.button() != Qt::LeftButton || m_tool == ToolId::Hand) return false;
        doubleClick(&e);
        return true;
    }
}

void ViewportTools::press(QMouseEvent* e) {
    m_viewport->setFocus();
    m_pressWidget = e->position();
    m_pressImage = m_lastImage = toImage(e->position());
    m_dragged = false;
    if (const EditorSpec* spec = m_session->spec(); spec && m_tool == ToolId::Select && m_mode == Mode::Idle) {
        // A binding's modifiers held: this one drag is that binding's gesture.
        for (std::size_t i = 0; i < spec->tools.size(); ++i) {
            const Qt::KeyboardModifiers mods = spec->tools[i].dragModifiers;
            if (mods == Qt::NoModifier || (e->modifiers() & mods) != mods) continue;
            m_borrowedFrom = std::make_pair(m_tool, m_binding);
            m_tool = spec->tools[i].tool;
            m_binding = int(i);
            break;
        }
    }
    switch (m_tool) {
    case ToolId::Rectangle:
    case ToolId::Line:
        m_mode = Mode::Drawing;
        m_points = {m_pressImage, m_pressImage};
        break;
    case ToolId::Brush:
    case ToolId::Erase:
        m_mode = Mode::Drawing;
        m_points = {m_pressImage};
        m_times = {0.0};
        m_gestureClock.start();
        break;
    case ToolId::Lasso:
        if (e->modifiers() & Qt::AltModifier || m_polygonByClicks) {
            // Click by click: each press places a point; a click on the first point closes.
            if (m_mode == Mode::Pen && m_points.size() >= 3) {
                const QPointF first = m_viewport->imageToWidget(Viewport::A).map(m_points.front());
                if (QLineF(first, e->position()).length() <= kHitPx) return finishCreating();
            }
            m_polygonByClicks = true;
            m_mode = Mode::Pen;
            m_points.push_back(m_pressImage);
        } else {
            m_mode = Mode::Drawing;
            m_points = {m_pressImage};
        }
        break;
    case ToolId::Pen:
        m_mode = Mode::Pen;
        m_points.push_back(m_pressImage);
        break;
    case ToolId::Select: {
        if (auto h = handleAt(e->position())) {
            m_mode = Mode::MovingPoint;
            m_pointItem = h->first;
            m_pointIndex = h->second;
            m_pointTo = handlesOf(m_session->geometry(h->first))[std::size_t(h->second)];
            m_session->setSelection({h->first}, h->second);
            break;
        }
        if (auto f = transformFrame()) {
            // A corner of the frame scales about the shape's centroid; the handle above rotates.
            const QPointF corners[] = {f->box.topLeft(), f->box.topRight(), f->box.bottomRight(), f->box.bottomLeft()};
            int hit = -1;
            for (int i = 0; i < 4; ++i)
                if (QLineF(corners[i], e->position()).length() <= kHitPx) hit = i;
            if (QLineF(f->rotateHandle, e->position()).length() <= kHitPx + 1) hit = 4;
            if (hit >= 0) {
                m_mode = Mode::Transforming;
                m_pointItem = f->item;
                m_rotating = hit == 4;
                m_transformCentre = f->centre;
                m_transform = {};
                break;
            }
        }
        const bool add = e->modifiers() & (Qt::ShiftModifier | Qt::ControlModifier);
        if (auto r = itemAt(e->position())) {
            QList<ItemRef> sel = m_session->selection();
            if (add) {
                if (sel.contains(*r)) sel.removeAll(*r);
                else sel.push_back(*r);
                m_session->setSelection(sel);
            } else if (!sel.contains(*r)) {
                m_session->setSelection({*r});
            }
            m_mode = m_session->isSelected(*r) ? Mode::MovingItems : Mode::Idle;
            m_moveDelta = {};
            break;
        }
        m_mode = Mode::RubberBand;
        m_bandBase = add ? m_session->selection() : QList<ItemRef>{};
        if (!add) m_session->setSelection({});
        break;
    }
    case ToolId::Hand: break;
    case ToolId::Probe:
        m_mode = Mode::Probing;
        probeAt(m_pressImage);
        break;
    }
    changed();
}

void ViewportTools::probeAt(QPointF imagePoint) {
    const EditorSpec* spec = m_session->spec();
    if (!spec || !spec->probe) return;
    m_probePoint = imagePoint;
    m_probe = spec->probe(m_session->project()->loaded(), imagePoint, m_session->frame());
    emit probeChanged();
}

void ViewportTools::clearProbe() {
    if (!m_probe && !m_probePoint) return;
    m_probe.reset();
    m_probePoint.reset();
    emit probeChanged();
    changed();
}

void ViewportTools::move(QMouseEvent* e) {
    if (m_mode == Mode::Idle) return;
    const QPointF ip = toImage(e->position());
    if (QLineF(e->position(), m_pressWidget).length() > kDragPx) m_dragged = true;
    switch (m_mode) {
    case Mode::Drawing:
        if (m_tool == ToolId::Rectangle || m_tool == ToolId::Line) {
            m_points[1] = ip;
            if (const ToolBinding* b = activeBinding(); b && b->live) emit liveItemChanged();
        } else {
            // A new point once the cursor has moved a screen pixel: as fine as the user can see.
            const QPointF last = m_viewport->imageToWidget(Viewport::A).map(m_points.back());
            if (QLineF(last, e->position()).length() >= 1.0) {
                m_points.push_back(ip);
                m_times.push_back(m_gestureClock.isValid() ? m_gestureClock.nsecsElapsed() * 1e-9 : 0.0);
                if (const ToolBinding* b = activeBinding(); b && b->live) emit liveItemChanged();
            }
        }
        break;
    case Mode::Pen:
        // A drag while placing a pen point makes it a curved point (the path runs smoothly through it).
        if ((e->buttons() & Qt::LeftButton) && m_dragged && m_tool == ToolId::Pen &&
            (m_curved.empty() || m_curved.back() != int(m_points.size()) - 1))
            m_curved.push_back(int(m_points.size()) - 1);
        break;
    case Mode::MovingItems: m_moveDelta = ip - m_pressImage; break;
    case Mode::Probing: probeAt(ip); break;
    case Mode::Transforming: {
        const QPointF from = m_pressWidget - m_transformCentre, to = e->position() - m_transformCentre;
        if (m_rotating) {
            m_transform.rotationDeg = (std::atan2(to.y(), to.x()) - std::atan2(from.y(), from.x())) * 180.0 / M_PI;
            if (e->modifiers() & Qt::ShiftModifier) m_transform.rotationDeg = std::round(m_transform.rotationDeg / 15.0) * 15.0;
        } else {
            const double a = std::hypot(from.x(), from.y()), b = std::hypot(to.x(), to.y());
            m_transform.scale = a > 1e-6 ? std::max(0.01, b / a) : 1.0;
        }
        break;
    }
    case Mode::MovingPoint:
        m_pointTo = ip;
        m_keepAspect = e->modifiers() & Qt::ShiftModifier;
        break;
    case Mode::RubberBand: {
        const QRectF band = QRectF(m_pressImage, ip).normalized();
        QList<ItemRef> sel = m_bandBase;
        for (const ItemRef& r : m_session->items()) {
            if (m_session->isHidden(r) || m_session->isLocked(r) || sel.contains(r)) continue;
            const Geometry g = m_session->geometry(r);
            bool inside = !g.points.empty();
            for (const QPointF& q : g.points) inside = inside && band.contains(q);
            if (inside) sel.push_back(r);
        }
        m_session->setSelection(sel);
        break;
    }
    case Mode::Idle: break;
    }
    m_lastImage = ip;
}

void ViewportTools::release(QMouseEvent* e) {
    const QPointF ip = toImage(e->position());
    switch (m_mode) {
    case Mode::Drawing:
        if (m_tool == ToolId::Rectangle || m_tool == ToolId::Line) {
            m_points[1] = ip;
            if (!m_dragged) return cancelGesture();  // a click draws no rectangle or line
        } else if (m_tool == ToolId::Lasso) {
            const ToolBinding* b = activeBinding();
            if (!m_dragged && b && b->edit && b->clicks) {
                // A click, for a binding that takes one (a hole picked by clicking on it).
                m_points = {m_pressImage};
                const Gesture g = gesture();
                m_mode = Mode::Idle;
                m_points.clear();
                m_times.clear();
                auto edit = b->edit(g, m_session->project()->loaded());
                if (!edit) emit hintChanged(QString::fromStdString(edit.error().message) + " · Esc cancels");
                else m_session->apply(*edit);
                returnBorrowedTool();
                changed();
                return;
            }
            if (m_points.size() < 3) return cancelGesture();
        } else if (m_points.size() == 1) {
            m_points.push_back(m_points.front());  // a click paints a dot: a stroke of two equal points
            m_times.push_back(m_times.empty() ? 0.0 : m_times.back());
        }
        finishCreating();
        break;
    case Mode::Probing:
        probeAt(ip);
        m_mode = Mode::Idle;
        break;
    case Mode::Transforming:
        if (m_dragged) commitMove();
        m_mode = Mode::Idle;
        m_transform = {};
        break;
    case Mode::MovingItems:
        m_moveDelta = ip - m_pressImage;
        if (m_dragged) commitMove();
        m_mode = Mode::Idle;
        m_moveDelta = {};
        break;
    case Mode::MovingPoint:
        m_pointTo = ip;
        m_keepAspect = e->modifiers() & Qt::ShiftModifier;
        if (m_dragged) commitMove();
        m_mode = Mode::Idle;
        m_pointIndex = -1;
        break;
    case Mode::RubberBand: m_mode = Mode::Idle; break;
    default: break;
    }
    changed();
}

void ViewportTools::doubleClick(QMouseEvent* e) {
    if (m_mode == Mode::Pen) {
        // The double-click's first press already placed the last point.
        finishCreating();
        return;
    }
    if (m_tool == ToolId::Select) {
        if (auto r = itemAt(e->position())) {
            const Geometry g = m_session->geometry(*r);
            if (g.shape == Shape::Polyline || g.shape == Shape::Polygon) insertPointAt(*r, toImage(e->position()));
        }
    }
}

Gesture ViewportTools::gesture() const {
    Gesture g;
    g.tool = m_tool;
    g.points = m_points;
    if (m_tool == ToolId::Pen) {
        g.controlPoints = m_points;
        g.curved = m_curved;
        if (!m_curved.empty()) g.points = fromGlm(sampleCatmullRomAt(toGlm(m_points), m_curved, {.maxDeviationPx = 0.25f}));
    }
    g.width = (m_tool == ToolId::Brush || m_tool == ToolId::Erase) ? m_brushWidth : 0.0;
    if ((m_tool == ToolId::Brush || m_tool == ToolId::Erase) && m_times.size() == m_points.size()) g.times = m_times;
    g.options = options();
    if (const ToolBinding* b = activeBinding())
        if (const ItemKind* k = m_session->kind(b->kind)) {
            if (isNested(*k)) g.parent = m_session->activeParent(*k);
            else
                for (const ItemRef& r : m_session->selection())
                    if (r.kind == k->id) g.parent = r.index;  // the selected item of the binding's own kind
        }
    g.time = m_session->frame();
    return g;
}

json ViewportTools::itemOf(const ToolBinding& b, const ItemKind& k, const Gesture& g) const {
    json item = k.create(g, m_session->frame());
    if (item.is_object() && b.itemTemplate.is_object()) {
        json merged = b.itemTemplate;
        merged.merge_patch(item);
        item = merged;
    }
    return item;
}

std::optional<ViewportTools::LiveItem> ViewportTools::liveItem() const {
    if (m_mode != Mode::Drawing || m_points.size() < 2) return std::nullopt;
    const ToolBinding* b = activeBinding();
    const ItemKind* k = b && b->live && !b->edit ? m_session->kind(b->kind) : nullptr;
    if (!k || isNested(*k)) return std::nullopt;
    return LiveItem{k->id, itemOf(*b, *k, gesture())};
}

std::optional<DocumentEdit> ViewportTools::liveEdit() const {
    if (m_mode != Mode::Drawing || m_points.size() < 2) return std::nullopt;
    const ToolBinding* b = activeBinding();
    if (!b || !b->live || !b->edit) return std::nullopt;
    auto edit = b->edit(gesture(), m_session->project()->loaded());
    if (!edit) return std::nullopt;
    return *edit;
}

void ViewportTools::returnBorrowedTool() {
    if (!m_borrowedFrom) return;
    std::tie(m_tool, m_binding) = *m_borrowedFrom;
    m_borrowedFrom.reset();
}

void ViewportTools::finishCreating() {
    const ToolBinding* b = activeBinding();
    const ItemKind* k = b && !b->edit ? m_session->kind(b->kind) : nullptr;
    const Gesture g = gesture();
    const bool enough = m_tool == ToolId::Lasso ? g.points.size() >= 3 : g.points.size() >= 2;
    m_mode = Mode::Idle;
    m_points.clear();
    m_times.clear();
    m_curved.clear();
    m_polygonByClicks = false;
    if (b && b->live) emit liveItemChanged();
    if (b && b->edit && enough) {
        // The mode changes the document itself (a motion drawn from an object).
        auto edit = b->edit(g, m_session->project()->loaded());
        if (!edit) emit hintChanged(QString::fromStdString(edit.error().message) + " · Esc cancels");
        else m_session->apply(*edit);
    } else if (k && enough) {
        const json item = itemOf(*b, *k, g);
        const int parent = m_session->activeParent(*k);
        if (isNested(*k) && parent < 0) {
            // A nested item needs its parent: the user picks it first (the hint says so).
            emit hintChanged("Select the item this " + itemName(*k, json(), -1).section(' ', 0, 0).toLower() +
                             " belongs to first · Esc cancels");
        } else {
            m_session->addItem(k->id, item, parent);
        }
    }
    returnBorrowedTool();
    changed();
}

void ViewportTools::commitMove() {
    if (m_mode == Mode::Transforming) {
        const ItemKind* k = m_session->kind(m_pointItem.kind);
        if (!k || !k->transform) return;
        json item = m_session->item(m_pointItem);
        k->transform(item, m_transform, m_session->frame());
        m_session->replaceItem(m_pointItem, item);
        return;
    }
    if (m_mode == Mode::MovingPoint) {
        const ItemKind* k = m_session->kind(m_pointItem.kind);
        if (!k) return;
        json item = m_session->item(m_pointItem);
        k->setGeometry(item, withHandleMoved(m_session->geometry(m_pointItem), m_pointIndex, m_pointTo), m_session->frame());
        m_session->replaceItem(m_pointItem, item);
        return;
    }
    nudge(m_moveDelta);
}

void ViewportTools::nudge(QPointF delta) {
    QList<ItemRef> refs;
    QList<json> after;
    for (const ItemRef& r : m_session->selection()) {
        const ItemKind* k = m_session->kind(r.kind);
        if (!k || m_session->isLocked(r)) continue;
        json item = m_session->item(r);
        if (k->transform) {
            k->transform(item, ShapeTransform{delta}, m_session->frame());
        } else {
            Geometry g = m_session->geometry(r);
            for (QPointF& q : g.points) q += delta;
            k->setGeometry(item, g, m_session->frame());
        }
        refs.push_back(r);
        after.push_back(item);
    }
    if (!refs.isEmpty()) m_session->replaceItems(refs, after);
}

void ViewportTools::insertPointAt(const ItemRef& r, QPointF q) {
    const ItemKind* k = m_session->kind(r.kind);
    if (!k) return;
    Geometry g = m_session->geometry(r);
    if (g.points.size() < 2) return;
    const std::size_t n = g.points.size();
    const std::size_t segments = g.shape == Shape::Polygon ? n : n - 1;
    std::size_t best = 0;
    double bestD = 1e300;
    for (std::size_t i = 0; i < segments; ++i) {
        const double d = distanceToSegment(q, g.points[i], g.points[(i + 1) % n]);
        if (d < bestD) bestD = d, best = i;
    }
    g.points.insert(g.points.begin() + std::ptrdiff_t(best + 1), q);
    json item = m_session->item(r);
    k->setGeometry(item, g, m_session->frame());
    m_session->replaceItem(r, item);
    m_session->setSelection({r}, int(best + 1));
}

void ViewportTools::deleteSelection() {
    const QList<ItemRef> sel = m_session->selection();
    if (sel.isEmpty()) return;
    if (sel.size() == 1 && m_session->selectedPoint() >= 0) {
        // Delete removes the selected point while the item keeps enough of them to be drawn.
        const ItemRef r = sel.front();
        const ItemKind* k = m_session->kind(r.kind);
        Geometry g = m_session->geometry(r);
        const std::size_t least = g.shape == Shape::Polygon ? 4 : 3;
        if (k && g.shape != Shape::Rect && g.points.size() >= least) {
            g.points.erase(g.points.begin() + m_session->selectedPoint());
            json item = m_session->item(r);
            k->setGeometry(item, g, m_session->frame());
            m_session->replaceItem(r, item);
            m_session->setSelection({r});
            return;
        }
    }
    m_session->removeItems(sel);
}

bool ViewportTools::handleKey(QKeyEvent* e) {
    const Qt::KeyboardModifiers mods = e->modifiers() & ~Qt::KeypadModifier;
    const int key = e->key();
    if (mods == Qt::ControlModifier && key == Qt::Key_A) {
        QList<ItemRef> all;
        for (const ItemRef& r : m_session->items())
            if (!m_session->isHidden(r) && !m_session->isLocked(r)) all.push_back(r);
        m_session->setSelection(all);
        return true;
    }
    if (mods == Qt::ControlModifier && key == Qt::Key_D) {
        m_session->setSelection({});
        return true;
    }
    if (mods & ~Qt::ShiftModifier) return false;
    if (key == Qt::Key_Escape) {
        if (m_mode != Mode::Idle) cancelGesture();
        else if (m_probe) clearProbe();
        else if (!m_session->selection().isEmpty()) m_session->setSelection({});
        else return false;
        return true;
    }
    if (m_mode == Mode::Pen) {
        if (key == Qt::Key_Return || key == Qt::Key_Enter) {
            finishCreating();
            return true;
        }
        if (key == Qt::Key_Backspace) {
            m_points.pop_back();
            if (!m_curved.empty() && m_curved.back() >= int(m_points.size())) m_curved.pop_back();
            if (m_points.empty()) cancelGesture();
            changed();
            return true;
        }
    }
    if (m_mode != Mode::Idle) return true;  // no tool switch or edit in the middle of a gesture
    if (key == Qt::Key_BracketLeft || key == Qt::Key_BracketRight) {
        if (m_tool != ToolId::Brush && m_tool != ToolId::Erase) return false;
        setBrushWidth(key == Qt::Key_BracketRight ? m_brushWidth * 1.25 : m_brushWidth / 1.25);
        return true;
    }
    if ((key == Qt::Key_Delete || key == Qt::Key_Backspace) && !m_session->selection().isEmpty()) {
        deleteSelection();
        return true;
    }
    if (m_tool == ToolId::Select && !m_session->selection().isEmpty() &&
        (key == Qt::Key_Left || key == Qt::Key_Right || key == Qt::Key_Up || key == Qt::Key_Down)) {
        const double step = mods & Qt::ShiftModifier ? 10.0 : 1.0;
        nudge(QPointF(key == Qt::Key_Left ? -step : key == Qt::Key_Right ? step : 0,
                      key == Qt::Key_Up ? -step : key == Qt::Key_Down ? step : 0));
        return true;
    }
    if (mods == Qt::NoModifier) {
        if (const ToolBinding* b = activeBinding(); b && !b->cycleKey.isNull() && key == b->cycleKey.unicode()) {
            stepChoice(*b, b->cycleOption);
            return true;
        }
        for (const ToolEntry& t : toolEntries())
            if (key == t.key.unicode()) return setToolNamed(t.name), true;
    }
    return false;
}

std::vector<QPointF> ViewportTools::handlesOf(const Geometry& g) const {
    if (g.shape == Shape::Rect) {
        const QRectF r = rectOf(g);
        if (r.isNull() && g.points.size() < 2) return {};
        return {r.topLeft(), r.topRight(), r.bottomRight(), r.bottomLeft()};
    }
    return g.points;
}

Geometry ViewportTools::withHandleMoved(const Geometry& g, int handle, QPointF to) const {
    Geometry out = g;
    if (g.shape == Shape::Rect) {
        QRectF r = rectOf(g);
        if (m_keepAspect && r.width() > 0 && r.height() > 0) {
            // Shift: the rectangle keeps its aspect; the corner follows the larger of the two
            // moves and the opposite corner stays.
            const QPointF fixed = handle == 0 ? r.bottomRight() : handle == 1 ? r.bottomLeft() : handle == 2 ? r.topLeft() : r.topRight();
            const double aspect = r.height() / r.width();
            const QPointF d = to - fixed;
            const double w = std::max(std::abs(d.x()), std::abs(d.y()) / aspect);
            to = fixed + QPointF(d.x() < 0 ? -w : w, d.y() < 0 ? -w * aspect : w * aspect);
        }
        // Each corner moves its own two edges.
        if (handle == 0 || handle == 3) r.setLeft(to.x());
        else r.setRight(to.x());
        if (handle == 0 || handle == 1) r.setTop(to.y());
        else r.setBottom(to.y());
        r = r.normalized();
        out.points = {r.topLeft(), r.bottomRight()};
        return out;
    }
    if (handle >= 0 && handle < int(out.points.size())) out.points[std::size_t(handle)] = to;
    return out;
}

Geometry ViewportTools::shownGeometry(const ItemRef& r) const {
    Geometry g = m_session->geometry(r);
    if (m_mode == Mode::MovingItems && m_dragged && m_session->isSelected(r))
        for (QPointF& q : g.points) q += m_moveDelta;
    if (m_mode == Mode::MovingPoint && m_dragged && r == m_pointItem) g = withHandleMoved(g, m_pointIndex, m_pointTo);
    if (m_mode == Mode::Transforming && m_dragged && r == m_pointItem) g.points = transformed(g.points, m_transform);
    return g;
}

std::vector<QPointF> ViewportTools::transformed(std::vector<QPointF> points, const ShapeTransform& t) {
    QPointF c;
    for (const QPointF& q : points) c += q;
    if (!points.empty()) c /= double(points.size());
    const double a = t.rotationDeg * M_PI / 180.0, cs = std::cos(a), sn = std::sin(a);
    for (QPointF& q : points) {
        const QPointF d = (q - c) * t.scale;
        q = c + QPointF(cs * d.x() - sn * d.y(), sn * d.x() + cs * d.y()) + t.translate;
    }
    return points;
}

std::optional<ViewportTools::TransformFrame> ViewportTools::transformFrame() const {
    // The single selected item of a kind that keeps transforms, with two or more points.
    if (m_session->selection().size() != 1) return std::nullopt;
    const ItemRef r = m_session->selection().front();
    const ItemKind* k = m_session->kind(r.kind);
    if (!k || !k->transform || m_session->isLocked(r)) return std::nullopt;
    const Geometry g = m_session->geometry(r);
    if (g.points.size() < 2 || g.shape == Shape::Rect || g.shape == Shape::Point) return std::nullopt;
    const QTransform t = m_viewport->imageToWidget(Viewport::A);
    QRectF box;
    QPointF c;
    for (const QPointF& q : g.points) {
        const QPointF w = t.map(q);
        box = box.isNull() ? QRectF(w, QSizeF(0.001, 0.001)) : box.united(QRectF(w, QSizeF(0.001, 0.001)));
        c += w;
    }
    c /= double(g.points.size());
    // At least a few pixels of frame around the shape, so a straight line still has corners.
    const double pad = 8.0 + g.width * t.m11() / 2.0;
    box.adjust(-pad, -pad, pad, pad);
    return TransformFrame{r, box, c, QPointF(box.center().x(), box.top() - 22.0)};
}

std::optional<ItemRef> ViewportTools::itemAt(QPointF w) const {
    const QTransform t = m_viewport->imageToWidget(Viewport::A);
    const QList<ItemRef> all = m_session->items();
    // First what is drawn under the pointer (a line, a point, a rectangle's edge), topmost
    // first; then the mode's regions (an object's segmented pixels); then the inside of
    // rectangles and polygons, so an object inside GrabCut's rectangle is picked by a click on it.
    std::optional<ItemRef> inside;
    for (auto it = all.rbegin(); it != all.rend(); ++it) {  // the last drawn is on top
        const ItemRef& r = *it;
        if (m_session->isHidden(r) || m_session->isLocked(r)) continue;
        const Geometry g = m_session->geometry(r);
        if (g.points.empty()) continue;
        std::vector<QPointF> s;
        for (const QPointF& q : g.points) s.push_back(t.map(q));
        const double reach = std::max(kHitPx, g.width * t.m11() / 2.0);
        if (g.shape == Shape::Rect) {
            if (s.size() < 2) continue;
            const QRectF box = QRectF(s[0], s[1]).normalized();
            if (box.adjusted(-kHitPx, -kHitPx, kHitPx, kHitPx).contains(w)) {
                if (!box.adjusted(kHitPx, kHitPx, -kHitPx, -kHitPx).contains(w)) return r;  // on an edge
                if (!inside) inside = r;
            }
            continue;
        }
        if (g.shape == Shape::Polygon && s.size() >= 3 && !inside) {
            QPolygonF poly(QList<QPointF>(s.begin(), s.end()));
            if (poly.containsPoint(w, Qt::OddEvenFill)) inside = r;
        }
        if (s.size() == 1 && QLineF(s[0], w).length() <= reach) return r;
        const std::size_t segments = g.shape == Shape::Polygon ? s.size() : s.size() - 1;
        for (std::size_t i = 0; i < segments; ++i)
            if (distanceToSegment(w, s[i], s[(i + 1) % s.size()]) <= reach) return r;
    }
    if (const EditorSpec* spec = m_session->spec(); spec && spec->pick)
        if (auto r = spec->pick(m_session->project()->loaded(), t.inverted().map(w));
            r && m_session->exists(*r) && !m_session->isHidden(*r) && !m_session->isLocked(*r))
            return r;
    return inside;
}

std::optional<std::pair<ItemRef, int>> ViewportTools::handleAt(QPointF w) const {
    const QTransform t = m_viewport->imageToWidget(Viewport::A);
    for (const ItemRef& r : m_session->selection()) {
        if (m_session->isLocked(r)) continue;
        const std::vector<QPointF> h = handlesOf(m_session->geometry(r));
        for (std::size_t i = 0; i < h.size(); ++i)
            if (QLineF(t.map(h[i]), w).length() <= kHitPx) return std::make_pair(r, int(i));
    }
    return std::nullopt;
}

void ViewportTools::paint(QPainter& p, const QTransform& t) {
    m_drawnHandles.clear();
    paintOver(p, t, true);
    // Side by side, the items are drawn over the render too, where the tools work as well.
    if (m_viewport->compare() == Viewport::Compare::SideBySide) paintOver(p, m_viewport->imageToWidget(Viewport::B), false);
    // The brush's width as a circle under the cursor.
    if ((m_tool == ToolId::Brush || m_tool == ToolId::Erase) && m_hover) {
        const double r = std::max(1.0, m_brushWidth * t.m11() / 2.0);
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(QColor(0, 0, 0, 160), 3.0));
        p.drawEllipse(*m_hover, r, r);
        p.setPen(QPen(m_tool == ToolId::Erase ? QColor(255, 120, 120) : QColor(255, 255, 255), 1.2));
        p.drawEllipse(*m_hover, r, r);
    }
}

void ViewportTools::paintOver(QPainter& p, const QTransform& t, bool record) {
    p.setRenderHint(QPainter::Antialiasing);
    const EditorSpec* spec = m_session->spec();
    auto drawGeometry = [&](const Geometry& g, QColor c, bool selected, bool dashed) {
        if (g.points.empty()) return;
        std::vector<QPointF> s;
        const std::vector<QPointF> drawn =
            g.curve && g.points.size() >= 3 ? fromGlm(sampleCatmullRom(toGlm(g.points), {.maxDeviationPx = 0.25f})) : g.points;
        for (const QPointF& q : drawn) s.push_back(t.map(q));
        const double screenWidth = g.width * t.m11();
        // A brush stroke shows its width as a translucent band under a constant-width centre line.
        if (screenWidth > 2.0 && g.shape == Shape::Polyline) {
            QColor band = c;
            band.setAlpha(70);
            p.setPen(QPen(band, screenWidth, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
            QPainterPath path(s[0]);
            for (std::size_t i = 1; i < s.size(); ++i) path.lineTo(s[i]);
            if (s.size() == 1 || (s.size() == 2 && s[0] == s[1])) p.drawPoint(s[0]);
            else p.drawPath(path);
        }
        QPen pen(c, selected ? 2.0 : 1.5, dashed ? Qt::DashLine : Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin);
        p.setBrush(Qt::NoBrush);
        // A dark outline under the line keeps it visible on bright images.
        QPen under(QColor(0, 0, 0, 150), pen.widthF() + 2.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin);
        for (const QPen& each : {under, pen}) {
            p.setPen(each);
            if (g.shape == Shape::Rect && s.size() >= 2) p.drawRect(QRectF(s[0], s[1]).normalized());
            else if (g.shape == Shape::Polygon) p.drawPolygon(QPolygonF(QList<QPointF>(s.begin(), s.end())));
            else if (s.size() == 1) p.drawEllipse(s[0], 3.0, 3.0);
            else p.drawPolyline(QPolygonF(QList<QPointF>(s.begin(), s.end())));
            if (g.arrow && s.size() >= 2 && QLineF(s[s.size() - 2], s.back()).length() > 1.0) {
                // The head: two strokes back from the tip, at a constant screen size.
                const QLineF last(s.back(), s[s.size() - 2]);
                for (double turn : {-28.0, 28.0}) {
                    QLineF barb = QLineF::fromPolar(std::min(12.0, last.length() * 0.6), last.angle() + turn);
                    barb.translate(s.back());
                    p.drawLine(barb);
                }
            }
        }
    };
    if (spec && !spec->overlays.empty()) {
        const LoadedDocument doc = m_session->project()->loaded();
        for (const OverlayLayer& o : spec->overlays)
            if ((o.draw || o.drawAt) && overlayShown(o.id)) {
                p.save();
                p.setOpacity(overlayOpacity(o.id));
                if (o.drawAt) o.drawAt(p, t, doc, m_session->frame());
                else o.draw(p, t, doc);
                p.restore();
            }
    }
    if (spec) {
        int kindIndex = 0;
        for (const ItemKind& k : spec->kinds) {
            for (const ItemRef& r : itemsOf(k, m_session->project()->root())) {
                if (m_session->isHidden(r)) continue;
                const bool selected = m_session->isSelected(r);
                QColor c = m_session->colour(r, kindIndex);
                if (m_session->isLocked(r)) c.setAlpha(110);
                const Geometry g = shownGeometry(r);
                drawGeometry(g, selected ? c.lighter(130) : c, selected, false);
                if (!selected) continue;
                const std::vector<QPointF> h = handlesOf(g);
                for (std::size_t j = 0; j < h.size(); ++j) {
                    const QPointF at = t.map(h[j]);
                    const bool current = m_session->selectedPoint() == int(j);
                    p.setPen(QPen(QColor(0, 0, 0, 200), 1.0));
                    p.setBrush(current ? QColor(255, 255, 255) : c);
                    p.drawRect(QRectF(at.x() - kHandlePx / 2, at.y() - kHandlePx / 2, kHandlePx, kHandlePx));
                    if (record) m_drawnHandles.push_back({r, int(j), at});
                }
            }
            ++kindIndex;
        }
    }
    // The transform frame of a single selected shape: corners scale, the handle above rotates.
    if (record) {
        if (auto f = transformFrame()) {
            QRectF box = f->box;
            if (m_mode == Mode::Transforming && m_dragged) {
                const std::vector<QPointF> c = transformed({box.topLeft(), box.topRight(), box.bottomRight(), box.bottomLeft()},
                                                           ShapeTransform{{}, m_transform.scale, m_transform.rotationDeg});
                p.setPen(QPen(QColor(255, 255, 255, 160), 1.0, Qt::DashLine));
                p.setBrush(Qt::NoBrush);
                p.drawPolygon(QPolygonF(QList<QPointF>(c.begin(), c.end())));
            } else {
                p.setPen(QPen(QColor(255, 255, 255, 120), 1.0, Qt::DashLine));
                p.setBrush(Qt::NoBrush);
                p.drawRect(box);
                p.drawLine(QPointF(box.center().x(), box.top()), f->rotateHandle);
                p.setPen(QPen(QColor(0, 0, 0, 200), 1.0));
                p.setBrush(QColor(255, 255, 255, 220));
                for (const QPointF& q : {box.topLeft(), box.topRight(), box.bottomRight(), box.bottomLeft()})
                    p.drawRect(QRectF(q.x() - kHandlePx / 2, q.y() - kHandlePx / 2, kHandlePx, kHandlePx));
                p.drawEllipse(f->rotateHandle, kHandlePx / 2 + 1, kHandlePx / 2 + 1);
            }
        }
    }
    // The gesture in progress, in the colour of what it will make (a shutter's annotation: its
    // shutter's), else white.
    QColor live(255, 255, 255);
    if (const ToolBinding* b = activeBinding(); b && spec)
        if (const ItemKind* k = spec->kind(b->kind); k && k->colourIn)
            live = k->colourIn(m_session->project()->root(), ItemRef{k->id, -1, isNested(*k) ? m_session->activeParent(*k) : -1});
    // What the mode draws of the gesture in progress (a patch's outline following the cursor).
    if (const ToolBinding* b = activeBinding(); b && b->drawGesture && m_mode == Mode::Drawing && m_dragged)
        b->drawGesture(p, t, m_session->project()->loaded(), gesture());
    if (m_mode == Mode::Drawing || m_mode == Mode::Pen) {
        Geometry g;
        // The pen's path as it will be made: curved at its curved points.
        g.points = m_tool == ToolId::Pen && !m_curved.empty() ? fromGlm(sampleCatmullRomAt(toGlm(m_points), m_curved, {.maxDeviationPx = 0.25f}))
                                                             : m_points;
        g.shape = m_tool == ToolId::Rectangle ? Shape::Rect : m_tool == ToolId::Lasso && m_mode == Mode::Drawing ? Shape::Polygon : Shape::Polyline;
        g.arrow = m_tool == ToolId::Line;
        g.width = (m_tool == ToolId::Brush || m_tool == ToolId::Erase) ? m_brushWidth : 0.0;
        if (m_mode == Mode::Pen && m_hover) g.points.push_back(toImage(overA(*m_hover)));  // the next segment follows the cursor
        drawGeometry(g, m_tool == ToolId::Erase ? QColor(255, 120, 120) : live, true, m_mode == Mode::Pen);
        if (m_mode == Mode::Pen)
            for (std::size_t i = 0; i < m_points.size(); ++i) {
                const QPointF at = t.map(m_points[i]);
                const bool curved = std::find(m_curved.begin(), m_curved.end(), int(i)) != m_curved.end();
                p.setPen(QPen(QColor(0, 0, 0, 200), 1.0));
                p.setBrush(live);
                if (curved) p.drawEllipse(at, kHandlePx / 2, kHandlePx / 2);
                else p.drawRect(QRectF(at.x() - kHandlePx / 2, at.y() - kHandlePx / 2, kHandlePx, kHandlePx));
            }
    }
    if (m_mode == Mode::RubberBand && m_dragged) {
        p.setPen(QPen(QColor(200, 220, 255), 1.0, Qt::DashLine));
        p.setBrush(QColor(120, 160, 255, 40));
        p.drawRect(QRectF(t.map(m_pressImage), t.map(m_lastImage)).normalized());
    }
    if (m_probe && m_probePoint && record) paintProbe(p, t.map(*m_probePoint));
}

void ViewportTools::paintProbe(QPainter& p, QPointF at) {
    // A cross on the pixel, and beside it a small graph of the reading's bars.
    p.setRenderHint(QPainter::Antialiasing);
    for (const QPen& pen : {QPen(QColor(0, 0, 0, 200), 3.0), QPen(m_probe->colour, 1.2)}) {
        p.setPen(pen);
        p.drawLine(at + QPointF(-7, 0), at + QPointF(-2, 0));
        p.drawLine(at + QPointF(2, 0), at + QPointF(7, 0));
        p.drawLine(at + QPointF(0, -7), at + QPointF(0, -2));
        p.drawLine(at + QPointF(0, 2), at + QPointF(0, 7));
    }
    const int n = int(m_probe->values.size());
    QFont f = p.font();
    f.setPointSizeF(8.0);
    p.setFont(f);
    const QFontMetricsF metrics(f);
    const double barW = n > 0 ? std::clamp(160.0 / n, 3.0, 12.0) : 0.0;
    const double plotW = std::max({120.0, barW * n, metrics.horizontalAdvance(m_probe->title), metrics.horizontalAdvance(m_probe->text)});
    const double plotH = 56.0;
    QRectF box(at + QPointF(14, 14), QSizeF(plotW + 12, plotH + 44));
    // Kept inside the viewport: to the cursor's left or above it near the edges.
    if (box.right() > m_viewport->width()) box.moveRight(at.x() - 14);
    if (box.bottom() > m_viewport->height()) box.moveBottom(at.y() - 14);
    m_probeBox = box;
    p.setPen(QPen(QColor(255, 255, 255, 90), 1.0));
    p.setBrush(QColor(20, 22, 26, 225));
    p.drawRoundedRect(box, 4, 4);
    p.setPen(QColor(235, 235, 235));
    p.drawText(QRectF(box.left() + 6, box.top() + 3, plotW, 14), Qt::AlignLeft | Qt::AlignVCenter, m_probe->title);
    const QRectF plot(box.left() + 6, box.top() + 20, plotW, plotH);
    p.setPen(QPen(QColor(255, 255, 255, 50), 1.0));
    p.drawLine(plot.bottomLeft(), plot.bottomRight());
    p.setPen(Qt::NoPen);
    p.setBrush(m_probe->colour);
    for (int i = 0; i < n; ++i) {
        const double v = std::clamp(double(m_probe->values[std::size_t(i)]), 0.0, 1.0);
        const double x = plot.left() + i * (plotW / n);
        p.drawRect(QRectF(x + 0.5, plot.bottom() - v * plotH, std::max(1.0, plotW / n - 1.0), v * plotH));
    }
    p.setPen(QColor(200, 200, 200));
    p.drawText(QRectF(box.left() + 6, plot.bottom() + 3, plotW, 16), Qt::AlignLeft | Qt::AlignVCenter, m_probe->text);
}

QPointF ViewportTools::overA(QPointF w) const {
    if (m_viewport->compare() != Viewport::Compare::SideBySide) return w;
    Viewport::Slot slot = Viewport::A;
    const QPointF image = m_viewport->widgetToImage(w, &slot);
    return slot == Viewport::B ? m_viewport->imageToWidget(Viewport::A).map(image) : w;
}

}  // namespace tl::app::editing
