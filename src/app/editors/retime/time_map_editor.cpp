#include "app/editors/retime/time_map_editor.h"

#include <QHBoxLayout>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QVBoxLayout>

#include <cmath>

#include "app/editing/edit_session.h"
#include "app/project.h"
#include "retime/timemap.h"

namespace tl::app::editors {

using nlohmann::json;

namespace {
constexpr double kHitPx = 7.0;

std::vector<retime::TimeKey> timeKeys(const json& keys) {
    std::vector<retime::TimeKey> out;
    if (!keys.is_array()) return out;
    for (const json& k : keys)
        if (k.is_object() && k.contains("t") && k["t"].is_number())
            out.push_back({k["t"].get<double>(), k.value("shift", 0.0), k.value("speed", 1.0)});
    return out;
}

json keysJson(const std::vector<retime::TimeKey>& keys) {
    json out = json::array();
    for (const retime::TimeKey& k : keys)
        out.push_back({{"t", k.t == std::round(k.t) ? json(std::llround(k.t)) : json(k.t)}, {"shift", std::round(k.shift * 1000) / 1000}, {"speed", std::round(k.speed * 1000) / 1000}});
    return out;
}

/// The segment's end: the next key's time, or the clip's last frame.
double segmentEnd(const std::vector<retime::TimeKey>& k, std::size_t i, int frames) {
    return i + 1 < k.size() ? k[i + 1].t : std::max(k[i].t + 1.0, double(frames - 1));
}
}  // namespace

TimeMapEditor::TimeMapEditor(editing::EditSession* session, editing::ItemRef object, int frames, QWidget* parent)
    : QWidget(parent), m_session(session), m_object(object) {
    setObjectName("timeMapEditor");
    auto* column = new QVBoxLayout(this);
    column->setContentsMargins(0, 0, 0, 0);
    m_plot = new TimeMapPlot(session, object, frames);
    column->addWidget(m_plot);
    connect(m_plot, &TimeMapPlot::keysEdited, this, &TimeMapEditor::setKeys);
    auto* row = new QHBoxLayout;
    auto button = [&](const QString& name, const QString& text, const QString& tip, auto&& f) {
        auto* b = new QPushButton(text);
        b->setObjectName(name);
        b->setToolTip(tip);
        connect(b, &QPushButton::clicked, this, f);
        row->addWidget(b);
    };
    auto current = [this] { return timeKeys(m_session->item(m_object).value("time_map", json::array())); };
    button("timemap-key", "Key", "A key at the page's frame, continuing the map as it is there", [this, current] {
        std::vector<retime::TimeKey> k = current();
        const double t = std::round(m_session->frame());
        const double tau = retime::evaluateTimeMap(k, t);
        double speed = 1.0;
        for (const retime::TimeKey& key : k)
            if (key.t <= t) speed = key.speed;
        std::erase_if(k, [t](const retime::TimeKey& key) { return key.t == t; });
        k.push_back({t, tau - t, speed});
        std::sort(k.begin(), k.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
        setKeys(keysJson(k), "Time map key");
    });
    button("timemap-freeze", "Freeze", "Hold the object's input time from the page's frame on", [this, current] {
        std::vector<retime::TimeKey> k = current();
        const double t = std::round(m_session->frame());
        const double tau = retime::evaluateTimeMap(k, t);
        std::erase_if(k, [t](const retime::TimeKey& key) { return key.t >= t; });
        for (const retime::TimeKey& f : retime::freezeKeys(t, tau)) k.push_back(f);
        setKeys(keysJson(k), "Freeze");
    });
    button("timemap-loop", "Loop", "From the page's frame on, play the timeline's in–out range again and again", [this, current, frames] {
        std::vector<retime::TimeKey> k = current();
        const double t = std::round(m_session->frame());
        const auto [in, out] = m_session->marks();
        if (out <= in) return;
        std::erase_if(k, [t](const retime::TimeKey& key) { return key.t >= t; });
        for (const retime::TimeKey& l : retime::loopKeys(t, in, out + 1, frames)) k.push_back(l);
        setKeys(keysJson(k), "Loop");
    });
    button("timemap-reset", "Reset", "The object's own timing (no keys)", [this] { setKeys(json::array(), "Reset the time map"); });
    column->addLayout(row);
}

void TimeMapEditor::setKeys(const json& keys, const QString& text) {
    json item = m_session->item(m_object);
    if (item.value("time_map", json::array()) == keys) return;
    item["time_map"] = keys;
    m_session->replaceItem(m_object, item);
    Q_UNUSED(text);
}

TimeMapPlot::TimeMapPlot(editing::EditSession* session, editing::ItemRef object, int frames, QWidget* parent)
    : QWidget(parent), m_session(session), m_object(object), m_frames(std::max(2, frames)) {
    setObjectName("timeMapPlot");
    setMinimumHeight(180);
    setMouseTracking(true);
    connect(session, &editing::EditSession::frameChanged, this, qOverload<>(&QWidget::update));
}

json TimeMapPlot::keys() const { return m_dragged ? *m_dragged : m_session->item(m_object).value("time_map", json::array()); }

QRectF TimeMapPlot::plotRect() const { return QRectF(30, 8, width() - 40, height() - 30); }

QPointF TimeMapPlot::toWidget(double t, double tau) const {
    const QRectF r = plotRect();
    const double n = m_frames - 1;
    return {r.left() + t / n * r.width(), r.bottom() - tau / n * r.height()};
}

QPointF TimeMapPlot::toFrames(QPointF w) const {
    const QRectF r = plotRect();
    const double n = m_frames - 1;
    return {(w.x() - r.left()) / r.width() * n, (r.bottom() - w.y()) / r.height() * n};
}

QPointF TimeMapPlot::keyPoint(int i) const {
    const auto k = timeKeys(keys());
    if (i < 0 || i >= int(k.size())) return {};
    // Drawn inside the plot (a key may shift the object before the clip's start; τ is clamped).
    return toWidget(k[std::size_t(i)].t, std::clamp(k[std::size_t(i)].t + k[std::size_t(i)].shift, 0.0, double(m_frames - 1)));
}

QPointF TimeMapPlot::handlePoint(int i) const {
    const auto k = timeKeys(keys());
    if (i < 0 || i >= int(k.size())) return {};
    const double mid = (k[std::size_t(i)].t + segmentEnd(k, std::size_t(i), m_frames)) / 2;
    return toWidget(mid, retime::evaluateTimeMap(k, mid));
}

void TimeMapPlot::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), QColor(26, 26, 29));
    const QRectF r = plotRect();
    p.setPen(QColor(70, 70, 78));
    p.drawRect(r);
    QFont f = font();
    f.setPointSizeF(7.5);
    p.setFont(f);
    p.setPen(QColor(140, 140, 150));
    p.drawText(QRectF(r.left(), r.bottom() + 2, r.width(), 14), Qt::AlignCenter, "output frame");
    p.save();
    p.translate(10, r.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-r.height() / 2, -8, r.height(), 14), Qt::AlignCenter, "input frame");
    p.restore();
    p.drawText(QRectF(r.left() - 28, r.bottom() - 7, 26, 14), Qt::AlignRight | Qt::AlignVCenter, "0");
    p.drawText(QRectF(r.left() - 28, r.top() - 7, 26, 14), Qt::AlignRight | Qt::AlignVCenter, QString::number(m_frames - 1));
    // The identity: the object's own timing.
    p.setPen(QPen(QColor(120, 120, 130), 1.0, Qt::DashLine));
    p.drawLine(toWidget(0, 0), toWidget(m_frames - 1, m_frames - 1));
    // The page's frame.
    p.setPen(QPen(QColor(230, 160, 60, 160), 1.0));
    const double now = m_session->frame();
    p.drawLine(toWidget(now, 0), toWidget(now, m_frames - 1));
    // τ(t), clamped to the clip as the render samples it; a jump is drawn as a gap.
    const auto k = timeKeys(keys());
    p.save();
    p.setClipRect(r);
    p.setPen(QPen(QColor(90, 200, 255), 2.0));
    QPointF last;
    for (int s = 0; s <= 4 * (m_frames - 1); ++s) {
        const double t = s / 4.0;
        const QPointF q = toWidget(t, std::clamp(retime::evaluateTimeMap(k, t), 0.0, double(m_frames - 1)));
        if (s > 0 && std::abs(q.y() - last.y()) < r.height() / 4) p.drawLine(last, q);
        last = q;
    }
    p.restore();
    for (std::size_t i = 0; i < k.size(); ++i) {
        p.setPen(QPen(QColor(0, 0, 0, 200), 1.0));
        p.setBrush(int(i) == m_dragKey ? QColor(255, 255, 255) : QColor(255, 196, 64));
        p.drawEllipse(keyPoint(int(i)), 4.5, 4.5);
        p.setBrush(int(i) == m_dragHandle ? QColor(255, 255, 255) : QColor(90, 200, 255));
        const QPointF h = handlePoint(int(i));
        p.drawRect(QRectF(h.x() - 3.5, h.y() - 3.5, 7, 7));
    }
}

void TimeMapPlot::mousePressEvent(QMouseEvent* e) {
    const auto k = timeKeys(keys());
    m_dragKey = m_dragHandle = -1;
    for (int i = 0; i < int(k.size()); ++i) {
        if (QLineF(keyPoint(i), e->position()).length() <= kHitPx) m_dragKey = i;
        else if (QLineF(handlePoint(i), e->position()).length() <= kHitPx) m_dragHandle = i;
    }
    if (m_dragKey >= 0 || m_dragHandle >= 0) m_dragged = keys();
    update();
}

void TimeMapPlot::mouseMoveEvent(QMouseEvent* e) {
    if (!m_dragged || !(e->buttons() & Qt::LeftButton)) return;
    std::vector<retime::TimeKey> k = timeKeys(m_session->item(m_object).value("time_map", json::array()));
    const QPointF at = toFrames(e->position());
    if (m_dragKey >= 0 && m_dragKey < int(k.size())) {
        // Up or down: the shift, in whole frames.
        retime::TimeKey& key = k[std::size_t(m_dragKey)];
        key.shift = std::round(at.y()) - key.t;
    } else if (m_dragHandle >= 0 && m_dragHandle < int(k.size())) {
        // The handle half way along: the segment's slope through it.
        retime::TimeKey& key = k[std::size_t(m_dragHandle)];
        const double mid = (key.t + segmentEnd(k, std::size_t(m_dragHandle), m_frames)) / 2;
        if (mid > key.t) key.speed = std::round((at.y() - (key.t + key.shift)) / (mid - key.t) * 100) / 100;
    }
    m_dragged = keysJson(k);
    update();
}

void TimeMapPlot::mouseReleaseEvent(QMouseEvent*) {
    if (m_dragged) {
        const json keys = *m_dragged;
        const bool speed = m_dragHandle >= 0;
        m_dragged.reset();
        m_dragKey = m_dragHandle = -1;
        emit keysEdited(keys, speed ? "Time map speed" : "Time map shift");
    }
    update();
}

}  // namespace tl::app::editors
