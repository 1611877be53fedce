#pragma once
// The selected retime object's time map τ(t) as a curve (dissertation Fig. 5.3): output frame
// across, input frame up, the identity dashed. Each key t_k is a point at (t_k, t_k + δ_k): drag
// it up or down to shift (whole frames); each segment has a handle half way along it: drag it to
// change the segment's speed ρ_k. Buttons key the map at the page's frame, freeze from there,
// loop the timeline's in–out range from there, and reset. Every drag or button is one undo step.
#include <QWidget>

#include <nlohmann/json.hpp>

#include "app/editing/edit_model.h"

class QPushButton;

namespace tl::app {
class Timeline;
}

namespace tl::app::editing {
class EditSession;
}

namespace tl::app::editors {

class TimeMapPlot;

class TimeMapEditor : public QWidget {
    Q_OBJECT
public:
    TimeMapEditor(editing::EditSession* session, editing::ItemRef object, int frames, QWidget* parent = nullptr);
    TimeMapPlot* plot() const { return m_plot; }

private:
    void setKeys(const nlohmann::json& keys, const QString& text);
    editing::EditSession* m_session;
    editing::ItemRef m_object;
    TimeMapPlot* m_plot;
};

class TimeMapPlot : public QWidget {
    Q_OBJECT
public:
    TimeMapPlot(editing::EditSession* session, editing::ItemRef object, int frames, QWidget* parent = nullptr);
    /// Where key i's point and segment i's speed handle are drawn (widget coordinates; tests).
    QPointF keyPoint(int i) const;
    QPointF handlePoint(int i) const;
    /// Widget ↔ (output frame, input frame).
    QPointF toWidget(double t, double tau) const;
    QPointF toFrames(QPointF w) const;
    QSize sizeHint() const override { return {280, 200}; }

signals:
    void keysEdited(const nlohmann::json& keys, const QString& text);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;

private:
    nlohmann::json keys() const;  // the drag's keys, else the document's
    QRectF plotRect() const;
    editing::EditSession* m_session;
    editing::ItemRef m_object;
    int m_frames;
    int m_dragKey = -1, m_dragHandle = -1;
    std::optional<nlohmann::json> m_dragged;  // the keys as the drag has them
};

}  // namespace tl::app::editors
