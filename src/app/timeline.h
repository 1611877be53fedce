#pragma once
// The timeline of the video modes: a ruler to scrub with exact frame numbers, in/out marks,
// transport buttons, the frame number and its timecode, and playback at the clip's rate.
//
// Playback runs on a QTimer against a clock: on each tick the frame due at the elapsed time is
// shown; when showing a frame took longer than a frame interval the frames passed over are not
// shown and are counted as dropped (the count is on screen). Playback loops between the in and
// out marks. J/K/L shuttle as in editing tools: L plays forward (again: faster, up to 8×), J
// backward, K stops; space toggles play; arrows step one frame; Home/End go to the in/out marks
// (or the clip's ends); I/O set the marks.
#include <QElapsedTimer>
#include <QTimer>
#include <QWidget>

class QLabel;
class QSpinBox;
class QToolButton;

namespace tl::app {

class TimelineRuler;

class Timeline : public QWidget {
    Q_OBJECT
public:
    explicit Timeline(QWidget* parent = nullptr);

    /// A clip of `frames` frames at `fps` (0: unknown, played at 24).
    void setClip(int frames, double fps);
    int frameCount() const { return m_frames; }
    double fps() const { return m_fps; }
    /// Where a frame lies across a row of `width` pixels aligned with the ruler (keyframe lanes).
    double xOfFrame(double frame, double width) const;
    /// The frame under x of such a row (whole frames, clamped to the clip).
    int frameAtX(double x, double width) const;
    /// Put a row under the ruler, aligned with it (the keyframe lanes).
    void addRow(QWidget* row);
    int frame() const { return m_frame; }
    int inMark() const { return m_in; }
    int outMark() const { return m_out; }
    bool isPlaying() const { return m_speed != 0; }
    int playSpeed() const { return m_speed; }  // frames per frame interval, signed; 0: stopped
    int droppedFrames() const { return m_dropped; }

    /// "01:00:02:05" at the clip's rate (non-drop-frame; the hour starts at 00).
    QString timecode(int frame) const;

public slots:
    void setFrame(int frame);
    void stepFrames(int delta);
    void goToStart();
    void goToEnd();
    void setInMark();
    void setOutMark();
    void clearMarks();
    void togglePlay();
    void play(int speed);  // signed multiple of the clip's rate
    void stop();
    void shuttleForward();   // L
    void shuttleBackward();  // J

signals:
    /// The frame to show; the receiver shows it before returning (playback counts the time).
    void frameChanged(int frame);
    void playingChanged(bool playing);

private:
    friend class TimelineRuler;
    void tick();
    void updateLabels();
    void restartClock();

    int m_frames = 1;
    double m_fps = 24.0;
    bool m_fpsKnown = false;
    int m_frame = 0;
    int m_in = 0, m_out = 0;
    int m_speed = 0;
    int m_dropped = 0;
    int m_clockFrame = 0;
    QElapsedTimer m_clock;
    QTimer m_timer;

    TimelineRuler* m_ruler;
    QSpinBox* m_frameBox;
    QLabel* m_timecode;
    QLabel* m_range;
    QLabel* m_status;
    QToolButton* m_playButton;
};

}  // namespace tl::app
