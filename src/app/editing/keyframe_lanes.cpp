#include "app/editing/keyframe_lanes.h"

#include <QContextMenuEvent>
#include <QKeyEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>

#include "app/editing/edit_session.h"
#include "app/project.h"
#include "app/timeline.h"

namespace tl::app::editing {

using nlohmann::json;

namespace {
constexpr double kDiamond = 5.5;  // half the diagonal, px
}  // namespace

KeyframeLanes::KeyframeLanes(EditSession* session, Timeline* timeline, QWidget* parent)
    : QWidget(parent), m_session(session), m_timeline(timeline) {
    setMinimumHeight(24);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    setFocusPolicy(Qt::ClickFocus);
    connect(session, &EditSession::selectionChanged, this, [this] {
        m_selectedKey = -1;
        refresh();
    });
    connect(session, &EditSession::viewStateChanged, this, &KeyframeLanes::refresh);
    connect(session->project(), &Project::changed, this, &KeyframeLanes::refresh);
    refresh();
}

std::optional<ItemRef> KeyframeLanes::shownItem() const {
    if (m_session->selection().size() != 1) return std::nullopt;
    const ItemRef r = m_session->selection().front();
    const ItemKind* k = m_session->kind(r.kind);
    if (!k || !k->keyed) return std::nullopt;
    return r;
}

std::vector<double> KeyframeLanes::times() const {
    auto r = shownItem();
    return r ? keyTimes(*m_session->kind(r->kind), m_session->item(*r)) : std::vector<double>{};
}

void KeyframeLanes::refresh() {
    setVisible(shownItem().has_value());
    if (m_selectedKey >= int(times().size())) m_selectedKey = -1;
    update();
}

QPointF KeyframeLanes::diamondCentre(int i) const {
    const std::vector<double> t = times();
    if (i < 0 || i >= int(t.size())) return {};
    // Keys sit at the items' time; the timeline may show output frames (a shutter's every 8th).
    const double f = (i == m_dragKey && m_dragTo >= 0) ? m_dragTo : m_session->timelineFrameOf(t[std::size_t(i)]);
    return {m_timeline->xOfFrame(f, width()), height() / 2.0};
}

int KeyframeLanes::keyAt(QPointF p) const {
    const int n = int(times().size());
    for (int i = n - 1; i >= 0; --i)
        if (std::abs(diamondCentre(i).x() - p.x()) <= kDiamond + 2 && std::abs(diamondCentre(i).y() - p.y()) <= kDiamond + 4) return i;
    return -1;
}

void KeyframeLanes::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(30, 30, 33));
    auto r = shownItem();
    if (!r) return;
    const ItemKind* k = m_session->kind(r->kind);
    p.setPen(QColor(130, 130, 138));
    QFont f = font();
    f.setPointSizeF(8);
    p.setFont(f);
    // The lane's name at its right end, where it hides no key of a clip's start.
    p.drawText(QRectF(0, 0, width() - 12, height()), Qt::AlignVCenter | Qt::AlignRight, m_session->name(*r) + " · " + k->keyed->title);
    // The current frame's cell, as on the ruler.
    const double x0 = m_timeline->xOfFrame(m_timeline->frame() - 0.5, width()), x1 = m_timeline->xOfFrame(m_timeline->frame() + 0.5, width());
    p.fillRect(QRectF(x0, 0, std::max(2.0, x1 - x0), height()), QColor(230, 160, 60, 50));
    const json item = m_session->item(*r);
    const json keys = item.value(k->keyed->keysKey, json::array());
    const int n = int(times().size());
    for (int i = 0; i < n; ++i) {
        const QPointF c = diamondCentre(i);
        const std::string interp = k->keyed->interpKey.empty() || i >= int(keys.size()) ? "linear" : keys[std::size_t(i)].value(k->keyed->interpKey, "linear");
        QPolygonF d;
        if (interp == "step") d << c + QPointF(-kDiamond, -kDiamond) << c + QPointF(kDiamond, -kDiamond) << c + QPointF(kDiamond, kDiamond) << c + QPointF(-kDiamond, kDiamond);
        else d << c + QPointF(0, -kDiamond) << c + QPointF(kDiamond, 0) << c + QPointF(0, kDiamond) << c + QPointF(-kDiamond, 0);
        p.setPen(QPen(QColor(0, 0, 0, 200), 1));
        p.setBrush(i == m_selectedKey ? QColor(255, 255, 255) : interp == "smooth" ? QColor(120, 200, 255) : QColor(255, 196, 64));
        if (interp == "smooth") p.drawEllipse(c, kDiamond, kDiamond);
        else p.drawPolygon(d);
    }
}

void KeyframeLanes::mousePressEvent(QMouseEvent* e) {
    const int i = keyAt(e->position());
    m_selectedKey = i;
    m_dragKey = -1;
    m_dragTo = -1;
    if (i >= 0 && e->button() == Qt::LeftButton) {
        m_dragKey = i;
        m_timeline->setFrame(int(std::lround(m_session->timelineFrameOf(times()[std::size_t(i)]))));  // a click jumps to the key
    }
    update();
}

void KeyframeLanes::mouseMoveEvent(QMouseEvent* e) {
    if (m_dragKey < 0 || !(e->buttons() & Qt::LeftButton)) return;
    m_dragTo = m_timeline->frameAtX(e->position().x(), width());
    update();
}

void KeyframeLanes::mouseReleaseEvent(QMouseEvent* e) {
    if (m_dragKey < 0) return;
    const int key = m_dragKey;
    const int to = m_dragTo >= 0 ? m_timeline->frameAtX(e->position().x(), width()) : -1;
    m_dragKey = -1;
    m_dragTo = -1;
    auto r = shownItem();
    const std::vector<double> t = times();
    const double toTime = to >= 0 ? std::round(m_session->itemTimeOf(to)) : -1.0;  // whole input frames
    if (!r || to < 0 || key >= int(t.size()) || toTime == t[std::size_t(key)]) return update();
    // Move the key in time: a key already at the target is replaced by the moved one, and the
    // keys stay in time order.
    const ItemKind* k = m_session->kind(r->kind);
    json item = m_session->item(*r);
    json& keys = item[k->keyed->keysKey];
    json moved = keys[std::size_t(key)];
    moved[k->keyed->timeKey] = static_cast<long long>(toTime);
    keys.erase(std::size_t(key));
    json out = json::array();
    bool placed = false;
    int index = 0;
    for (const json& x : keys) {
        const double tx = x.value(k->keyed->timeKey, 0.0);
        if (tx == toTime) continue;
        if (!placed && tx > toTime) { index = int(out.size()); out.push_back(moved); placed = true; }
        out.push_back(x);
    }
    if (!placed) { index = int(out.size()); out.push_back(moved); }
    keys = out;
    m_session->replaceItem(*r, item);
    m_selectedKey = index;
    m_timeline->setFrame(to);
    update();
}

void KeyframeLanes::removeSelectedKey() {
    auto r = shownItem();
    if (!r || m_selectedKey < 0) return;
    const ItemKind* k = m_session->kind(r->kind);
    json item = m_session->item(*r);
    json& keys = item[k->keyed->keysKey];
    if (!keys.is_array() || keys.size() <= 1 || m_selectedKey >= int(keys.size())) return;
    keys.erase(std::size_t(m_selectedKey));
    m_selectedKey = -1;
    m_session->replaceItem(*r, item);
}

void KeyframeLanes::setSelectedInterp(const std::string& interp) {
    auto r = shownItem();
    if (!r || m_selectedKey < 0) return;
    const ItemKind* k = m_session->kind(r->kind);
    if (k->keyed->interpKey.empty()) return;
    json item = m_session->item(*r);
    json& keys = item[k->keyed->keysKey];
    if (m_selectedKey >= int(keys.size())) return;
    keys[std::size_t(m_selectedKey)][k->keyed->interpKey] = interp;
    m_session->replaceItem(*r, item);
}

void KeyframeLanes::keyPressEvent(QKeyEvent* e) {
    if ((e->key() == Qt::Key_Delete || e->key() == Qt::Key_Backspace) && m_selectedKey >= 0) {
        removeSelectedKey();
        e->accept();
        return;
    }
    QWidget::keyPressEvent(e);
}

void KeyframeLanes::contextMenuEvent(QContextMenuEvent* e) {
    const int i = keyAt(e->pos());
    if (i < 0) return;
    m_selectedKey = i;
    QMenu menu(this);
    auto r = shownItem();
    if (r && !m_session->kind(r->kind)->keyed->interpKey.empty())
        for (const char* name : {"step", "linear", "smooth"})
            menu.addAction(QString("Interpolation: %1").arg(name), this, [this, name] { setSelectedInterp(name); });
    menu.addSeparator();
    menu.addAction("Delete key", this, [this] { removeSelectedKey(); });
    menu.exec(e->globalPos());
}

}  // namespace tl::app::editing
