#pragma once
// Keyframe lanes: under the timeline's ruler, the selected item's keyframed property as a lane
// with a diamond at each key, aligned with the ruler's frames. Click a diamond to jump to its
// frame, drag it to move the key in time (whole frames, one undo step), Delete removes it (an
// item keeps its last key), the context menu sets its interpolation (step, linear, smooth). K,
// on the page, sets a key at the current frame from the item as it is shown.
#include <QWidget>

#include "app/editing/edit_model.h"

namespace tl::app {
class Timeline;
}

namespace tl::app::editing {

class EditSession;

class KeyframeLanes : public QWidget {
    Q_OBJECT
public:
    KeyframeLanes(EditSession* session, Timeline* timeline, QWidget* parent = nullptr);

    /// The item whose keys are shown (the single selected item of a keyed kind), if any.
    std::optional<ItemRef> shownItem() const;
    /// The centre of key `i`'s diamond, in this widget's coordinates (for tests).
    QPointF diamondCentre(int i) const;
    int selectedKey() const { return m_selectedKey; }
    void removeSelectedKey();
    void setSelectedInterp(const std::string& interp);

    QSize sizeHint() const override { return {400, 26}; }

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;
    void contextMenuEvent(QContextMenuEvent* e) override;

private:
    std::vector<double> times() const;
    int keyAt(QPointF p) const;
    void refresh();

    EditSession* m_session;
    Timeline* m_timeline;
    int m_selectedKey = -1;
    int m_dragKey = -1;
    int m_dragTo = -1;
};

}  // namespace tl::app::editing
