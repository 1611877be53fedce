#include "app/qt_gl_context.h"

#include <QOpenGLFunctions>
#include <QSurfaceFormat>

namespace tl::app {

QtGlContext::QtGlContext() : gpu::Context("Qt") {}

Expected<std::unique_ptr<QtGlContext>> QtGlContext::create() {
    std::unique_ptr<QtGlContext> c(new QtGlContext());
    QSurfaceFormat format = QSurfaceFormat::defaultFormat();
    format.setVersion(4, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    c->m_context = std::make_unique<QOpenGLContext>();
    c->m_context->setFormat(format);
    c->m_context->setShareContext(QOpenGLContext::globalShareContext());
    if (!c->m_context->create())
        return Error::internal("Qt could not create an OpenGL 4.3 core context on this display.");
    c->m_surface = std::make_unique<QOffscreenSurface>();
    c->m_surface->setFormat(c->m_context->format());
    c->m_surface->create();
    if (!c->m_surface->isValid()) return Error::internal("Qt could not create an offscreen OpenGL surface.");
    if (!c->m_context->makeCurrent(c->m_surface.get()))
        return Error::internal("Qt could not make its OpenGL context current.");
    if (Status s = c->initialize(); !s) {
        c->m_context->doneCurrent();
        return s.error();
    }
    c->doneCurrent();
    return c;
}

QtGlContext::~QtGlContext() {
    if (m_context && m_surface && m_context->makeCurrent(m_surface.get())) {
        releaseResources();
        m_context->doneCurrent();
    }
}

gpu::ProcAddress QtGlContext::getProcAddress(const char* name) const {
    return reinterpret_cast<gpu::ProcAddress>(m_context->getProcAddress(name));
}

bool QtGlContext::doMakeCurrent() { return m_context->makeCurrent(m_surface.get()); }

void QtGlContext::doDoneCurrent() {
    // The viewport's context reads what was made here: finish it before another context uses it.
    m_context->functions()->glFinish();
    m_context->doneCurrent();
}

namespace {
std::unique_ptr<QtGlContext>& displaySlot() {
    static std::unique_ptr<QtGlContext> slot;
    return slot;
}
std::string& displayError() {
    static std::string e;
    return e;
}
}  // namespace

QtGlContext* displayContext(std::string* error) {
    auto& slot = displaySlot();
    if (!slot && displayError().empty()) {
        auto c = QtGlContext::create();
        if (c) slot = std::move(*c);
        else displayError() = c.error().message;
    }
    if (!slot && error) *error = displayError();
    return slot.get();
}

void releaseDisplayContext() {
    displaySlot().reset();
    displayError().clear();
}

}  // namespace tl::app
