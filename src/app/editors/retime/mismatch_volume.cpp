#include "app/editors/retime/mismatch_volume.h"

#include <QMouseEvent>
#include <QPainter>
#include <QTimer>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

namespace tl::app::editors {

namespace {
struct Vec3 {
    double x, y, z;
};
}  // namespace

MismatchVolume::MismatchVolume(std::function<std::shared_ptr<const VolumeSlices>()> slices, std::function<int()> selected,
                               QWidget* parent)
    : QWidget(parent), m_slices(std::move(slices)), m_selected(std::move(selected)) {
    setObjectName("mismatchVolume");
    setWindowTitle("Mismatch volume");
    setMinimumSize(320, 240);
    // The survey fills in on its own thread: repaint while it is shown.
    auto* timer = new QTimer(this);
    connect(timer, &QTimer::timeout, this, [this] { if (isVisible()) update(); });
    timer->start(300);
}

void MismatchVolume::setView(double yawDeg, double pitchDeg) {
    m_yaw = yawDeg;
    m_pitch = std::clamp(pitchDeg, -89.0, 89.0);
    update();
}

void MismatchVolume::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(22, 22, 25));
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    const auto v = m_slices ? m_slices() : nullptr;
    if (!v || v->frames == 0 || v->width == 0) {
        p.setPen(QColor(160, 160, 170));
        p.drawText(rect(), Qt::AlignCenter, "The volume appears when every object is tracked");
        return;
    }
    // The clip as a box: x across, y down, t into the depth (about 1.3 frame widths deep).
    const double aspect = double(v->height) / v->width, depth = 1.3;
    const double cy = std::cos(m_yaw * M_PI / 180), sy = std::sin(m_yaw * M_PI / 180);
    const double cp = std::cos(m_pitch * M_PI / 180), sp = std::sin(m_pitch * M_PI / 180);
    auto rotate = [&](Vec3 a) {
        const Vec3 b{cy * a.x + sy * a.z, a.y, -sy * a.x + cy * a.z};  // yaw about the vertical
        return Vec3{b.x, cp * b.y - sp * b.z, sp * b.y + cp * b.z};    // pitch about x
    };
    const double scale = 0.55 * std::min(width(), height()) * m_zoom;
    const QPointF centre(width() / 2.0, height() / 2.0);
    auto project = [&](Vec3 a) {
        const Vec3 r = rotate(a);
        return QPointF(centre.x() + scale * r.x, centre.y() + scale * r.y);
    };
    auto at = [&](double u, double vv, int t) {
        return Vec3{u / v->width - 0.5, (vv / v->height - 0.5) * aspect, (v->frames > 1 ? double(t) / (v->frames - 1) : 0.5) * depth - depth / 2};
    };
    // Back to front by the slice's depth after rotation.
    std::vector<int> order(std::size_t(v->frames));
    for (int t = 0; t < v->frames; ++t) order[std::size_t(t)] = t;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
        return rotate(at(v->width / 2.0, v->height / 2.0, a)).z > rotate(at(v->width / 2.0, v->height / 2.0, b)).z;
    });
    const int selected = m_selected ? m_selected() : -1;
    const std::size_t n = std::size_t(v->width) * std::size_t(v->height);
    for (int t : order) {
        const QPointF o = project(at(0, 0, t)), ex = project(at(1, 0, t)) - o, ey = project(at(0, 1, t)) - o;
        // The slice's outline, faint, so the clip's extent reads at every angle.
        p.setTransform(QTransform());
        p.setPen(QPen(QColor(90, 90, 100, 70), 1.0));
        p.setBrush(Qt::NoBrush);
        p.drawPolygon(QPolygonF({o, o + ex * v->width, o + ex * v->width + ey * v->height, o + ey * v->height}));
        if (!v->ready[std::size_t(t)]) continue;
        QImage img(v->width, v->height, QImage::Format_ARGB32_Premultiplied);
        img.fill(Qt::transparent);
        auto* px = reinterpret_cast<QRgb*>(img.bits());
        for (std::size_t o2 = 0; o2 < v->objects.size(); ++o2) {
            const auto& m = v->objects[o2][std::size_t(t)];
            const bool sel = int(o2) == selected;
            for (std::size_t i = 0; i < n && i < m.size(); ++i)
                if (m[i]) px[i] = sel ? qRgba(50, 200, 80, 230) : qRgba(150, 150, 150, 110);  // premultiplied
        }
        const auto& h = v->holes[std::size_t(t)];
        for (std::size_t i = 0; i < n && i < h.size(); ++i)
            if (h[i]) px[i] = qRgba(230, 40, 40, 230);
        p.setTransform(QTransform(ex.x(), ex.y(), ey.x(), ey.y(), o.x(), o.y()));
        p.drawImage(QPointF(0, 0), img);
    }
    p.setTransform(QTransform());
    p.setPen(QColor(160, 160, 170));
    p.drawText(QRectF(8, 6, width() - 16, 16), Qt::AlignLeft,
               QString("%1 frames · holes red · objects grey · selected green · drag to orbit, wheel to zoom").arg(v->frames));
}

void MismatchVolume::mousePressEvent(QMouseEvent* e) { m_last = e->position(); }

void MismatchVolume::mouseMoveEvent(QMouseEvent* e) {
    if (!(e->buttons() & Qt::LeftButton)) return;
    const QPointF d = e->position() - m_last;
    m_last = e->position();
    setView(m_yaw + d.x() * 0.5, m_pitch - d.y() * 0.5);
}

void MismatchVolume::wheelEvent(QWheelEvent* e) {
    m_zoom = std::clamp(m_zoom * std::pow(1.0015, e->angleDelta().y()), 0.2, 8.0);
    update();
}

}  // namespace tl::app::editors
