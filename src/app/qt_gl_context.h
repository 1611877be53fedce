#pragma once
// The studio's gpu::Context provider: a QOpenGLContext (OpenGL 4.3+ core) on an offscreen
// surface, sharing its objects with every QOpenGLWidget of the application
// (Qt::AA_ShareOpenGLContexts), so a texture a compute pass writes in it is drawn by the viewport
// without a read-back. GL functions come through Qt's getProcAddress into the glad loader.
//
// Use from the GUI thread, outside a widget's paintGL (making it current replaces the widget's
// context); doneCurrent() finishes the GL work, so the widgets see every texture complete.
#include <QOffscreenSurface>
#include <QOpenGLContext>

#include <memory>

#include "gpu/context.h"

namespace tl::app {

class QtGlContext final : public gpu::Context {
public:
    /// Needs a QGuiApplication; fails (with Qt's or the driver's reason) below OpenGL 4.3.
    static Expected<std::unique_ptr<QtGlContext>> create();
    ~QtGlContext() override;

    gpu::ProcAddress getProcAddress(const char* name) const override;
    QOpenGLContext* qtContext() const { return m_context.get(); }

private:
    QtGlContext();
    bool doMakeCurrent() override;
    void doDoneCurrent() override;

    std::unique_ptr<QOffscreenSurface> m_surface;
    std::unique_ptr<QOpenGLContext> m_context;
};

/// The studio's one display context, made on first use (null, with the reason in *error, when it
/// cannot be made). Owned by the application; released by releaseDisplayContext().
QtGlContext* displayContext(std::string* error = nullptr);
/// Destroy the display context (and every GL object it cached) before QApplication goes.
void releaseDisplayContext();

/// Run `f` with the display context current, then leave it not current; false when there is no
/// display context.
template <class F>
bool withDisplayContext(F&& f) {
    QtGlContext* c = displayContext();
    if (!c || !c->makeCurrent()) return false;
    f(*c);
    c->doneCurrent();
    return true;
}

}  // namespace tl::app
