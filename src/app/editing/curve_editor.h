#pragma once
// A curve editor for one animated number: a function of the frame given by keys (time in
// frames, value, interpolation to the next key), the data of core/keyframes (tl::Key<float>).
// The widget knows nothing of what the number means.
//
// What is drawn is what the engines compute: the curve is sampled once per screen pixel through
// tl::FloatTrack::evaluate (see core/keyframes/track.h for the step / linear / smooth formulas
// and the automatic tangents). Around it: a grid with frame and value labels, the frame range
// (outside it shaded), the playhead, the keys (the selected one highlighted) and, above the plot,
// two spin boxes ("keyFrameBox", "keyValueBox") with the selected key's frame and value.
//
// Editing:
//   - click a key to select it; drag it to move it in time and value. Time snaps to whole
//     frames unless Shift is held, and stays strictly between the neighbouring keys' times (a
//     key never passes its neighbours, so indices do not change during a drag);
//   - double-click on empty space inserts a key on the curve at that frame (snapped unless
//     Shift), with the curve's value there and the interpolation of the interval it splits;
//   - Delete (or Backspace) removes the selected key, never the last one;
//   - right-click: the key's interpolation (Step / Linear / Smooth) and Delete;
//   - wheel zooms time about the cursor, Ctrl+wheel zooms value, middle-drag pans, F fits.
// One drag (or one menu choice, key, or spin box step) is one gesture: keysEdited() on each
// change, then gestureFinished() (only when the gesture changed something). Esc during a drag
// puts back the keys from before the press and emits keysEdited() and gestureCancelled().
// Programmatic changes (setKeys) emit nothing.
//
// The ease handle. core/keyframes stores no tangents: a smooth key's slope is always the
// automatic one of track.h, so a free slope handle would have nothing to write to, and this
// widget does not invent a format for one. Instead the selected key, when the interval leaving
// it is Smooth or Linear, shows a handle kHandlePx from it along the direction the curve leaves
// it. Dragging the handle switches that interval between its two representable shapes: Smooth
// (the handle lies on the automatic tangent) and Linear (the handle lies on the straight line
// to the next key); the shape whose direction is nearer the cursor's direction from the key
// wins, and the handle snaps to it. It changes the key's interp field only; the incoming side
// of the key follows from the previous key's interp, as track.h says.
#include <QWidget>

#include <cstddef>
#include <optional>
#include <vector>

#include "core/keyframes/track.h"

class QDoubleSpinBox;
class QLabel;

namespace tl::app::editing {

/// The editor's key: tl::Key<float> itself (time in frames, value, interpolation to the next
/// key), so what the editor holds maps one to one onto a document's track.
using CurveKey = tl::Key<float>;

class CurveEditor : public QWidget {
    Q_OBJECT
public:
    static constexpr double kPickPx = 7.0;     // how near a key or handle a press must be
    static constexpr double kHandlePx = 44.0;  // the ease handle's length
    static constexpr double kMinGap = 1e-3;    // frames kept between keys when not snapping

    explicit CurveEditor(QWidget* parent = nullptr);

    /// The keys (sorted by time; two at the same time: the later one wins, as in
    /// FloatTrack::setKey; a key with a NaN or infinite time or value is left out). The
    /// selection is kept when its index still exists.
    void setKeys(const std::vector<CurveKey>& keys);
    const std::vector<CurveKey>& keys() const { return m_track.keys(); }
    const FloatTrack& track() const { return m_track; }

    /// The value span shown at first and on F when the keys are all equal.
    void setValueRange(double lo, double hi);
    /// The clip's frames (the unshaded part) and the time span shown at first.
    void setFrameRange(int first, int last);
    void setCurrentFrame(int frame);
    int currentFrame() const { return m_currentFrame; }

    /// -1: none.
    int selectedKey() const { return m_selected; }
    void setSelectedKey(int index);
    /// Shows every key and the frame range.
    void fitView();

    /// Where key `i` / the point (t frames, v) lies in widget coordinates.
    QPointF keyToWidget(std::size_t i) const;
    QPointF valueToWidget(double t, double v) const;
    /// The inverse of valueToWidget: (frame, value) at a widget point.
    QPointF widgetToValue(QPointF p) const;
    /// The ease handle's centre (see the header comment), if the selected key shows one.
    std::optional<QPointF> handlePoint() const;
    /// The rectangle the curve is drawn in, in widget coordinates.
    QRectF plotRect() const;

    QSize minimumSizeHint() const override { return {320, 180}; }
    QSize sizeHint() const override { return {560, 260}; }

signals:
    void keysEdited(const std::vector<tl::Key<float>>& keys);
    void gestureFinished();
    void gestureCancelled();
    void selectionChanged(int index);

protected:
    void paintEvent(QPaintEvent*) override;
    void resizeEvent(QResizeEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void mouseDoubleClickEvent(QMouseEvent*) override;
    void wheelEvent(QWheelEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void contextMenuEvent(QContextMenuEvent*) override;

private:
    enum class Drag { None, Key, Handle, Pan };

    int keyAt(QPointF p) const;
    double clampTime(std::size_t i, double t, bool snap) const;
    /// The unit direction, in widget coordinates, in which the curve leaves key `i` when its
    /// interval has interpolation `interp`.
    QPointF leavingDirection(std::size_t i, Interp interp) const;
    void drawGrid(QPainter& p, const QRectF& r) const;
    void drawCurve(QPainter& p, const QRectF& r) const;
    void edited();             // one change of the current gesture
    void finishOneStepEdit();  // a change that is a whole gesture (menu, key, spin box)
    void updateBoxes();
    void boxEdited(bool frame);
    void insertKeyAt(QPointF pos, bool snap);
    void deleteSelected();

    FloatTrack m_track;
    std::vector<CurveKey> m_before;  // the keys at the press
    int m_selected = -1;
    int m_hoverKey = -1;
    Drag m_drag = Drag::None;
    bool m_changed = false;
    QPointF m_grabOffset;  // the key's point minus the cursor's, at the press
    QPointF m_panLast;

    double m_t0 = -2.0, m_t1 = 102.0;  // the view, in frames
    double m_v0 = -0.05, m_v1 = 1.05;  // and in value
    double m_homeLo = 0.0, m_homeHi = 1.0;
    int m_first = 0, m_last = 100;
    int m_currentFrame = 0;

    QLabel* m_frameLabel;
    QLabel* m_valueLabel;
    QDoubleSpinBox* m_frameBox;
    QDoubleSpinBox* m_valueBox;
    bool m_updatingBoxes = false;
};

}  // namespace tl::app::editing
