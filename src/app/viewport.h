#pragma once
// The viewport every mode page shows its images in: a QOpenGLWidget drawing linear float images
// through the GPU. Images live as textures of the studio's display context (qt_gl_context.h),
// shared with this widget's own, so a compute pass's output texture is shown without a read-back.
//
// Two slots, A (the input) and B (the render), shown alone, side by side or as a split wipe. Pan (middle drag, or
// left drag while no tool claims it), zoom (wheel about the cursor, fit, 1:1), a pixel readout
// (image coordinates and the linear value under the cursor), a display control (exposure in
// stops and gamma, then the sRGB encode, in shaders/app/viewport.frag) and overlay hooks the
// editors draw their annotations with, in image coordinates.
#include <QOpenGLExtraFunctions>
#include <QOpenGLWidget>
#include <QTransform>

#include <array>
#include <functional>
#include <map>
#include <memory>

#include "core/cache/frame_cache.h"
#include "gpu/objects.h"

class QOpenGLShaderProgram;
class QOpenGLVertexArrayObject;

namespace tl::app {

class ViewportOverlay;

class Viewport : public QOpenGLWidget, protected QOpenGLExtraFunctions {
    Q_OBJECT
public:
    enum Slot { A = 0, B = 1 };
    enum class Compare { A, B, SideBySide, Wipe };

    explicit Viewport(QWidget* parent = nullptr);
    ~Viewport() override;

    /// Show a linear image (1–4 channels, any sample type) in a slot; it is uploaded to the GPU and
    /// kept for the pixel readout. A null frame clears the slot.
    void setImage(Slot slot, FramePtr linear, const QString& label = {});
    /// Show a texture of the display context as it is (a compute pass's output); `readout`, when
    /// given, serves the pixel readout.
    void setTexture(Slot slot, std::shared_ptr<gpu::Texture> texture, int channels, FramePtr readout = {},
                    const QString& label = {});
    /// What an empty slot says ("No render yet", "The retime engine is not in this build yet").
    void setPlaceholder(Slot slot, const QString& text);
    bool hasImage(Slot slot) const { return bool(m_layers[slot].texture); }
    /// The linear image a slot shows (its readout), or null.
    FramePtr image(Slot slot) const { return m_layers[slot].readout; }
    QString label(Slot slot) const { return m_layers[slot].label; }
    /// Change a slot's label alone ("B · rendering…" while its image is stale).
    void setImageLabel(Slot slot, const QString& label);

    void setCompare(Compare c);
    Compare compare() const { return m_compare; }
    /// The split wipe: A left of the divider, B right of it, over the same place; the divider's
    /// place as a fraction of the image width (drag it with the left button).
    void setWipe(double fraction);
    double wipe() const { return m_wipe; }
    /// True when a widget point is on the wipe's divider (tools leave the press to the viewport).
    bool isOnWipeDivider(QPointF widgetPoint) const;

    void setExposure(double stops);
    void setGamma(double gamma);
    double exposure() const { return m_exposure; }
    double gamma() const { return m_gamma; }

    /// Zoom: 1 is one image pixel per device pixel.
    double zoom() const { return m_zoom; }
    void setZoom(double zoom, QPointF aboutWidgetPoint);
    void zoomToFit();
    void zoomOneToOne();
    /// Fit the content whenever a new image size arrives (on until the user zooms or pans).
    void setAutoFit(bool on) { m_autoFit = on; }

    /// Image point (of slot A's frame) → widget point, and back.
    QTransform imageToWidget(Slot slot = A) const;
    QPointF widgetToImage(QPointF p, Slot* slot = nullptr) const;

    /// The text the readout shows for a widget point: "x 120  y 45   R 0.2140  G …"; empty outside.
    QString readoutAt(QPointF widgetPoint) const;

    /// Editors' annotations: painted over the images in widget coordinates; `imageToWidget`
    /// maps slot A's image coordinates. Returns an id for removeOverlay.
    using OverlayPainter = std::function<void(QPainter&, const QTransform& imageToWidget)>;
    int addOverlay(OverlayPainter painter);
    void removeOverlay(int id);

    /// Left-button drags pan unless an editor claims the left button for its tool.
    void setLeftButtonPans(bool on) { m_leftPans = on; }
    QString glError() const { return m_error; }

signals:
    void readoutChanged(const QString& text);
    void zoomChanged(double zoom);

protected:
    void initializeGL() override;
    void paintGL() override;
    void resizeGL(int w, int h) override;
    void wheelEvent(QWheelEvent* e) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void leaveEvent(QEvent* e) override;
    void resizeEvent(QResizeEvent* e) override;

private:
    friend class ViewportOverlay;
    struct Layer {
        std::shared_ptr<gpu::Texture> texture;
        FramePtr readout;
        int channels = 3;
        QString label;
        QString placeholder;
    };
    /// Where each shown slot lies in content space (image pixels; B beside A when side by side).
    QRectF contentRect(Slot s) const;
    QRectF contentBounds() const;
    bool shown(Slot s) const;
    /// Content → widget: widget = content · zoom + offset, offset rounded to whole device pixels.
    QPointF offset() const;
    void changed();

    std::array<Layer, 2> m_layers;
    Compare m_compare = Compare::A;
    double m_exposure = 0.0, m_gamma = 1.0;
    double m_zoom = 1.0;
    QPointF m_center{0, 0};  // content point at the widget's centre
    bool m_autoFit = true;
    bool m_leftPans = true;
    bool m_panning = false;
    bool m_wipeDragging = false;
    double m_wipe = 0.5;
    QPoint m_lastMouse;
    QString m_error;
    std::unique_ptr<QOpenGLShaderProgram> m_program;
    std::unique_ptr<QOpenGLVertexArrayObject> m_vao;
    ViewportOverlay* m_overlay;
    std::map<int, OverlayPainter> m_painters;
    int m_nextOverlay = 1;
};

}  // namespace tl::app
