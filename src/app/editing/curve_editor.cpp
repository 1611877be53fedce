#include "app/editing/curve_editor.h"

#include "app/editing/colours.h"

#include <QContextMenuEvent>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMenu>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace tl::app::editing {

namespace {

using namespace colours;

// The plot's margins: value labels on the left, frame labels below, the key's boxes above.
constexpr double kMarginLeft = 50.0, kMarginTop = 34.0, kMarginRight = 14.0, kMarginBottom = 24.0;
constexpr double kZoomPerNotch = 1.25;

const QColor kOutside(0, 0, 0, 70);
const QColor kGrid(46, 46, 51);
const QColor kKey(226, 226, 230);

// A grid step of 1, 2 or 5 times a power of ten, at least `minPx` pixels apart.
double niceStep(double unitsPerPx, double minPx, double smallest) {
    const double raw = std::max(unitsPerPx * minPx, smallest);
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * p >= raw) return m * p;
    return 10.0 * p;
}

QString formatValue(double v, double step) {
    const int decimals = std::clamp(int(-std::floor(std::log10(step) + 1e-9)), 0, 6);
    if (std::abs(v) < step * 1e-6) v = 0.0;  // no "-0.00"
    return QString::number(v, 'f', decimals);
}

}  // namespace

CurveEditor::CurveEditor(QWidget* parent) : QWidget(parent) {
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setAttribute(Qt::WA_OpaquePaintEvent);

    QFont small = font();
    small.setPointSizeF(small.pointSizeF() * 0.9);
    auto makeLabel = [&](const QString& text) {
        auto* label = new QLabel(text, this);
        label->setFont(small);
        label->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
        QPalette pal = label->palette();
        pal.setColor(QPalette::WindowText, kGridLabel);
        label->setPalette(pal);
        return label;
    };
    auto makeBox = [&](const char* name, double range, int decimals, const QString& tip) {
        auto* box = new QDoubleSpinBox(this);
        box->setObjectName(name);
        box->setRange(-range, range);
        box->setDecimals(decimals);
        box->setToolTip(tip);
        box->setFont(small);
        box->setAlignment(Qt::AlignRight);
        box->setKeyboardTracking(false);  // one edit per Enter or arrow step, not per keystroke
        box->setFixedWidth(92);
        QPalette pal = box->palette();  // a field a shade lighter than the plot, so it reads as one
        pal.setColor(QPalette::Base, QColor(42, 42, 46));
        box->setPalette(pal);
        connect(box, &QDoubleSpinBox::valueChanged, this, [this, box] { boxEdited(box == m_frameBox); });
        return box;
    };
    m_frameLabel = makeLabel(tr("Frame"));
    m_valueLabel = makeLabel(tr("Value"));
    m_frameBox = makeBox("keyFrameBox", 1e7, 2, tr("The selected key's frame"));
    m_valueBox = makeBox("keyValueBox", 1e9, 4, tr("The selected key's value"));
    m_valueBox->setSingleStep(0.01);
    updateBoxes();
}

void CurveEditor::setKeys(const std::vector<CurveKey>& keys) {
    m_track = FloatTrack();
    for (const CurveKey& k : keys)
        if (std::isfinite(k.time) && std::isfinite(k.value)) m_track.setKey(k.time, k.value, k.interp);
    m_drag = Drag::None;
    if (m_selected >= int(m_track.size())) setSelectedKey(-1);
    updateBoxes();
    update();
}

void CurveEditor::setValueRange(double lo, double hi) {
    if (!(hi > lo)) std::swap(lo, hi);
    if (!(hi > lo)) hi = lo + 1.0;
    m_homeLo = lo;
    m_homeHi = hi;
    const double pad = (hi - lo) * 0.05;
    m_v0 = lo - pad;
    m_v1 = hi + pad;
    m_valueBox->setSingleStep(niceStep((hi - lo) / 100, 1, 1e-9));
    update();
}

void CurveEditor::setFrameRange(int first, int last) {
    m_first = std::min(first, last);
    m_last = std::max(first, last);
    const double pad = std::max(1.0, (m_last - m_first) * 0.02);
    m_t0 = m_first - pad;
    m_t1 = m_last + pad;
    update();
}

void CurveEditor::setCurrentFrame(int frame) {
    if (frame == m_currentFrame) return;
    m_currentFrame = frame;
    update();
}

void CurveEditor::setSelectedKey(int index) {
    if (index < -1 || index >= int(m_track.size())) index = -1;
    if (index == m_selected) return;
    m_selected = index;
    updateBoxes();
    update();
    emit selectionChanged(index);
}

void CurveEditor::fitView() {
    double t0 = m_first, t1 = m_last;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    // Smooth intervals stay between their keys' values (track.h), so the keys bound the curve.
    for (const CurveKey& k : m_track.keys()) {
        t0 = std::min(t0, k.time);
        t1 = std::max(t1, k.time);
        lo = std::min(lo, double(k.value));
        hi = std::max(hi, double(k.value));
    }
    if (!(hi - lo > 1e-9)) {
        const double mid = std::isfinite(lo) ? lo : (m_homeLo + m_homeHi) / 2;
        const double half = (m_homeHi - m_homeLo) / 2;
        lo = mid - half;
        hi = mid + half;
    }
    const double tPad = std::max(1.0, (t1 - t0) * 0.03), vPad = (hi - lo) * 0.1;
    m_t0 = t0 - tPad;
    m_t1 = t1 + tPad;
    m_v0 = lo - vPad;
    m_v1 = hi + vPad;
    update();
}

QRectF CurveEditor::plotRect() const {
    return QRectF(kMarginLeft, kMarginTop, std::max(1.0, width() - kMarginLeft - kMarginRight),
                  std::max(1.0, height() - kMarginTop - kMarginBottom));
}

QPointF CurveEditor::valueToWidget(double t, double v) const {
    const QRectF r = plotRect();
    return {r.left() + (t - m_t0) / (m_t1 - m_t0) * r.width(), r.bottom() - (v - m_v0) / (m_v1 - m_v0) * r.height()};
}

QPointF CurveEditor::widgetToValue(QPointF p) const {
    const QRectF r = plotRect();
    return {m_t0 + (p.x() - r.left()) / r.width() * (m_t1 - m_t0),
            m_v0 + (r.bottom() - p.y()) / r.height() * (m_v1 - m_v0)};
}

QPointF CurveEditor::keyToWidget(std::size_t i) const {
    const CurveKey& k = m_track[i];
    return valueToWidget(k.time, k.value);
}

QPointF CurveEditor::leavingDirection(std::size_t i, Interp interp) const {
    FloatTrack shaped = m_track;
    shaped.setInterp(i, interp);
    const double t = m_track[i].time, dt = (m_track[i + 1].time - t) * 1e-3;
    const QPointF d = valueToWidget(t + dt, shaped.evaluate(t + dt)) - keyToWidget(i);
    const double len = std::hypot(d.x(), d.y());
    return len > 0 ? d / len : QPointF(1, 0);
}

std::optional<QPointF> CurveEditor::handlePoint() const {
    if (m_selected < 0 || m_selected + 1 >= int(m_track.size())) return std::nullopt;
    const Interp interp = m_track[m_selected].interp;
    if (interp == Interp::Step) return std::nullopt;
    return keyToWidget(m_selected) + leavingDirection(m_selected, interp) * kHandlePx;
}

int CurveEditor::keyAt(QPointF p) const {
    int best = -1;
    double bestDist = kPickPx;
    for (std::size_t i = 0; i < m_track.size(); ++i) {
        const QPointF d = keyToWidget(i) - p;
        const double dist = std::hypot(d.x(), d.y());
        if (dist <= bestDist) {
            best = int(i);
            bestDist = dist;
        }
    }
    return best;
}

double CurveEditor::clampTime(std::size_t i, double t, bool snap) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double lo = i > 0 ? m_track[i - 1].time : -kInf;
    const double hi = i + 1 < m_track.size() ? m_track[i + 1].time : kInf;
    if (snap) {
        t = std::round(t);
        // The whole frames strictly between the neighbours, if there are any.
        const double loFrame = std::floor(lo) + 1, hiFrame = std::ceil(hi) - 1;
        if (loFrame <= hiFrame) return std::clamp(t, loFrame, hiFrame);
    }
    if (hi - lo <= 2 * kMinGap) return (lo + hi) / 2;
    return std::clamp(t, lo + kMinGap, hi - kMinGap);
}

void CurveEditor::edited() {
    m_changed = true;
    updateBoxes();
    update();
    emit keysEdited(m_track.keys());
}

void CurveEditor::finishOneStepEdit() {
    updateBoxes();
    update();
    emit keysEdited(m_track.keys());
    emit gestureFinished();
}

void CurveEditor::updateBoxes() {
    m_updatingBoxes = true;
    const bool has = m_selected >= 0 && m_selected < int(m_track.size());
    for (QWidget* w : std::initializer_list<QWidget*>{m_frameBox, m_valueBox, m_frameLabel, m_valueLabel})
        w->setEnabled(has);
    if (has) {
        m_frameBox->setValue(m_track[m_selected].time);
        m_valueBox->setValue(m_track[m_selected].value);
    } else {
        m_frameBox->clear();
        m_valueBox->clear();
    }
    m_updatingBoxes = false;
}

void CurveEditor::boxEdited(bool frame) {
    if (m_updatingBoxes || m_drag != Drag::None || m_selected < 0) return;
    // Only the box that changed is applied: the other shows a rounded copy of its field.
    const std::size_t i = std::size_t(m_selected);
    const double t = frame ? clampTime(i, m_frameBox->value(), false) : m_track[i].time;
    const float v = frame ? m_track[i].value : static_cast<float>(m_valueBox->value());
    if (t == m_track[i].time && v == m_track[i].value) {
        updateBoxes();  // a clamped frame: show where the key stayed
        return;
    }
    m_track.setValue(i, v);
    m_track.moveKey(i, t);  // strictly between the neighbours: the index stays
    finishOneStepEdit();
}

void CurveEditor::insertKeyAt(QPointF pos, bool snap) {
    double t = widgetToValue(pos).x();
    if (snap) t = std::round(t);
    if (auto existing = m_track.findKey(t, 1e-9)) {
        setSelectedKey(int(*existing));
        return;
    }
    // The new key splits an interval: it takes that interval's interpolation.
    Interp interp = Interp::Linear;
    for (const CurveKey& k : m_track.keys())
        if (k.time < t) interp = k.interp;
    if (!m_track.empty() && t < m_track[0].time) interp = m_track[0].interp;
    const float v = m_track.evaluate(t);
    const std::size_t i = m_track.setKey(t, v, interp);
    m_selected = int(i);
    finishOneStepEdit();
    emit selectionChanged(m_selected);
}

void CurveEditor::deleteSelected() {
    if (m_selected < 0 || m_track.size() <= 1) return;
    m_track.removeKey(std::size_t(m_selected));
    m_selected = std::min(m_selected, int(m_track.size()) - 1);
    finishOneStepEdit();
    emit selectionChanged(m_selected);
}

void CurveEditor::mousePressEvent(QMouseEvent* e) {
    if (m_drag != Drag::None) return;
    setFocus(Qt::MouseFocusReason);
    const QPointF pos = e->position();
    if (e->button() == Qt::MiddleButton) {
        m_drag = Drag::Pan;
        m_panLast = pos;
        setCursor(Qt::ClosedHandCursor);
        return;
    }
    if (e->button() != Qt::LeftButton) return;
    m_before = m_track.keys();
    m_changed = false;
    if (auto h = handlePoint(); h && std::hypot(h->x() - pos.x(), h->y() - pos.y()) <= kPickPx) {
        m_drag = Drag::Handle;
        return;
    }
    const int k = keyAt(pos);
    setSelectedKey(k);
    if (k >= 0) {
        m_drag = Drag::Key;
        m_grabOffset = keyToWidget(k) - pos;
    }
}

void CurveEditor::mouseMoveEvent(QMouseEvent* e) {
    const QPointF pos = e->position();
    switch (m_drag) {
        case Drag::None: {
            const int hover = keyAt(pos);
            if (hover != m_hoverKey) {
                m_hoverKey = hover;
                setCursor(hover >= 0 ? Qt::PointingHandCursor : Qt::ArrowCursor);
                update();
            }
            return;
        }
        case Drag::Pan: {
            const QPointF d = widgetToValue(pos) - widgetToValue(m_panLast);
            m_t0 -= d.x();
            m_t1 -= d.x();
            m_v0 -= d.y();
            m_v1 -= d.y();
            m_panLast = pos;
            update();
            return;
        }
        case Drag::Key: {
            if (!(e->buttons() & Qt::LeftButton)) return;
            const std::size_t i = std::size_t(m_selected);
            const QPointF target = widgetToValue(pos + m_grabOffset);
            const double t = clampTime(i, target.x(), !(e->modifiers() & Qt::ShiftModifier));
            const float v = static_cast<float>(target.y());
            if (t == m_track[i].time && v == m_track[i].value) return;
            m_track.setValue(i, v);
            m_track.moveKey(i, t);
            edited();
            return;
        }
        case Drag::Handle: {
            if (!(e->buttons() & Qt::LeftButton)) return;
            const std::size_t i = std::size_t(m_selected);
            const QPointF c = pos - keyToWidget(i);
            if (std::hypot(c.x(), c.y()) < 1.0) return;
            const QPointF smooth = leavingDirection(i, Interp::Smooth);
            const QPointF linear = leavingDirection(i, Interp::Linear);
            const double dotSmooth = QPointF::dotProduct(c, smooth), dotLinear = QPointF::dotProduct(c, linear);
            const Interp want = dotLinear > dotSmooth ? Interp::Linear : Interp::Smooth;
            if (want == m_track[i].interp) return;
            m_track.setInterp(i, want);
            edited();
            return;
        }
    }
}

void CurveEditor::mouseReleaseEvent(QMouseEvent* e) {
    const bool ends = (m_drag == Drag::Pan && e->button() == Qt::MiddleButton) ||
                      ((m_drag == Drag::Key || m_drag == Drag::Handle) && e->button() == Qt::LeftButton);
    if (!ends) return;
    if (m_drag == Drag::Pan) unsetCursor();
    m_drag = Drag::None;
    if (m_changed) emit gestureFinished();
    m_changed = false;
}

void CurveEditor::mouseDoubleClickEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton || m_drag != Drag::None) return;
    const int k = keyAt(e->position());
    if (k >= 0) {
        setSelectedKey(k);
        return;
    }
    if (!plotRect().contains(e->position())) return;
    insertKeyAt(e->position(), !(e->modifiers() & Qt::ShiftModifier));
}

void CurveEditor::wheelEvent(QWheelEvent* e) {
    const double notches = e->angleDelta().y() / 120.0;
    if (notches == 0.0) return;
    const double f = std::pow(kZoomPerNotch, -notches);
    const QPointF at = widgetToValue(e->position());
    if (e->modifiers() & Qt::ControlModifier) {
        if ((m_v1 - m_v0) * f < 1e-6 || (m_v1 - m_v0) * f > 1e9) return;
        m_v0 = at.y() + (m_v0 - at.y()) * f;
        m_v1 = at.y() + (m_v1 - at.y()) * f;
    } else {
        if ((m_t1 - m_t0) * f < 2.0 || (m_t1 - m_t0) * f > 1e7) return;
        m_t0 = at.x() + (m_t0 - at.x()) * f;
        m_t1 = at.x() + (m_t1 - at.x()) * f;
    }
    e->accept();
    update();
}

void CurveEditor::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Escape && (m_drag == Drag::Key || m_drag == Drag::Handle)) {
        m_drag = Drag::None;
        m_changed = false;
        setKeys(m_before);
        emit keysEdited(m_track.keys());
        emit gestureCancelled();
        return;
    }
    if (m_drag != Drag::None) return;
    if (e->key() == Qt::Key_Delete || e->key() == Qt::Key_Backspace) {
        deleteSelected();
        return;
    }
    if (e->key() == Qt::Key_F && !(e->modifiers() & (Qt::ControlModifier | Qt::AltModifier))) {
        fitView();
        return;
    }
    QWidget::keyPressEvent(e);
}

void CurveEditor::contextMenuEvent(QContextMenuEvent* e) {
    if (m_drag != Drag::None) return;
    QMenu menu(this);
    const int k = keyAt(e->pos());
    if (k >= 0) {
        setSelectedKey(k);
        const std::pair<Interp, QString> kinds[] = {
            {Interp::Step, tr("Step")}, {Interp::Linear, tr("Linear")}, {Interp::Smooth, tr("Smooth")}};
        menu.addSection(tr("To the next key"));
        for (const auto& [interp, name] : kinds) {
            QAction* a = menu.addAction(name);
            a->setCheckable(true);
            a->setChecked(m_track[k].interp == interp);
            a->setEnabled(std::size_t(k) + 1 < m_track.size());
            connect(a, &QAction::triggered, this, [this, k, interp] {
                if (m_track[k].interp == interp) return;
                m_track.setInterp(k, interp);
                finishOneStepEdit();
            });
        }
        menu.addSeparator();
        QAction* del = menu.addAction(tr("Delete key"), this, [this] { deleteSelected(); });
        del->setEnabled(m_track.size() > 1);
    } else {
        const QPoint at = e->pos();
        menu.addAction(tr("Insert key here"), this, [this, at] { insertKeyAt(at, true); })
            ->setEnabled(plotRect().contains(at));
    }
    menu.addAction(tr("Fit view") + "\tF", this, [this] { fitView(); });
    menu.exec(e->globalPos());
}

void CurveEditor::resizeEvent(QResizeEvent*) {
    const int h = m_frameBox->sizeHint().height();
    const int y = std::max(2, (int(kMarginTop) - 4 - h) / 2);
    int x = width() - int(kMarginRight);
    for (QWidget* w : std::initializer_list<QWidget*>{m_valueBox, m_valueLabel, m_frameBox, m_frameLabel}) {
        const int ww = w == m_valueBox || w == m_frameBox ? w->width() : w->sizeHint().width();
        x -= ww;
        w->setGeometry(x, y, ww, h);
        x -= w == m_valueLabel ? 14 : 6;
    }
}

void CurveEditor::drawGrid(QPainter& p, const QRectF& r) const {
    QFont small = font();
    small.setPointSizeF(small.pointSizeF() * 0.85);
    p.setFont(small);
    const double tStep = niceStep((m_t1 - m_t0) / r.width(), 64, 1.0);
    for (double t = std::ceil(m_t0 / tStep) * tStep; t <= m_t1; t += tStep) {
        const double x = std::round(valueToWidget(t, 0).x()) + 0.5;
        p.setPen(kGrid);
        p.drawLine(QPointF(x, r.top()), QPointF(x, r.bottom()));
        p.setPen(kGridLabel);
        p.drawText(QRectF(x - 40, r.bottom() + 3, 80, kMarginBottom - 4), Qt::AlignHCenter | Qt::AlignTop,
                   QString::number(std::llround(t)));
    }
    const double vStep = niceStep((m_v1 - m_v0) / r.height(), 30, 1e-9);
    for (double v = std::ceil(m_v0 / vStep) * vStep; v <= m_v1; v += vStep) {
        const double y = std::round(valueToWidget(0, v).y()) + 0.5;
        p.setPen(kGrid);
        p.drawLine(QPointF(r.left(), y), QPointF(r.right(), y));
        p.setPen(kGridLabel);
        p.drawText(QRectF(0, y - 8, kMarginLeft - 6, 16), Qt::AlignRight | Qt::AlignVCenter, formatValue(v, vStep));
    }
}

void CurveEditor::drawCurve(QPainter& p, const QRectF& r) const {
    // One sample per pixel column, each through FloatTrack::evaluate: the engines' curve.
    QPainterPath path;
    const int x0 = int(std::floor(r.left())), x1 = int(std::ceil(r.right()));
    for (int x = x0; x <= x1; ++x) {
        const double t = widgetToValue(QPointF(x, 0)).x();
        const QPointF pt(x, valueToWidget(t, m_track.evaluate(t)).y());
        if (x == x0)
            path.moveTo(pt);
        else
            path.lineTo(pt);
    }
    p.setPen(QPen(kValue, 2.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
}

void CurveEditor::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), kBackground);
    const QRectF r = plotRect();
    drawGrid(p, r);

    p.save();
    p.setClipRect(r);
    // Outside the clip's frames, shaded.
    const double xFirst = valueToWidget(m_first, 0).x(), xLast = valueToWidget(m_last, 0).x();
    if (xFirst > r.left()) p.fillRect(QRectF(r.left(), r.top(), xFirst - r.left(), r.height()), kOutside);
    if (xLast < r.right()) p.fillRect(QRectF(xLast, r.top(), r.right() - xLast, r.height()), kOutside);
    p.setRenderHint(QPainter::Antialiasing);
    drawCurve(p, r);

    // The playhead.
    const double xNow = valueToWidget(m_currentFrame, 0).x();
    p.setPen(QPen(kAccent, 1.5));
    p.drawLine(QPointF(xNow, r.top()), QPointF(xNow, r.bottom()));
    p.setPen(Qt::NoPen);
    p.setBrush(kAccent);
    p.drawPolygon(QPolygonF({QPointF(xNow - 5, r.top()), QPointF(xNow + 5, r.top()), QPointF(xNow, r.top() + 6)}));

    // The ease handle: during its drag, both shapes it can take as faint guides.
    if (auto h = handlePoint()) {
        const QPointF k = keyToWidget(m_selected);
        if (m_drag == Drag::Handle) {
            p.setPen(QPen(QColor(150, 150, 156, 120), 1, Qt::DashLine));
            for (Interp i : {Interp::Smooth, Interp::Linear})
                p.drawLine(k, k + leavingDirection(m_selected, i) * kHandlePx * 1.6);
        }
        p.setPen(QPen(QColor(170, 170, 176), 1.2));
        p.drawLine(k, *h);
        p.setPen(QPen(kBackground, 1.2));
        p.setBrush(kAccent.lighter(115));
        p.drawEllipse(*h, 3.8, 3.8);
    }

    // The keys: diamonds, the selected one in the accent colour and larger.
    for (std::size_t i = 0; i < m_track.size(); ++i) {
        const QPointF c = keyToWidget(i);
        const bool selected = int(i) == m_selected, hovered = int(i) == m_hoverKey;
        const double s = selected ? 6.0 : hovered ? 5.5 : 4.5;
        const QPolygonF diamond({c + QPointF(0, -s), c + QPointF(s, 0), c + QPointF(0, s), c + QPointF(-s, 0)});
        p.setPen(QPen(kBackground, 1.5));
        p.setBrush(selected ? kAccent : hovered ? kKey.lighter(110) : kKey);
        p.drawPolygon(diamond);
    }
    p.restore();

    p.setPen(kFrame);
    p.setBrush(Qt::NoBrush);
    p.drawRect(r.adjusted(-0.5, -0.5, 0.5, 0.5));

    // The readout: the selected key and its interpolation, else the key count.
    QFont label = font();
    label.setPointSizeF(label.pointSizeF() * 0.9);
    p.setFont(label);
    const QRectF textRect(kMarginLeft, 0, m_frameLabel->x() - kMarginLeft - 8, kMarginTop - 4);
    if (m_selected >= 0) {
        p.setPen(kText);
        QString text = tr("key %1 of %2").arg(m_selected).arg(m_track.size());
        if (m_selected + 1 < int(m_track.size()))
            text += tr("   %1 to the next").arg(QString::fromLatin1(interpName(m_track[m_selected].interp)));
        p.drawText(textRect, Qt::AlignLeft | Qt::AlignVCenter, text);
    } else {
        p.setPen(kGridLabel);
        p.drawText(textRect, Qt::AlignLeft | Qt::AlignVCenter,
                   m_track.size() == 1 ? tr("1 key") : tr("%1 keys").arg(m_track.size()));
    }
}

}  // namespace tl::app::editing
