#include "app/editing/timeline_strips.h"

#include <QMouseEvent>
#include <QPainter>

#include "app/editing/edit_session.h"
#include "app/project.h"
#include "app/timeline.h"

namespace tl::app::editing {

namespace {
constexpr int kRowPx = 12;
}

TimelineStrips::TimelineStrips(EditSession* session, Timeline* timeline, QWidget* parent)
    : QWidget(parent), m_session(session), m_timeline(timeline) {
    setObjectName("timelineStrips");
    connect(session->project(), &Project::changed, this, &TimelineStrips::refresh);
    connect(timeline, &Timeline::frameChanged, this, qOverload<>(&QWidget::update));
    refresh();
}

void TimelineStrips::refresh() {
    const EditorSpec* spec = m_session->spec();
    m_strips = spec && spec->timelineStrips ? spec->timelineStrips(m_session->project()->loaded(), m_timeline->frameCount())
                                            : std::vector<TimelineStrip>{};
    setVisible(!m_strips.empty());
    setFixedHeight(int(m_strips.size()) * kRowPx + 2);
    update();
}

QSize TimelineStrips::sizeHint() const { return {400, int(m_strips.size()) * kRowPx + 2}; }

void TimelineStrips::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(30, 30, 33));
    QFont f = font();
    f.setPointSizeF(7.5);
    p.setFont(f);
    const double w = width();
    // The current frame's cell, as on the ruler.
    const double c0 = m_timeline->xOfFrame(m_timeline->frame() - 0.5, w), c1 = m_timeline->xOfFrame(m_timeline->frame() + 0.5, w);
    p.fillRect(QRectF(c0, 0, std::max(2.0, c1 - c0), height()), QColor(230, 160, 60, 40));
    for (std::size_t r = 0; r < m_strips.size(); ++r) {
        const TimelineStrip& s = m_strips[r];
        const double top = 1 + double(r) * kRowPx, h = kRowPx - 2;
        for (std::size_t i = 0; i < s.values.size(); ++i) {
            const double v = std::clamp(double(s.values[i]), 0.0, 1.0);
            if (v <= 0) continue;
            const double x0 = m_timeline->xOfFrame(double(i) - 0.5, w), x1 = m_timeline->xOfFrame(double(i) + 0.5, w);
            p.fillRect(QRectF(x0, top + h * (1 - v), std::max(1.0, x1 - x0), h * v), s.colour);
        }
        p.setPen(QColor(150, 150, 158));
        p.drawText(QRectF(0, top - 1, w - 12, kRowPx), Qt::AlignVCenter | Qt::AlignRight, s.label);
    }
}

void TimelineStrips::mousePressEvent(QMouseEvent* e) {
    // A click goes to that frame: the frames that need work are a click away.
    m_timeline->setFrame(m_timeline->frameAtX(e->position().x(), width()));
}

}  // namespace tl::app::editing
