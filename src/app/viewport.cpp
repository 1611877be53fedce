#include "app/viewport.h"

#include <QMouseEvent>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QPainter>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

#include "app/qt_gl_context.h"
#include "gpu/program.h"

namespace tl::app {

namespace {
constexpr double kGap = 16.0;  // content pixels between A and B side by side
constexpr double kMinZoom = 1.0 / 64, kMaxZoom = 64.0;

/// A texture deleted with the display context current (it was made there).
std::shared_ptr<gpu::Texture> ownTexture(gpu::Texture t) {
    return std::shared_ptr<gpu::Texture>(new gpu::Texture(std::move(t)), [](gpu::Texture* p) {
        if (!withDisplayContext([&](QtGlContext&) { delete p; })) delete p;
    });
}
}  // namespace

/// Paints the overlay hooks, the slot labels and the empty-state text over the GL image.
class ViewportOverlay : public QWidget {
public:
    explicit ViewportOverlay(Viewport* v) : QWidget(v), m_view(v) {
        setAttribute(Qt::WA_TransparentForMouseEvents);
        setAttribute(Qt::WA_NoSystemBackground);
    }

protected:
    void paintEvent(QPaintEvent*) override {
        QPainter p(this);
        p.setRenderHint(QPainter::Antialiasing);
        const Viewport& v = *m_view;
        if (!v.m_error.isEmpty()) {
            p.setPen(QColor(255, 120, 110));
            p.drawText(rect().adjusted(20, 20, -20, -20), Qt::AlignCenter | Qt::TextWordWrap, v.m_error);
            return;
        }
        bool any = false;
        for (Viewport::Slot s : {Viewport::A, Viewport::B}) {
            if (!v.shown(s)) continue;
            QRectF r = v.contentRect(s);
            QPointF o = v.offset();
            QRectF w(r.topLeft() * v.m_zoom + o, r.size() * v.m_zoom);
            if (!v.m_layers[s].texture) {
                p.setPen(QPen(QColor(90, 90, 96), 1, Qt::DashLine));
                p.drawRect(w);
                p.setPen(QColor(150, 150, 156));
                QString text = v.m_layers[s].placeholder;
                if (text.isEmpty()) text = s == Viewport::B ? "No render yet" : "No image";
                p.drawText(w.adjusted(8, 8, -8, -8), Qt::AlignCenter | Qt::TextWordWrap, text);
                continue;
            }
            any = true;
            p.setPen(QPen(QColor(0, 0, 0, 140), 1));
            p.drawRect(w.adjusted(-0.5, -0.5, 0.5, 0.5));
            if (!v.m_layers[s].label.isEmpty() && v.m_compare == Viewport::Compare::SideBySide) {
                QFont f = font();
                f.setPointSizeF(8.5);
                p.setFont(f);
                QRectF tag(w.left(), w.top() - 18, w.width(), 16);
                p.setPen(QColor(180, 180, 186));
                p.drawText(tag, Qt::AlignLeft | Qt::AlignVCenter, v.m_layers[s].label);
            }
        }
        if (!any && v.m_layers[Viewport::A].texture == nullptr && v.m_layers[Viewport::B].texture == nullptr) return;
        if (v.m_compare == Viewport::Compare::Wipe) {
            const QTransform t = v.imageToWidget(Viewport::A);
            const QRectF r = v.contentRect(Viewport::A);
            const QPointF top = t.map(QPointF(r.width() * v.m_wipe, 0)), bottom = t.map(QPointF(r.width() * v.m_wipe, r.height()));
            p.setPen(QPen(QColor(0, 0, 0, 160), 3));
            p.drawLine(top, bottom);
            p.setPen(QPen(QColor(235, 235, 240), 1));
            p.drawLine(top, bottom);
            p.setBrush(QColor(235, 235, 240));
            p.drawEllipse((top + bottom) / 2, 5, 5);
            QFont f = font();
            f.setPointSizeF(8.5);
            p.setFont(f);
            p.drawText(QRectF(top.x() - 60, top.y() - 18, 54, 16), Qt::AlignRight | Qt::AlignVCenter, "A");
            p.drawText(QRectF(top.x() + 6, top.y() - 18, 54, 16), Qt::AlignLeft | Qt::AlignVCenter, "B");
        }
        QTransform t = v.imageToWidget(Viewport::A);
        for (auto& [id, painter] : v.m_painters) {
            p.save();
            painter(p, t);
            p.restore();
        }
    }

private:
    Viewport* m_view;
};

Viewport::Viewport(QWidget* parent) : QOpenGLWidget(parent), m_overlay(new ViewportOverlay(this)) {
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(160, 120);
}

Viewport::~Viewport() {
    makeCurrent();
    m_program.reset();
    m_vao.reset();
    doneCurrent();
}

void Viewport::initializeGL() {
    initializeOpenGLFunctions();
    std::string why;
    if (!displayContext(&why)) {
        m_error = "The viewer needs OpenGL 4.3: " + QString::fromStdString(why);
        return;
    }
    // initializeGL runs with this widget's context current; the display context stays untouched.
    makeCurrent();
    m_vao = std::make_unique<QOpenGLVertexArrayObject>();
    m_vao->create();
    m_program = std::make_unique<QOpenGLShaderProgram>();
    const QString dir = QString::fromStdString(gpu::shaderDir()) + "/app/";
    if (!m_program->addShaderFromSourceFile(QOpenGLShader::Vertex, dir + "viewport.vert") ||
        !m_program->addShaderFromSourceFile(QOpenGLShader::Fragment, dir + "viewport.frag") || !m_program->link()) {
        m_error = "The viewer's shaders (" + dir + "viewport.*) did not build: " + m_program->log();
        m_program.reset();
    }
}

void Viewport::resizeGL(int, int) {}

void Viewport::resizeEvent(QResizeEvent* e) {
    QOpenGLWidget::resizeEvent(e);
    m_overlay->setGeometry(rect());
    if (m_autoFit) zoomToFit();
}

bool Viewport::shown(Slot s) const {
    if (m_compare == Compare::SideBySide || m_compare == Compare::Wipe) return true;
    return (m_compare == Compare::A) == (s == A);
}

QRectF Viewport::contentRect(Slot s) const {
    auto size = [&](Slot x) {
        const Layer& l = m_layers[x];
        if (l.texture) return QSizeF(l.texture->width(), l.texture->height());
        const Layer& o = m_layers[1 - x];
        return o.texture ? QSizeF(o.texture->width(), o.texture->height()) : QSizeF(480, 270);
    };
    if (m_compare == Compare::SideBySide && s == B) return QRectF(QPointF(size(A).width() + kGap, 0), size(B));
    if (m_compare == Compare::Wipe) return QRectF(QPointF(0, 0), size(A));
    return QRectF(QPointF(0, 0), size(s));
}

QRectF Viewport::contentBounds() const {
    QRectF r;
    for (Slot s : {A, B})
        if (shown(s)) r = r.isNull() ? contentRect(s) : r.united(contentRect(s));
    return r;
}

QPointF Viewport::offset() const {
    QPointF o = QPointF(width() / 2.0, height() / 2.0) - m_center * m_zoom;
    // Whole device pixels: at 1:1 each screen pixel is exactly one image pixel.
    const double dpr = devicePixelRatioF();
    return QPointF(std::round(o.x() * dpr) / dpr, std::round(o.y() * dpr) / dpr);
}

QTransform Viewport::imageToWidget(Slot slot) const {
    QPointF o = offset() + contentRect(slot).topLeft() * m_zoom;
    return QTransform(m_zoom, 0, 0, m_zoom, o.x(), o.y());
}

QPointF Viewport::widgetToImage(QPointF p, Slot* slot) const {
    QPointF c = (p - offset()) / m_zoom;
    if (m_compare == Compare::Wipe) {
        if (slot) *slot = c.x() < contentRect(A).width() * m_wipe ? A : B;
        return c;
    }
    for (Slot s : {A, B}) {
        if (shown(s) && contentRect(s).contains(c)) {
            if (slot) *slot = s;
            return c - contentRect(s).topLeft();
        }
    }
    if (slot) *slot = A;
    return c - contentRect(shown(A) ? A : B).topLeft();
}

QString Viewport::readoutAt(QPointF widgetPoint) const {
    Slot s = A;
    QPointF ip = widgetToImage(widgetPoint, &s);
    const Layer& l = m_layers[s];
    if (!shown(s) || !l.readout) return {};
    int x = int(std::floor(ip.x())), y = int(std::floor(ip.y()));
    const Image& img = *l.readout;
    if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) return {};
    static const char* names[] = {"R", "G", "B", "A"};
    QString t = QString("%1  x %2  y %3  ").arg(s == A ? "A" : "B").arg(x).arg(y);
    for (int c = 0; c < img.channels(); ++c)
        t += QString("  %1 %2").arg(img.channels() == 1 ? "Y" : names[c]).arg(double(img.at<float>(x, y, c)), 0, 'f', 4);
    return t;
}

void Viewport::paintGL() {
    const double dpr = devicePixelRatioF();
    glViewport(0, 0, int(width() * dpr), int(height() * dpr));
    glClearColor(0.118f, 0.118f, 0.125f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (!m_program) return;
    m_program->bind();
    m_vao->bind();
    m_program->setUniformValue("u_image", 0);
    m_program->setUniformValue("u_exposure", float(m_exposure));
    m_program->setUniformValue("u_gamma", float(std::max(m_gamma, 0.01)));
    const double W = width(), H = height();
    for (Slot s : {A, B}) {
        const Layer& l = m_layers[s];
        if (!shown(s) || !l.texture) continue;
        QTransform t = imageToWidget(s);
        QPointF p0 = t.map(QPointF(0, 0)), p1 = t.map(QPointF(l.texture->width(), l.texture->height()));
        m_program->setUniformValue("u_rect", QVector4D(float(2 * p0.x() / W - 1), float(1 - 2 * p0.y() / H),
                                                       float(2 * p1.x() / W - 1), float(1 - 2 * p1.y() / H)));
        m_program->setUniformValue("u_channels", l.channels);
        l.texture->bindTexture(0);
        if (m_compare == Compare::Wipe && s == B) {
            // B only right of the divider.
            const double x = imageToWidget(A).map(QPointF(contentRect(A).width() * m_wipe, 0)).x();
            glEnable(GL_SCISSOR_TEST);
            glScissor(int(std::lround(x * dpr)), 0, std::max(0, int(std::lround((W - x) * dpr))), int(H * dpr));
        }
        glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        glDisable(GL_SCISSOR_TEST);
    }
    glBindTexture(GL_TEXTURE_2D, 0);
    m_vao->release();
    m_program->release();
}

void Viewport::setImage(Slot slot, FramePtr linear, const QString& label) {
    Layer& l = m_layers[slot];
    if (!linear) {
        QString keep = l.placeholder;
        l = Layer{};
        l.placeholder = keep;
        changed();
        return;
    }
    if (linear->type() != PixelType::Float) linear = std::make_shared<const Image>(convert(linear->view(), PixelType::Float));
    const bool resized = !l.texture || l.texture->width() != linear->width() || l.texture->height() != linear->height();
    std::string err;
    bool ok = withDisplayContext([&](QtGlContext&) {
        if (resized) {
            auto t = gpu::Texture::create2D(linear->width(), linear->height(), gpu::TextureFormat::RGBA32F);
            if (!t) { err = t.error().message; return; }
            l.texture = ownTexture(std::move(*t));
        }
        if (Status s = l.texture->upload(linear->view()); !s) err = s.error().message;
    });
    if (!ok) err = "no OpenGL display context";
    if (!err.empty()) {
        m_error = "The viewer could not upload the image: " + QString::fromStdString(err);
        l.texture.reset();
    }
    l.readout = linear;
    l.channels = linear->channels();
    l.label = label;
    if (resized && m_autoFit) zoomToFit();
    changed();
}

void Viewport::setTexture(Slot slot, std::shared_ptr<gpu::Texture> texture, int channels, FramePtr readout,
                          const QString& label) {
    Layer& l = m_layers[slot];
    const bool resized = !l.texture || !texture || l.texture->width() != texture->width() ||
                         l.texture->height() != texture->height();
    l.texture = std::move(texture);
    l.channels = channels;
    l.readout = readout && readout->type() != PixelType::Float
                    ? std::make_shared<const Image>(convert(readout->view(), PixelType::Float))
                    : readout;
    l.label = label;
    if (resized && m_autoFit) zoomToFit();
    changed();
}

void Viewport::setImageLabel(Slot slot, const QString& label) {
    m_layers[slot].label = label;
    changed();
}

void Viewport::setPlaceholder(Slot slot, const QString& text) {
    m_layers[slot].placeholder = text;
    changed();
}

void Viewport::setCompare(Compare c) {
    if (c == m_compare) return;
    m_compare = c;
    if (m_autoFit) zoomToFit();
    changed();
}

void Viewport::setWipe(double fraction) {
    m_wipe = std::clamp(fraction, 0.0, 1.0);
    changed();
}

bool Viewport::isOnWipeDivider(QPointF p) const {
    if (m_compare != Compare::Wipe) return false;
    const QTransform t = imageToWidget(A);
    const QRectF r = contentRect(A);
    const QPointF top = t.map(QPointF(r.width() * m_wipe, 0)), bottom = t.map(QPointF(r.width() * m_wipe, r.height()));
    return std::abs(p.x() - top.x()) <= 6 && p.y() >= top.y() - 6 && p.y() <= bottom.y() + 6;
}

void Viewport::setExposure(double stops) {
    m_exposure = stops;
    changed();
}

void Viewport::setGamma(double gamma) {
    m_gamma = gamma;
    changed();
}

void Viewport::setZoom(double zoom, QPointF about) {
    zoom = std::clamp(zoom, kMinZoom, kMaxZoom);
    // Keep the content point under `about` where it is.
    QPointF contentUnder = (about - (QPointF(width() / 2.0, height() / 2.0) - m_center * m_zoom)) / m_zoom;
    m_zoom = zoom;
    m_center = contentUnder - (about - QPointF(width() / 2.0, height() / 2.0)) / m_zoom;
    emit zoomChanged(m_zoom);
    changed();
}

void Viewport::zoomToFit() {
    QRectF b = contentBounds();
    if (b.isEmpty() || width() < 2 || height() < 2) return;
    const double margin = 24;
    double z = std::min((width() - 2 * margin) / b.width(), (height() - 2 * margin) / b.height());
    m_zoom = std::clamp(z, kMinZoom, kMaxZoom);
    m_center = b.center();
    emit zoomChanged(m_zoom);
    changed();
}

void Viewport::zoomOneToOne() {
    m_autoFit = false;
    m_zoom = 1.0 / devicePixelRatioF();
    m_center = contentBounds().center();
    emit zoomChanged(m_zoom);
    changed();
}

int Viewport::addOverlay(OverlayPainter painter) {
    int id = m_nextOverlay++;
    m_painters[id] = std::move(painter);
    m_overlay->update();
    return id;
}

void Viewport::removeOverlay(int id) {
    m_painters.erase(id);
    m_overlay->update();
}

void Viewport::changed() {
    update();
    m_overlay->update();
}

void Viewport::wheelEvent(QWheelEvent* e) {
    const double steps = e->angleDelta().y() / 120.0;
    if (steps == 0) return;
    m_autoFit = false;
    setZoom(m_zoom * std::pow(1.25, steps), e->position());
    e->accept();
}

void Viewport::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton && isOnWipeDivider(e->position())) {
        m_wipeDragging = true;
        e->accept();
        return;
    }
    if (e->button() == Qt::MiddleButton || (e->button() == Qt::LeftButton && m_leftPans)) {
        m_panning = true;
        m_lastMouse = e->pos();
        setCursor(Qt::ClosedHandCursor);
        e->accept();
        return;
    }
    QOpenGLWidget::mousePressEvent(e);
}

void Viewport::mouseMoveEvent(QMouseEvent* e) {
    if (m_wipeDragging) {
        const QRectF r = contentRect(A);
        setWipe(imageToWidget(A).inverted().map(e->position()).x() / std::max(1.0, r.width()));
    }
    if (m_panning) {
        m_autoFit = false;
        m_center -= QPointF(e->pos() - m_lastMouse) / m_zoom;
        m_lastMouse = e->pos();
        changed();
    }
    emit readoutChanged(readoutAt(e->position()));
    QOpenGLWidget::mouseMoveEvent(e);
}

void Viewport::mouseReleaseEvent(QMouseEvent* e) {
    m_wipeDragging = false;
    if (m_panning) {
        m_panning = false;
        unsetCursor();
    }
    QOpenGLWidget::mouseReleaseEvent(e);
}

void Viewport::leaveEvent(QEvent* e) {
    emit readoutChanged(QString());
    QOpenGLWidget::leaveEvent(e);
}

}  // namespace tl::app
