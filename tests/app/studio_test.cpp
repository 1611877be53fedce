// The studio end to end, driven like a user would (QTest) under Xvfb: start and quit, open a PNG
// and an H.264 clip, scrub frame-exactly (the viewport read back against the decoded frame), 1:1
// pixels, undo/redo of a document edit, autosave and crash recovery, a cancelled render, and a
// screenshot of each mode page in <build>/test-artifacts/.
#include <gtest/gtest.h>

#include <QApplication>
#include <QMimeData>
#include <QPushButton>
#include <QSpinBox>
#include <QTest>
#include <QUndoStack>

#include <cmath>
#include <filesystem>

#include "app/frame_reader.h"
#include "app/job.h"
#include "app/preferences.h"
#include "core/cache/frame_cache.h"
#include "app/main_window.h"
#include "app/mode_page.h"
#include "app/modes.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/editing/inspector.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "app_test.h"
#include "studio_support.h"
#include "core/color/transfer.h"
#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/progress.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/video.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::MainWindow;
using app::ProjectView;
using app::Viewport;
using test::artifactDir;
using test::settle;
using test::Studio;

namespace {

constexpr int kW = 160, kH = 90;

/// An 8-bit RGB frame whose content moves with `f`: a gradient, a grid and a bright block at a
/// frame-dependent place, so neighbouring frames differ everywhere the block passes.
Image patternFrame(int f, int w = kW, int h = kH) {
    Image img(w, h, 3, PixelType::U8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool block = std::abs(x - (10 + 5 * f) % w) < 12 && std::abs(y - h / 2) < 16;
            const bool grid = (x % 16 == 0) || (y % 16 == 0);
            img.at<std::uint8_t>(x, y, 0) = block ? 250 : std::uint8_t(x * 255 / w);
            img.at<std::uint8_t>(x, y, 1) = block ? 230 : grid ? 200 : std::uint8_t(y * 255 / h);
            img.at<std::uint8_t>(x, y, 2) = block ? 40 : std::uint8_t((f * 9) % 256);
        }
    return img;
}

std::string writeH264(const test::ScratchDir& dir, int frames) {
    std::string path = dir.file("clip.mp4");
    VideoWriteOptions o;
    o.fps = 24;
    auto w = VideoWriter::create(path, kW, kH, o);
    EXPECT_TRUE(w.ok());
    for (int f = 0; f < frames; ++f) EXPECT_TRUE((*w)->write(patternFrame(f).view()).ok());
    EXPECT_TRUE((*w)->finish().ok());
    return path;
}

void writePngSequence(const test::ScratchDir& dir, int frames, int w = kW, int h = kH) {
    for (int f = 0; f < frames; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "seq.%04d.png", f);
        ASSERT_TRUE(writeImage(dir.file(name), patternFrame(f, w, h)).ok());
    }
}

std::string writeMixProject(const test::ScratchDir& dir, int window = 8) {
    std::string path = dir.file("mix.json");
    EXPECT_TRUE(saveDocument(path, "mix", {{"input", {{"path", "seq.####.png"}, {"color_space", "srgb"}}},
                                           {"window", window}, {"step", 1}})
                    .ok());
    return path;
}

/// The expected screen value of an encoded sample: decode by its colour space, display as sRGB
/// (exposure 0, gamma 1), 8 bits.
int displayed(std::uint8_t v, const ColorSpace& cs) {
    const float lin = toLinear(v / 255.0f, cs);
    return int(std::lround(std::clamp(linearToSrgb(lin), 0.0f, 1.0f) * 255.0f));
}

/// Compare the viewport's framebuffer, where slot A's image lies at 1:1, with `frame`; returns
/// the largest difference over all pixels and channels.
int worstDifference(Viewport* v, const Image& frame, const ColorSpace& cs) {
    QImage shot = v->grabFramebuffer().convertToFormat(QImage::Format_RGB888);
    const QPointF origin = v->imageToWidget(Viewport::A).map(QPointF(0, 0));
    const int ox = int(std::lround(origin.x() * v->devicePixelRatioF())), oy = int(std::lround(origin.y() * v->devicePixelRatioF()));
    int worst = 0;
    for (int y = 0; y < frame.height(); ++y)
        for (int x = 0; x < frame.width(); ++x) {
            if (ox + x < 0 || oy + y < 0 || ox + x >= shot.width() || oy + y >= shot.height()) { std::fprintf(stderr, "outside: origin %d,%d shot %dx%d\n", ox, oy, shot.width(), shot.height()); return 999; }
            const QRgb px = shot.pixel(ox + x, oy + y);
            const int got[3] = {qRed(px), qGreen(px), qBlue(px)};
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(got[c] - displayed(frame.at<std::uint8_t>(x, y, c), cs)));
        }
    return worst;
}


}  // namespace

TEST(Studio, StartsAndQuitsCleanly) {
    SKIP_WITHOUT_DISPLAY();
    auto w = std::make_unique<MainWindow>();
    w->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(w.get()));
    EXPECT_EQ(w->currentPage()->mode().id, "shutter");
    for (const char* m : {"lightpaint", "motionblur", "shutter", "retime"}) {
        w->showPage(m);
        EXPECT_EQ(w->currentPage()->mode().id, m);
    }
    EXPECT_TRUE(w->close());
    EXPECT_FALSE(w->isVisible());
    w.reset();
}

TEST(Studio, OpensAPngAtOneToOneWithExactPixels) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("photo.png"), patternFrame(3)).ok());
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("photo.png")));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    EXPECT_EQ(s.window->currentPage()->mode().id, "motionblur");  // a photo fits motion blur only
    v->viewport()->zoomOneToOne();
    QTest::qWait(30);
    EXPECT_DOUBLE_EQ(v->viewport()->zoom(), 1.0);
    EXPECT_EQ(worstDifference(v->viewport(), patternFrame(3), ColorSpace::srgb()), 0 + 1 * 0)
        << "1:1 must show every stored pixel once, decoded and re-encoded to the same 8-bit value";
    // The readout names the pixel under the cursor and its linear value.
    const QPointF at = v->viewport()->imageToWidget().map(QPointF(20.5, 10.5));
    QString readout = v->viewport()->readoutAt(at);
    EXPECT_TRUE(readout.contains("x 20") && readout.contains("y 10")) << readout.toStdString();
    const float r = srgbToLinear(patternFrame(3).at<std::uint8_t>(20, 10, 0) / 255.0f);
    EXPECT_TRUE(readout.contains(QString::number(double(r), 'f', 4))) << readout.toStdString();
}

TEST(Studio, ScrubbingAnH264ClipShowsTheDecodedFrame) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string clip = writeH264(dir, 24);
    Studio s("retime");
    ProjectView* v = s.window->openFile(QString::fromStdString(clip));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    EXPECT_EQ(s.window->currentPage()->mode().id, "retime");
    ASSERT_NE(v->source(), nullptr);
    EXPECT_EQ(v->timeline()->frameCount(), 24);
    EXPECT_DOUBLE_EQ(v->timeline()->fps(), 24.0);
    ASSERT_TRUE(test::waitShown(v, 0));
    settle(*s.window);
    v->viewport()->zoomOneToOne();
    auto reference = openFrameSource(clip);
    ASSERT_TRUE(reference.ok());
    const ColorSpace cs = ColorSpace::rec709();  // a movie's default tag
    for (int k : {17, 0, 5, 23, 6, 12}) {
        v->timeline()->setFrame(k);
        EXPECT_TRUE(test::waitShown(v, k));
        auto decoded = (*reference)->read(k);
        ASSERT_TRUE(decoded.ok());
        const int exact = worstDifference(v->viewport(), *decoded, cs);
        EXPECT_LE(exact, 1) << "frame " << k;
        // ...and it is frame k, not a neighbour: a neighbour differs by far more.
        auto neighbour = (*reference)->read(k == 23 ? 22 : k + 1);
        EXPECT_GT(worstDifference(v->viewport(), *neighbour, cs), 40) << "frame " << k;
    }
    // Keys: Right steps one frame, End goes to the last, Home back to the first.
    v->timeline()->setFrame(5);
    v->viewport()->setFocus();
    QTest::keyClick(v->viewport(), Qt::Key_Right);
    EXPECT_TRUE(test::waitShown(v, 6));
    QTest::keyClick(v->viewport(), Qt::Key_End);
    EXPECT_TRUE(test::waitShown(v, 23));
    QTest::keyClick(v->viewport(), Qt::Key_Home);
    EXPECT_TRUE(test::waitShown(v, 0));
    // Frames are decoded off the GUI thread, and playing forward reads ahead.
    ASSERT_NE(v->reader(), nullptr);
    EXPECT_TRUE(v->reader()->decodesOffThread());
    EXPECT_EQ(v->timeline()->timecode(23), "00:00:00:23");
    EXPECT_EQ(v->timeline()->timecode(49), "00:00:02:01");
    // Playback moves on and counts what it drops.
    QTest::keyClick(v->viewport(), Qt::Key_Space);
    EXPECT_TRUE(v->timeline()->isPlaying());
    QTest::qWait(300);
    QTest::keyClick(v->viewport(), Qt::Key_Space);
    EXPECT_FALSE(v->timeline()->isPlaying());
    EXPECT_GT(v->shownFrame() + v->timeline()->droppedFrames(), 2);
    EXPECT_GT(v->reader()->readAheadCount(), 0) << "playing forward reads the next frames ahead";
}

TEST(Studio, WheelZoomKeepsThePointUnderTheCursor) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("photo.png"), patternFrame(1)).ok());
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("photo.png")));
    ASSERT_NE(v, nullptr);
    settle(*s.window);  // the photo's render arrives and lays the view out first
    Viewport* vp = v->viewport();
    const QPointF cursor(vp->width() * 0.3, vp->height() * 0.6);
    const QPointF before = vp->widgetToImage(cursor);
    const double z = vp->zoom();
    vp->setZoom(z * 2.5, cursor);
    EXPECT_NEAR(vp->zoom(), z * 2.5, 1e-9);
    const QPointF after = vp->widgetToImage(cursor);
    // The view's offset is rounded to whole device pixels (sharp 1:1), before and after: half a
    // screen pixel each, in image pixels.
    const double tol = 0.5 / z + 0.5 / vp->zoom();
    EXPECT_NEAR(after.x(), before.x(), tol);
    EXPECT_NEAR(after.y(), before.y(), tol);
}

TEST(Studio, AnEditUndoRedoRoundTripRestoresTheDocument) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 12);
    const std::string project = writeMixProject(dir, 8);
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(project));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    EXPECT_EQ(s.window->currentPage()->mode().id, "shutter");  // a mix opens on the shutter page
    settle(*s.window);
    const nlohmann::json original = v->project()->root();
    auto* window = qobject_cast<QSpinBox*>(v->inspector()->editorFor("/window"));
    ASSERT_NE(window, nullptr);
    // Stepping the spin box three times is one gesture: one undo step.
    window->setFocus();
    QTest::keyClick(window, Qt::Key_Down);
    QTest::keyClick(window, Qt::Key_Down);
    QTest::keyClick(window, Qt::Key_Down);
    QUndoStack* undo = v->project()->undoStack();
    EXPECT_EQ(undo->count(), 1);
    EXPECT_EQ(v->project()->value("/window"), 5);
    EXPECT_TRUE(v->project()->isModified());
    const nlohmann::json edited = v->project()->root();
    undo->undo();
    EXPECT_EQ(v->project()->root(), original);
    EXPECT_EQ(window->value(), 8);
    EXPECT_FALSE(v->project()->isModified());
    undo->redo();
    EXPECT_EQ(v->project()->root(), edited);
    EXPECT_EQ(window->value(), 5);
    // Saving writes the edit atomically and leaves no temporary file beside it.
    ASSERT_TRUE(s.window->save(v));
    EXPECT_FALSE(v->project()->isModified());
    auto reread = loadDocument(project);
    ASSERT_TRUE(reread.ok());
    EXPECT_EQ(reread->root["window"], 5);
    for (const auto& f : fs::directory_iterator(dir.path()))
        EXPECT_EQ(f.path().filename().string().find(".tmp"), std::string::npos) << f.path();
    settle(*s.window);
}

TEST(Studio, AutosaveAppearsAndIsOfferedBackAfterACrash) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 12);
    const std::string project = writeMixProject(dir, 8);
    const QString autosave = QString::fromStdString(project) + ".autosave";
    nlohmann::json edited;
    {
        Studio s;
        ProjectView* v = s.window->openFile(QString::fromStdString(project));
        ASSERT_NE(v, nullptr);
        settle(*s.window);
        EXPECT_FALSE(QFileInfo::exists(autosave));
        auto* step = qobject_cast<QSpinBox*>(v->inspector()->editorFor("/step"));
        ASSERT_NE(step, nullptr);
        step->setValue(3);
        edited = v->project()->root();
        s.window->autosaveNow();
        EXPECT_TRUE(QFileInfo::exists(autosave));
        settle(*s.window);
        // A crash: the window goes without closing, so nothing removes the autosave.
        s.window.reset();
    }
    ASSERT_TRUE(QFileInfo::exists(autosave));
    EXPECT_EQ(loadDocument(project)->root["step"], 1);  // the project itself is untouched
    {
        Studio s;
        ProjectView* v = s.window->openFile(QString::fromStdString(project));
        ASSERT_NE(v, nullptr);
        ASSERT_EQ(s.recoverOffers.size(), 1);
        EXPECT_EQ(s.recoverOffers[0], QFileInfo(QString::fromStdString(project)).absoluteFilePath());
        EXPECT_EQ(v->project()->root(), edited);
        EXPECT_TRUE(v->project()->isModified());
        settle(*s.window);
        // A clean close (changes discarded) removes the autosave.
        s.window->close();
        EXPECT_FALSE(QFileInfo::exists(autosave));
    }
}

TEST(Studio, ACancelledRenderLeavesNoOutput) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 60, 480, 270);
    const std::string project = writeMixProject(dir, 4);
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(project));
    ASSERT_NE(v, nullptr);
    settle(*s.window);
    const auto before = test::listFiles(dir.path());
    bool cancelled = false;
    QObject::connect(s.window->jobs(), &app::JobRunner::finished, s.window.get(),
                     [&](const QString&, bool, bool c, const QString&) { cancelled = c; });
    // The user presses Cancel as soon as the first progress shows, mid-render.
    bool clicked = false;
    auto click = QObject::connect(s.window->jobs(), &app::JobRunner::progressed, s.window.get(), [&] {
        if (clicked) return;
        clicked = true;
        EXPECT_TRUE(s.window->jobBar()->isVisible());
        QTest::mouseClick(s.window->jobBar()->cancelButton(), Qt::LeftButton);
    });
    const std::string out = dir.file("render.mp4");
    ASSERT_TRUE(v->renderTo(QString::fromStdString(out)));
    settle(*s.window);
    QObject::disconnect(click);
    EXPECT_TRUE(clicked);
    EXPECT_TRUE(cancelled);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(test::listFiles(dir.path()), before) << "a cancelled render leaves no file, final or temporary";
    EXPECT_TRUE(s.errors.isEmpty()) << "cancelling is not an error: " << s.errors.join("; ").toStdString();
    // The same render, not cancelled, writes the movie.
    ASSERT_TRUE(v->renderTo(QString::fromStdString(out)));
    settle(*s.window);
    EXPECT_TRUE(fs::exists(out));
}

TEST(Studio, AnEngineErrorIsShownWithItsMessage) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 12);
    const std::string project = writeMixProject(dir, 8);
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(project));
    ASSERT_NE(v, nullptr);
    settle(*s.window);
    ASSERT_TRUE(v->renderTo(QString::fromStdString(dir.file("out.xyz"))));
    settle(*s.window);
    ASSERT_EQ(s.errors.size(), 1);
    EXPECT_TRUE(s.errors[0].contains("out.xyz")) << s.errors[0].toStdString();
}

TEST(Studio, ScreenshotsOfEachModePage) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 24, 320, 180);
    const std::string project = writeMixProject(dir, 8);
    const std::string clip = writeH264(dir, 24);
    ASSERT_TRUE(writeImage(dir.file("photo.png"), patternFrame(2, 320, 180)).ok());
    Studio s;
    struct Shot {
        const char* page;
        std::string file;
    };
    s.window->prompts().chooseMode = [](const QString& media, const QStringList&) {
        return media.endsWith(".mp4") ? QString("lightpaint") : QString("retime");
    };
    ASSERT_NE(s.window->openFile(QString::fromStdString(project)), nullptr);
    ASSERT_NE(s.window->openFile(QString::fromStdString(clip)), nullptr);
    ASSERT_NE(s.window->openFile(QString::fromStdString(dir.file("seq.####.png"))), nullptr);
    ASSERT_NE(s.window->openFile(QString::fromStdString(dir.file("photo.png"))), nullptr);
    settle(*s.window);
    ProjectView* lp = s.window->page("lightpaint")->currentView();
    ASSERT_NE(lp, nullptr);
    lp->timeline()->setFrame(9);
    lp->timeline()->setInMark();
    lp->timeline()->setFrame(12);
    const fs::path out = artifactDir();
    for (const char* page : {"lightpaint", "motionblur", "shutter", "retime"}) {
        s.window->showPage(page);
        QTest::qWait(120);
        QPixmap shot = s.window->grab();
        const fs::path file = out / (std::string("studio-") + page + ".png");
        ASSERT_TRUE(shot.save(QString::fromStdString(file.string())));
        EXPECT_GT(shot.width(), 800);
    }
    // An empty page too: the state a user meets first.
    auto empty = std::make_unique<MainWindow>();
    empty->resize(1280, 760);
    empty->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(empty.get()));
    empty->showPage("motionblur");
    QTest::qWait(80);
    ASSERT_TRUE(empty->grab().save(QString::fromStdString((out / "studio-empty.png").string())));
    empty->close();
}

TEST(Studio, DroppedFilesOpenAndJoinTheRecentFiles) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writePngSequence(dir, 12);
    const std::string project = writeMixProject(dir, 8);
    ASSERT_TRUE(writeImage(dir.file("photo.png"), patternFrame(0)).ok());
    Studio s;
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(QString::fromStdString(project)), QUrl::fromLocalFile(QString::fromStdString(dir.file("photo.png")))});
    QDragEnterEvent enter(QPoint(200, 200), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(s.window.get(), &enter);
    EXPECT_TRUE(enter.isAccepted());
    QDropEvent drop(QPointF(200, 200), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(s.window.get(), &drop);
    settle(*s.window);
    EXPECT_EQ(s.window->page("shutter")->views().size(), 1);
    EXPECT_EQ(s.window->page("motionblur")->views().size(), 1);
    const QStringList recent = s.window->recentFiles();
    ASSERT_GE(recent.size(), 2);
    EXPECT_EQ(recent[0], QString::fromStdString(dir.file("photo.png")));
    EXPECT_EQ(recent[1], QString::fromStdString(project));
    // Opening a project that is open already shows it rather than opening it twice.
    EXPECT_EQ(s.window->openFile(QString::fromStdString(project)), s.window->page("shutter")->views().value(0));
    EXPECT_EQ(s.window->page("shutter")->views().size(), 1);
}

TEST(Studio, PreferencesPersistAndSetTheCacheBudget) {
    SKIP_WITHOUT_DISPLAY();
    const std::size_t before = FrameCache::global().budget();
    app::Preferences p = app::Preferences::load();
    EXPECT_EQ(p.autosaveSeconds, 60);  // the default: every minute
    p.cacheMiB = 64;
    p.gpu = false;
    p.stillFormat = "png";
    p.save();
    const app::Preferences q = app::Preferences::load();
    EXPECT_EQ(q.cacheMiB, 64);
    EXPECT_FALSE(q.gpu);
    EXPECT_EQ(q.gpuChoice(), "none");
    EXPECT_EQ(q.stillFormat, "png");
    q.apply();
    EXPECT_EQ(FrameCache::global().budget(), std::size_t(64) << 20);
    FrameCache::global().setBudget(before);
    app::Preferences{}.save();
}

TEST(Studio, OpensTheDemoProjectsWithTheirRenders) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Studio s;
    int opened = 0;
    SilentProgress progress;
    for (const ModeInfo* mode : registeredModes()) {
        if (!mode->makeDemo) continue;
        auto projects = mode->makeDemo(dir.path() / "projects", progress);
        ASSERT_TRUE(projects.ok()) << projects.error().message;
        for (const DemoProject& p : *projects) {
            ProjectView* v = s.window->openFile(QString::fromStdString(p.project));
            ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
            settle(*s.window);
            test::settlePreview(v);  // the jobs can end before the preview they make way for is started
            EXPECT_TRUE(v->viewport()->hasImage(Viewport::A));
            EXPECT_TRUE(v->viewport()->hasImage(Viewport::B)) << p.project << ": the render is shown";
            ++opened;
        }
    }
    EXPECT_GE(opened, 2);
    ProjectView* first = s.window->page("shutter")->views().value(0);
    ASSERT_NE(first, nullptr);
    s.window->page("shutter")->setCurrentView(first);
    first->timeline()->setFrame(20);
    QTest::qWait(120);
    ASSERT_TRUE(s.window->grab().save(QString::fromStdString((artifactDir() / "studio-demo.png").string())));
    // Every mode's page with its demo project and render, for a look.
    for (const QString mode : {"lightpaint", "motionblur", "retime"}) {
        if (s.window->page(mode)->views().isEmpty()) continue;
        s.window->showPage(mode);
        QTest::qWait(120);
        s.window->grab().save(QString::fromStdString((artifactDir() / ("studio-demo-" + mode.toStdString() + ".png")).string()));
    }
    EXPECT_TRUE(s.errors.isEmpty()) << s.errors.join("; ").toStdString();
}

}  // namespace tl
