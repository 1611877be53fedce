#pragma once
// The studio window as the tests drive it: prompts that never block, and waiting for its jobs.
#include <QApplication>
#include <QMenuBar>
#include <QTest>

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include <QTreeWidgetItem>

#include "app/editing/outliner.h"
#include "app/job.h"
#include "app/main_window.h"
#include "app/project_view.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "core/progress.h"

namespace tl::test {

using app::MainWindow;

/// The window with prompts that never block: recovery accepted, unsaved changes discarded,
/// clips opened on `clipMode`, errors recorded, save dialogs recorded and answered by `saveAnswer`
/// (which cancels them by default).
struct Studio {
    std::unique_ptr<MainWindow> window = std::make_unique<MainWindow>();
    QStringList errors, recoverOffers;
    struct SaveAsked {
        QString title, proposed, filter;
    };
    QList<SaveAsked> saveAsked;
    std::function<QString(const QString& proposed)> saveAnswer = [](const QString&) { return QString(); };
    QStringList chooseAsked;
    std::function<int(const QString& title, const QStringList& items)> chooseAnswer;
    explicit Studio(const QString& clipMode = "shutter") {
        auto& p = window->prompts();
        p.error = [this](const QString& m) { errors << m; };
        p.recover = [this](const QString& project, const QString&) { recoverOffers << project; return true; };
        p.unsaved = [](const QString&) { return MainWindow::Unsaved::Discard; };
        p.chooseMode = [clipMode](const QString&, const QStringList&) { return clipMode; };
        // A new shutter project asks how its clip was shot: fully exposed, unless a test says.
        p.chooseItem = [this](const QString& title, const QStringList& items) {
            chooseAsked << title;
            if (chooseAnswer) return chooseAnswer(title, items);
            for (int i = 0; i < items.size(); ++i)
                if (items[i].startsWith("Fully exposed")) return i;
            return -1;
        };
        p.saveFileName = [this](const QString& title, const QString& proposed, const QString& filter) {
            saveAsked.push_back({title, proposed, filter});
            return saveAnswer(proposed);
        };
        window->resize(1280, 760);
        window->show();
        EXPECT_TRUE(QTest::qWaitForWindowExposed(window.get()));
        // Shortcuts go to the active window; Xvfb has no window manager to activate it.
        QApplication::setActiveWindow(window.get());
    }
    ~Studio() {
        if (window) window->close();
    }
    /// A menu action by its text ("Save &As…").
    QAction* action(const QString& text) const {
        for (QAction* menu : window->menuBar()->actions())
            if (menu->menu())
                for (QAction* a : menu->menu()->actions())
                    if (a->text() == text) return a;
        return nullptr;
    }
};

/// Wait until every job (the preview render a project starts on open) is done.
inline void settle(MainWindow& w, int timeoutMs = 60000) {
    EXPECT_TRUE(w.jobs()->wait(timeoutMs));
    QTest::qWait(50);
}

/// Wait until slot A shows input frame `frame` (clips arrive from the reader thread).
inline bool waitShown(app::ProjectView* v, int frame, int timeoutMs = 10000) {
    for (int waited = 0; waited < timeoutMs && v->shownFrame() != frame; waited += 5) QTest::qWait(5);
    QTest::qWait(5);
    return v->shownFrame() == frame;
}

/// Wait until the page's preview shows the document as it is now.
inline void settlePreview(app::ProjectView* v) {
    for (int waited = 0; waited < 60000 && !v->previewUpToDate(); waited += 10) QTest::qWait(10);
    EXPECT_TRUE(v->previewUpToDate());
    QTest::qWait(10);
}

/// A user's mouse on a widget: press, moves with the button held, release; widget points.
inline void drag(QWidget* w, const std::vector<QPointF>& path, Qt::KeyboardModifiers mods = {}) {
    QTest::mousePress(w, Qt::LeftButton, mods, path.front().toPoint());
    for (std::size_t i = 1; i < path.size(); ++i) {
        QMouseEvent move(QEvent::MouseMove, path[i].toPoint(), w->mapToGlobal(path[i].toPoint()), Qt::NoButton,
                         Qt::LeftButton, mods);
        QApplication::sendEvent(w, &move);
    }
    QTest::mouseRelease(w, Qt::LeftButton, mods, path.back().toPoint());
}

/// Where an image point lies on the viewport (a whole widget pixel, as a mouse can be), and the
/// image point that pixel maps back to.
struct Spot {
    QPoint widget;
    QPointF image;
};
inline Spot spot(app::Viewport* v, QPointF image) {
    const QPoint w = v->imageToWidget(app::Viewport::A).map(image).toPoint();
    return {w, v->imageToWidget(app::Viewport::A).inverted().map(QPointF(w))};
}

/// A drag through image points of slot A, one mouse move per point.
inline void dragImage(app::Viewport* v, const std::vector<QPointF>& points) {
    std::vector<QPointF> path;
    for (const QPointF& p : points) path.push_back(QPointF(spot(v, p).widget));
    drag(v, path);
}

/// `timelight render` of a saved project into `out` (a still, a movie, a sequence; `frames`: a
/// chunk), as the command line renders it.
inline void renderSaved(const std::string& project, const std::string& out, std::optional<FrameRange> frames = std::nullopt) {
    auto doc = loadDocument(project);
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    SilentProgress p;
    RenderOptions o;
    o.gpu = "none";
    o.quiet = true;
    o.frames = frames;
    Status s = findMode(doc->mode)->render(RenderJob{*doc, out, o}, p);
    ASSERT_TRUE(s.ok()) << s.error().message;
}

/// An image file as the studio reads a preview back: linear float (empty when unreadable).
inline Image readLinear(const std::string& path) {
    auto img = readImage(path);
    EXPECT_TRUE(img.ok()) << (img ? "" : img.error().message);
    return img ? convert(img->view(), PixelType::Float) : Image();
}

/// renderSaved into `out`, read back as the studio reads its preview.
inline Image renderedImage(const std::string& project, const std::string& out) {
    renderSaved(project, out);
    return readLinear(out);
}

/// Open a project on its page and wait until its jobs and preview are done.
inline app::ProjectView* openProject(Studio& studio, const std::string& path) {
    app::ProjectView* view = studio.window->openFile(QString::fromStdString(path));
    EXPECT_NE(view, nullptr) << studio.errors.join("; ").toStdString();
    if (view) {
        settle(*studio.window, 120000);
        settlePreview(view);
    }
    return view;
}

/// A click on an item's row in the outliner, as a user selects it.
inline void clickRow(app::editing::Outliner* o, const app::editing::ItemRef& r) {
    QTreeWidgetItem* row = o->rowOf(r);
    ASSERT_NE(row, nullptr) << r.kind.toStdString() << " " << r.index;
    o->scrollToItem(row);
    QTest::mouseClick(o->viewport(), Qt::LeftButton, {}, o->visualItemRect(row).center());
    QTest::qWait(20);
}

/// The timeline moved to a frame, and the page's preview of it.
inline void goToFrame(app::ProjectView* view, int frame) {
    view->timeline()->setFrame(frame);
    QTest::qWait(20);
    settlePreview(view);
}

/// Mean absolute difference over RGB (a huge value when the sizes differ).
inline double meanDifferenceRgb(ConstImageView a, ConstImageView b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e9;
    double sum = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 3; ++c) sum += std::abs(sampleAsFloat(a, x, y, c) - sampleAsFloat(b, x, y, c));
    return sum / (3.0 * a.width() * a.height());
}

inline std::filesystem::path artifactDir() {
    std::filesystem::path d = std::filesystem::path(TL_BINARY_DIR) / "test-artifacts";
    std::filesystem::create_directories(d);
    return d;
}

}  // namespace tl::test
