#pragma once
// The mode's strips under the timeline's ruler (EditorSpec::timelineStrips): one row per strip,
// a bar per frame (its value the bar's height) in the strip's colour, aligned with the ruler,
// its label at the right end. Read again when the document changes, the timeline's clip changes,
// or refresh() is called (a job made masks; a survey of the holes advanced).
#include <QWidget>

#include "app/editing/edit_model.h"

namespace tl::app {
class Timeline;
}

namespace tl::app::editing {

class EditSession;

class TimelineStrips : public QWidget {
    Q_OBJECT
public:
    TimelineStrips(EditSession* session, Timeline* timeline, QWidget* parent = nullptr);
    /// The strips as last read (for tests).
    const std::vector<TimelineStrip>& strips() const { return m_strips; }
    void refresh();
    QSize sizeHint() const override;

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;

private:
    EditSession* m_session;
    Timeline* m_timeline;
    std::vector<TimelineStrip> m_strips;
};

}  // namespace tl::app::editing
