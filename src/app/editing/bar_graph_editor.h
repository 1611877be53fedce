#pragma once
// A bar graph to draw a discrete function with the mouse: N bars, each a value in [0, 1] (a
// window of weights, a mix of frames). The widget knows nothing of what the bars mean; the
// caller gives it the values, the presets for a bar count and a folder name for saved presets.
//
// Editing, as in a paint program rather than a form:
//   - a press sets the bar under the cursor to the cursor's height (bottom 0, top 1, clamped;
//     within kSnapPx of the bottom or top it snaps to exactly 0 or 1);
//   - dragging paints: every bar whose centre lies between two successive mouse positions gets
//     the value interpolated linearly between the two heights, and the bar under the cursor
//     the cursor's height, so a fast drag leaves no gaps;
//   - one press-drag-release is one gesture: valuesEdited() on each change, then
//     gestureFinished() on release (only when the gesture changed something, so every
//     gestureFinished() closes a run of at least one valuesEdited(); callers merge the run into
//     one undo step). Esc during a drag puts back the values from before the press and emits
//     valuesEdited() and gestureCancelled().
// Programmatic changes (setValues, setBarCount) emit nothing.
//
// Presets: the context menu and the tool button "presetsButton" list the caller's presets for
// the current bar count, then the user's saved presets, then "Save as preset…" and
// "Bar count…". A preset of another length is resampled to N (as setBarCount does). Saved
// presets live in <AppDataLocation>/presets/<presetKind>/<slug>.json as
// {"name": "...", "values": [...]}, written atomically; the slug keeps only [a-z0-9-_].
// Every dialog goes through a std::function member, so tests and callers can answer it.
#include <QString>
#include <QWidget>

#include <functional>
#include <vector>

class QMenu;
class QToolButton;

namespace tl::app::editing {

struct BarPreset {
    QString label;
    QString description;
    std::vector<float> values;
};

class BarGraphEditor : public QWidget {
    Q_OBJECT
public:
    static constexpr int kMaxBars = 512;
    static constexpr double kSnapPx = 2.0;

    explicit BarGraphEditor(QWidget* parent = nullptr);

    /// The values, each clamped to [0, 1] (NaN → 0). No values: one bar at 0; more than
    /// kMaxBars: resampled to kMaxBars.
    void setValues(std::vector<float> values);
    const std::vector<float>& values() const { return m_values; }
    int barCount() const { return static_cast<int>(m_values.size()); }
    /// Resamples the values to `n` bars (clamped to 1..kMaxBars) by linear interpolation over
    /// the bar centres; the same count is a no-op.
    void setBarCount(int n);

    /// The caller's presets for a bar count (their lengths may differ from it).
    void setPresetProvider(std::function<std::vector<BarPreset>(int barCount)> provider);
    /// The folder name under presets/ for saved presets ("bars" unless set); slugified.
    void setPresetKind(const QString& kind);
    QString presetKind() const { return m_presetKind; }
    /// <AppDataLocation>/presets/<presetKind>.
    QString presetFolder() const;
    /// Saves the current values under `name`; false (and a sentence in `error`) for an empty
    /// name or a file that could not be written. The same slug overwrites.
    bool savePreset(const QString& name, QString* error = nullptr);
    /// The saved presets in presetFolder(), sorted by file name; malformed files are skipped.
    std::vector<BarPreset> savedPresets() const;
    /// Applies a preset (resampled to the bar count) as one gesture.
    void applyPreset(const BarPreset& preset);
    /// Fills `menu` with the preset actions (what the context menu and the button show).
    void fillPresetMenu(QMenu* menu);

    /// "only [a-z0-9-_]": lower case, other characters become '-', runs of '-' merged.
    static QString slugify(const QString& name);
    /// Linear interpolation over bar centres, as setBarCount does.
    static std::vector<float> resample(const std::vector<float>& values, int n);

    /// The dialogs, replaceable: a name (empty: cancelled), a bar count (≤ 0: cancelled), an
    /// error to show.
    std::function<QString()> askPresetName;
    std::function<int(int current)> askBarCount;
    std::function<void(const QString& message)> showError;

    /// The rectangle the bars fill, in widget coordinates (for tests and overlays).
    QRectF plotRect() const;
    /// The centre of bar `i` at height `value`, in widget coordinates.
    QPointF barPoint(int i, double value) const;

    QSize minimumSizeHint() const override { return {240, 120}; }
    QSize sizeHint() const override { return {360, 160}; }

signals:
    void valuesEdited(const std::vector<float>& values);
    void gestureFinished();
    void gestureCancelled();

protected:
    void paintEvent(QPaintEvent*) override;
    void resizeEvent(QResizeEvent*) override;
    void mousePressEvent(QMouseEvent*) override;
    void mouseMoveEvent(QMouseEvent*) override;
    void mouseReleaseEvent(QMouseEvent*) override;
    void keyPressEvent(QKeyEvent*) override;
    void leaveEvent(QEvent*) override;
    void contextMenuEvent(QContextMenuEvent*) override;

private:
    int barAt(double x) const;
    double valueAt(double y) const;
    void paintTo(QPointF pos);
    void finishEdit(std::vector<float> values);  // a one-step gesture from a menu
    void askAndSave();
    void askAndSetBarCount();

    std::vector<float> m_values;
    std::vector<float> m_before;  // the values at the press
    bool m_dragging = false;
    bool m_changed = false;  // the current gesture emitted valuesEdited
    QPointF m_last;
    int m_hover = -1;
    QString m_presetKind = QStringLiteral("bars");
    std::function<std::vector<BarPreset>(int)> m_provider;
    QToolButton* m_presetsButton;
};

}  // namespace tl::app::editing
