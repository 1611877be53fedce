#include "app/timeline.h"

#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QSpinBox>
#include <QStyle>
#include <QToolButton>
#include <QVBoxLayout>

#include <cmath>

namespace tl::app {

/// The ruler: ticks and frame numbers, the in–out range, the playhead; click or drag to scrub.
class TimelineRuler : public QWidget {
public:
    explicit TimelineRuler(Timeline* t) : QWidget(t), m_t(t) {
        setMinimumHeight(34);
        setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
        setCursor(Qt::PointingHandCursor);
    }

    int frameAt(double x) const {
        const double w = std::max(1.0, width() - 2.0 * kPad);
        int f = int(std::floor((x - kPad) / w * m_t->m_frames));
        return std::clamp(f, 0, m_t->m_frames - 1);
    }
    double xOf(double frame) const { return kPad + frame / m_t->m_frames * (width() - 2.0 * kPad); }

protected:
    void paintEvent(QPaintEvent*) override {
        QPainter p(this);
        const int n = m_t->m_frames;
        p.fillRect(rect(), QColor(34, 34, 37));
        // In–out range.
        QRectF range(xOf(m_t->m_in), 0, xOf(m_t->m_out + 1) - xOf(m_t->m_in), height());
        p.fillRect(range, QColor(52, 60, 72));
        // Ticks: a step giving labels at least 60 px apart.
        const double pxPerFrame = (width() - 2.0 * kPad) / n;
        int step = 1;
        for (int s : {1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10000}) {
            step = s;
            if (s * pxPerFrame >= 60) break;
        }
        QFont f = font();
        f.setPointSizeF(8);
        p.setFont(f);
        for (int fr = 0; fr < n; ++fr) {
            const double x = xOf(fr);
            if (fr % step == 0) {
                p.setPen(QColor(110, 110, 116));
                p.drawLine(QPointF(x, height() - 12), QPointF(x, height()));
                p.setPen(QColor(160, 160, 166));
                p.drawText(QPointF(x + 3, height() - 14), QString::number(fr));
            } else if (pxPerFrame >= 4 || (step >= 10 && fr % (step / 5 ? step / 5 : 1) == 0)) {
                p.setPen(QColor(80, 80, 86));
                p.drawLine(QPointF(x, height() - 5), QPointF(x, height()));
            }
        }
        // In and out marks.
        p.setPen(QPen(QColor(120, 170, 230), 2));
        if (m_t->m_in > 0) p.drawLine(QPointF(xOf(m_t->m_in), 0), QPointF(xOf(m_t->m_in), height()));
        if (m_t->m_out < n - 1) p.drawLine(QPointF(xOf(m_t->m_out + 1), 0), QPointF(xOf(m_t->m_out + 1), height()));
        // Playhead: the current frame's cell.
        const double x0 = xOf(m_t->m_frame), x1 = std::max(x0 + 2, xOf(m_t->m_frame + 1));
        p.fillRect(QRectF(x0, 0, x1 - x0, height()), QColor(230, 160, 60, 90));
        p.setPen(QPen(QColor(240, 170, 60), 1.5));
        p.drawLine(QPointF(x0, 0), QPointF(x0, height()));
    }
    void mousePressEvent(QMouseEvent* e) override { m_t->setFrame(frameAt(e->position().x())); }
    void mouseMoveEvent(QMouseEvent* e) override {
        if (e->buttons() & Qt::LeftButton) m_t->setFrame(frameAt(e->position().x()));
    }

public:
    static constexpr double kPad = 8;

private:
    Timeline* m_t;
};

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
    auto* column = new QVBoxLayout(this);
    column->setContentsMargins(6, 4, 6, 4);
    column->setSpacing(3);
    auto* bar = new QHBoxLayout;
    bar->setSpacing(2);
    auto button = [&](const char* icon, const QString& tip, auto slot) {
        auto* b = new QToolButton;
        b->setIcon(QIcon(QString(":/timelight/icons/%1.svg").arg(icon)));
        b->setToolTip(tip);
        b->setAutoRaise(true);
        connect(b, &QToolButton::clicked, this, slot);
        bar->addWidget(b);
        return b;
    };
    button("to-start", "Go to in mark / start (Home)", &Timeline::goToStart);
    button("step-back", "Previous frame (Left)", [this] { stepFrames(-1); });
    m_playButton = button("play", "Play / pause (Space); J K L shuttle", &Timeline::togglePlay);
    button("step-forward", "Next frame (Right)", [this] { stepFrames(1); });
    button("to-end", "Go to out mark / end (End)", &Timeline::goToEnd);
    bar->addSpacing(10);
    m_frameBox = new QSpinBox;
    m_frameBox->setPrefix("frame ");
    m_frameBox->setKeyboardTracking(false);
    m_frameBox->setToolTip("The frame shown (0-based)");
    connect(m_frameBox, &QSpinBox::valueChanged, this, &Timeline::setFrame);
    bar->addWidget(m_frameBox);
    m_timecode = new QLabel;
    m_timecode->setObjectName("timecode");
    QFont mono("monospace");
    mono.setStyleHint(QFont::TypeWriter);
    m_timecode->setFont(mono);
    m_timecode->setToolTip("Timecode at the clip's rate (non-drop-frame)");
    bar->addSpacing(6);
    bar->addWidget(m_timecode);
    bar->addSpacing(14);
    m_range = new QLabel;
    m_range->setToolTip("In and out marks (I, O); playback loops between them");
    bar->addWidget(m_range);
    bar->addStretch(1);
    m_status = new QLabel;
    m_status->setObjectName("playbackStatus");
    bar->addWidget(m_status);
    column->addLayout(bar);
    m_ruler = new TimelineRuler(this);
    column->addWidget(m_ruler);
    m_timer.setTimerType(Qt::PreciseTimer);
    connect(&m_timer, &QTimer::timeout, this, &Timeline::tick);
    setClip(1, 0);
}

double Timeline::xOfFrame(double frame, double width) const {
    return TimelineRuler::kPad + (frame + 0.5) / m_frames * (width - 2.0 * TimelineRuler::kPad);
}

int Timeline::frameAtX(double x, double width) const {
    const double w = std::max(1.0, width - 2.0 * TimelineRuler::kPad);
    return std::clamp(int(std::floor((x - TimelineRuler::kPad) / w * m_frames)), 0, m_frames - 1);
}

void Timeline::addRow(QWidget* row) { layout()->addWidget(row); }

void Timeline::setClip(int frames, double fps) {
    stop();
    m_frames = std::max(frames, 1);
    m_fpsKnown = fps > 0;
    m_fps = fps > 0 ? fps : 24.0;
    m_in = 0;
    m_out = m_frames - 1;
    m_frame = std::clamp(m_frame, 0, m_frames - 1);
    m_dropped = 0;
    m_frameBox->blockSignals(true);
    m_frameBox->setRange(0, m_frames - 1);
    m_frameBox->setValue(m_frame);
    m_frameBox->blockSignals(false);
    updateLabels();
}

QString Timeline::timecode(int frame) const {
    const int base = std::max(1, int(std::lround(m_fps)));
    const int ff = frame % base, s = frame / base;
    return QString("%1:%2:%3:%4").arg(s / 3600, 2, 10, QChar('0')).arg(s / 60 % 60, 2, 10, QChar('0'))
        .arg(s % 60, 2, 10, QChar('0')).arg(ff, 2, 10, QChar('0'));
}

void Timeline::setFrame(int frame) {
    frame = std::clamp(frame, 0, m_frames - 1);
    if (frame == m_frame && m_frameBox->value() == frame) {
        return;
    }
    m_frame = frame;
    m_frameBox->blockSignals(true);
    m_frameBox->setValue(frame);
    m_frameBox->blockSignals(false);
    updateLabels();
    m_ruler->update();
    emit frameChanged(frame);
}

void Timeline::stepFrames(int delta) {
    stop();
    setFrame(m_frame + delta);
}
void Timeline::goToStart() {
    stop();
    setFrame(m_frame == m_in ? 0 : m_in);
}
void Timeline::goToEnd() {
    stop();
    setFrame(m_frame == m_out ? m_frames - 1 : m_out);
}
void Timeline::setInMark() {
    m_in = m_frame;
    if (m_out < m_in) m_out = m_frames - 1;
    updateLabels();
    m_ruler->update();
}
void Timeline::setOutMark() {
    m_out = m_frame;
    if (m_in > m_out) m_in = 0;
    updateLabels();
    m_ruler->update();
}
void Timeline::clearMarks() {
    m_in = 0;
    m_out = m_frames - 1;
    updateLabels();
    m_ruler->update();
}

void Timeline::togglePlay() { isPlaying() ? stop() : play(1); }

void Timeline::play(int speed) {
    if (m_frames <= 1 || speed == 0) return stop();
    const bool was = isPlaying();
    m_speed = speed;
    m_dropped = 0;
    if (m_frame < m_in || m_frame > m_out) setFrame(speed > 0 ? m_in : m_out);
    restartClock();
    m_timer.start(std::max(1, int(1000.0 / (m_fps * std::abs(speed)) / 2)));
    m_playButton->setIcon(QIcon(":/timelight/icons/pause.svg"));
    updateLabels();
    if (!was) emit playingChanged(true);
}

void Timeline::stop() {
    if (!isPlaying()) return;
    m_speed = 0;
    m_timer.stop();
    m_playButton->setIcon(QIcon(":/timelight/icons/play.svg"));
    updateLabels();
    emit playingChanged(false);
}

void Timeline::shuttleForward() {
    if (m_speed > 0) play(std::min(m_speed * 2, 8));
    else play(1);
}
void Timeline::shuttleBackward() {
    if (m_speed < 0) play(std::max(m_speed * 2, -8));
    else play(-1);
}

void Timeline::restartClock() {
    m_clock.restart();
    m_clockFrame = m_frame;
}

void Timeline::tick() {
    const double due = m_clockFrame + m_speed * m_fps * m_clock.nsecsElapsed() * 1e-9;
    int target = int(m_speed > 0 ? std::floor(due) : std::ceil(due));
    if (target == m_frame) return;
    const int length = m_out - m_in + 1;
    // Frames skipped over: they were due while the previous frame was being shown.
    const int skipped = std::abs(target - m_frame) - 1;
    if (skipped > 0) m_dropped += std::min(skipped, length);
    bool wrapped = false;
    if (target > m_out || target < m_in) {
        target = m_in + (((target - m_in) % length) + length) % length;
        wrapped = true;
    }
    setFrame(target);
    if (wrapped) restartClock();
    updateLabels();
}

void Timeline::updateLabels() {
    m_timecode->setText(timecode(m_frame) + (m_fpsKnown ? QString("  @ %1 fps").arg(m_fps, 0, 'g', 5) : "  @ 24 fps (assumed)"));
    const int n = m_out - m_in + 1;
    m_range->setText(QString("in %1   out %2   (%3 frame%4)").arg(m_in).arg(m_out).arg(n).arg(n == 1 ? "" : "s"));
    QString s;
    if (isPlaying()) s = QString("playing %1%2×").arg(m_speed < 0 ? "◀ " : "▶ ").arg(std::abs(m_speed));
    if (m_dropped > 0 || isPlaying()) s += QString("   dropped %1").arg(m_dropped);
    m_status->setText(s);
    m_status->setStyleSheet(m_dropped > 0 ? "color: #e0a040;" : "");
}

}  // namespace tl::app
