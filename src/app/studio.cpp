#include "app/studio.h"

#include <QApplication>
#include <QFileInfo>
#include <QPalette>
#include <QStyleFactory>
#include <QSurfaceFormat>

#include "app/main_window.h"
#include "app/preferences.h"
#include "app/qt_gl_context.h"
#include "core/display.h"

// The icons are compiled into the static tl_app library: register them by hand.
static void initStudioResources() { Q_INIT_RESOURCE(resources); }

namespace tl::app {

bool hasDisplay() { return tl::hasDisplay(); }

std::string noDisplayReason() { return tl::noDisplayReason(); }

void configureOpenGl() {
    QSurfaceFormat format;
    format.setVersion(4, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setDepthBufferSize(0);
    format.setStencilBufferSize(8);  // QPainter's clipping on the overlays
    format.setSwapInterval(1);
    QSurfaceFormat::setDefaultFormat(format);
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
}

void applyStudioLook() {
    initStudioResources();
    QCoreApplication::setOrganizationName("timelight");
    QCoreApplication::setApplicationName("timelight");
    QCoreApplication::setApplicationVersion(TL_VERSION);
    QApplication::setStyle(QStyleFactory::create("Fusion"));
    // A neutral dark grey, as in grading and compositing tools: the image, not the chrome, sets
    // the viewer's adaptation.
    QPalette p;
    const QColor window(45, 45, 48), base(30, 30, 32), text(214, 214, 214), disabled(120, 120, 124);
    const QColor highlight(64, 128, 200);
    p.setColor(QPalette::Window, window);
    p.setColor(QPalette::WindowText, text);
    p.setColor(QPalette::Base, base);
    p.setColor(QPalette::AlternateBase, QColor(38, 38, 41));
    p.setColor(QPalette::ToolTipBase, QColor(60, 60, 64));
    p.setColor(QPalette::ToolTipText, text);
    p.setColor(QPalette::PlaceholderText, disabled);
    p.setColor(QPalette::Text, text);
    p.setColor(QPalette::Button, QColor(56, 56, 60));
    p.setColor(QPalette::ButtonText, text);
    p.setColor(QPalette::BrightText, QColor(255, 90, 90));
    p.setColor(QPalette::Highlight, highlight);
    p.setColor(QPalette::HighlightedText, Qt::white);
    p.setColor(QPalette::Link, highlight.lighter(130));
    p.setColor(QPalette::Mid, QColor(36, 36, 38));
    p.setColor(QPalette::Dark, QColor(25, 25, 27));
    p.setColor(QPalette::Light, QColor(70, 70, 74));
    for (auto role : {QPalette::WindowText, QPalette::Text, QPalette::ButtonText})
        p.setColor(QPalette::Disabled, role, disabled);
    QApplication::setPalette(p);
    QFont f = QApplication::font();
    f.setPointSizeF(9.5);
    QApplication::setFont(f);
}

int runStudio(const std::vector<std::string>& files) {
    configureOpenGl();
    static int argc = 1;
    static char name[] = "timelight";
    static char* argv[] = {name, nullptr};
    QApplication qapp(argc, argv);
    applyStudioLook();
    Preferences::load().apply();
    int status = 0;
    {
        MainWindow window;
        window.show();
        for (const std::string& f : files) window.openFile(QString::fromStdString(f));
        status = qapp.exec();
    }
    releaseDisplayContext();
    return status;
}

}  // namespace tl::app

// The studio as a loadable module (libtimelight-studio.so): the command line loads it only when
// it opens a window (cli/studio_loader.cpp) and calls this C entry, so that no other command
// loads Qt.
extern "C" __attribute__((visibility("default"))) int timelight_studio_run(int count, const char* const* files) {
    std::vector<std::string> list(files, files + count);
    return tl::app::runStudio(list);
}
