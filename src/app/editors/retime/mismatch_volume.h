#pragma once
// The mismatch volume (dissertation Fig. 5.4): the clip as a stack of (x, y) slices along t at
// reduced resolution, drawn in 3D — each frame's holes red, the objects' new places light grey,
// the selected object green — orbited by dragging (yaw, pitch) and zoomed by the wheel. Slices
// are drawn back to front, each as the parallelogram its plane projects to.
#include <QWidget>

#include <functional>
#include <memory>
#include <vector>

namespace tl::app::editors {

/// Reduced slices of every output frame (0 / 255 per pixel): holes, and each object's new alpha.
struct VolumeSlices {
    int width = 0, height = 0, frames = 0;
    std::vector<std::vector<std::uint8_t>> holes;                 // [frame][pixel]
    std::vector<std::vector<std::vector<std::uint8_t>>> objects;  // [object][frame][pixel]
    std::vector<bool> ready;                                      // [frame]: surveyed
};

class MismatchVolume : public QWidget {
    Q_OBJECT
public:
    /// `slices` gives the survey as it stands (null while none), `selected` the selected object
    /// (−1: none).
    MismatchVolume(std::function<std::shared_ptr<const VolumeSlices>()> slices, std::function<int()> selected,
                   QWidget* parent = nullptr);
    void setView(double yawDeg, double pitchDeg);
    double yaw() const { return m_yaw; }
    double pitch() const { return m_pitch; }
    QSize sizeHint() const override { return {520, 420}; }

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

private:
    std::function<std::shared_ptr<const VolumeSlices>()> m_slices;
    std::function<int()> m_selected;
    double m_yaw = -35, m_pitch = 20, m_zoom = 1.0;
    QPointF m_last;
};

}  // namespace tl::app::editors
