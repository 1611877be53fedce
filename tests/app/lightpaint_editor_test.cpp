// The light painting page's animation and drawings, driven as an artist uses them: a stroke
// painted with the brush becomes the path of a moving light from the inspector's button, its
// progress curve is edited in the curve editor, the timeline scrubs the animation (B equals the
// command line's frame), Render to File writes the movie the command line writes; a drawing is
// imported, placed in the frame and lights it; the preparation's problems are listed with their
// frames.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QPushButton>
#include <QTest>
#include <QToolButton>
#include <QTreeWidget>

#include <cmath>
#include <filesystem>

#include "app/editing/curve_editor.h"
#include "app/editing/edit_session.h"
#include "app/editing/viewport_tools.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/mode_registry.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "lightpaint/coverage.h"
#include "painting_support.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using nlohmann::json;

namespace {

using test::dragImage;

/// A press, moves and a release on a plain widget (the curve editor).
void dragWidget(QWidget* w, QPointF from, QPointF to) {
    QTest::mousePress(w, Qt::LeftButton, {}, from.toPoint());
    for (int i = 1; i <= 8; ++i) {
        const QPointF at = from + (to - from) * (i / 8.0);
        QMouseEvent move(QEvent::MouseMove, at, w->mapToGlobal(at), Qt::NoButton, Qt::LeftButton, {});
        QApplication::sendEvent(w, &move);
    }
    QTest::mouseRelease(w, Qt::LeftButton, {}, to.toPoint());
}

double sumOf(ConstImageView v, QRect r) {
    double s = 0;
    for (int y = r.top(); y <= r.bottom(); ++y)
        for (int x = r.left(); x <= r.right(); ++x)
            for (int c = 0; c < 3; ++c) s += sampleAsFloat(v, x, y, c);
    return s;
}

}  // namespace

TEST(LightpaintEditor, AStrokeBecomesAnAnimationThatTheTimelinePlaysAndRenderToFileWrites) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    FramePtr ambient = vp->image(Viewport::B);  // no light painted yet
    ASSERT_TRUE(ambient);
    // A stroke across the frame with the brush.
    QTest::keyClick(vp, Qt::Key_B);
    std::vector<QPointF> path;
    for (int i = 0; i <= 12; ++i) path.push_back({20.0 + 10 * i, 45.0});
    dragImage(vp, path);
    ASSERT_EQ(view->project()->root()["strokes"].size(), 1u);
    test::settlePreview(view);
    const int captureFrames = view->timeline()->frameCount();

    // Selected with V, the inspector's button makes it the path of a moving light.
    QTest::keyClick(vp, Qt::Key_V);
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {80, 45}).widget);
    ASSERT_EQ(view->session()->selection().size(), 1);
    QTest::qWait(50);
    auto* animate = studio.window->findChild<QPushButton*>("action-animate");
    ASSERT_NE(animate, nullptr);
    EXPECT_EQ(animate->text(), "Animate a light along this stroke");
    QTest::mouseClick(animate, Qt::LeftButton);
    const json root = view->project()->root();
    ASSERT_TRUE(root["animation"].is_object());
    const std::string id = root["strokes"][0].value("id", "");
    EXPECT_FALSE(id.empty()) << "the stroke got an id to be named by";
    EXPECT_EQ(root["animation"]["stroke"], id);
    EXPECT_EQ(view->timeline()->frameCount(), 48) << "the timeline holds the animation's frames";

    // The progress curve, with nothing selected: drag its last key down to half the path.
    QTest::keyClick(vp, Qt::Key_Escape);
    QTest::qWait(50);
    auto* curve = studio.window->findChild<app::editing::CurveEditor*>();
    ASSERT_NE(curve, nullptr);
    ASSERT_EQ(curve->keys().size(), 2u);
    EXPECT_EQ(curve->keys()[1].time, 47.0);
    dragWidget(curve, curve->keyToWidget(1), curve->valueToWidget(47, 0.5));
    const json progress = view->project()->root()["animation"]["progress"];
    ASSERT_TRUE(progress.is_object()) << view->project()->root()["animation"].dump();
    EXPECT_NEAR(progress["keys"][1]["v"].get<double>(), 0.5, 0.03) << progress.dump();
    EXPECT_EQ(progress["keys"][1]["t"].get<double>(), 47.0);

    // Scrubbing: B is the animation's frame 30, as the command line renders it.
    view->timeline()->setFrame(30);
    test::settlePreview(view);
    FramePtr b = vp->image(Viewport::B);
    ASSERT_TRUE(b);
    ASSERT_TRUE(studio.window->save(view));
    const std::string project = dir.file("painting.json");
    test::renderSaved(project, dir.file("frame.%04d.exr"), FrameRange{30, 30});
    auto cli = readImage(dir.file("frame.0030.exr"));
    ASSERT_TRUE(cli.ok()) << cli.error().message;
    EXPECT_TRUE(test::imagesNear(b->view(), convert(cli->view(), PixelType::Float).view(), 1e-6f));
    // Where the light is at frame 30 (half way at the end: ~ 0.31 of the path) it is brighter
    // than at the path's far end, which it never reaches now.
    auto light = [&](QRect r) { return sumOf(b->view(), r) - sumOf(ambient->view(), r); };
    EXPECT_GT(light(QRect(48, 30, 20, 30)), 3.0 * std::max(0.0, light(QRect(115, 30, 20, 30))));
    EXPECT_GT(light(QRect(48, 30, 20, 30)), 0.5);
    vp->grab().save(QString::fromStdString((test::artifactDir() / "lightpaint-animation.png").string()));
    studio.window->grab().save(QString::fromStdString((test::artifactDir() / "lightpaint-animation-window.png").string()));

    // Render to File writes the movie the command line writes.
    studio.saveAnswer = [&](const QString&) { return QString::fromStdString(dir.file("studio.mkv")); };
    studio.action("Render to &File…")->trigger();
    test::settle(*studio.window, 120000);
    EXPECT_TRUE(studio.errors.isEmpty()) << studio.errors.join("; ").toStdString();
    test::renderSaved(project, dir.file("cli.mkv"));
    auto a = openFrameSource(dir.file("studio.mkv"));
    auto c = openFrameSource(dir.file("cli.mkv"));
    ASSERT_TRUE(a.ok() && c.ok());
    ASSERT_EQ((*a)->info().frameCount, 48);
    ASSERT_EQ((*c)->info().frameCount, 48);
    for (int f : {0, 30, 47}) {
        auto fa = (*a)->read(f), fc = (*c)->read(f);
        ASSERT_TRUE(fa.ok() && fc.ok());
        EXPECT_TRUE(test::imagesNear(fa->view(), fc->view(), 0.0f)) << "frame " << f;
    }

    // The button on the animated stroke stops the animation; the timeline is the capture's again.
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {80, 45}).widget);
    QTest::qWait(50);
    animate = studio.window->findChild<QPushButton*>("action-animate");
    ASSERT_NE(animate, nullptr);
    EXPECT_EQ(animate->text(), "Stop the animation");
    QTest::mouseClick(animate, Qt::LeftButton);
    EXPECT_TRUE(view->project()->root().value("animation", json()).is_null());
    EXPECT_EQ(view->timeline()->frameCount(), captureFrames);
}

TEST(LightpaintEditor, AnImportedDrawingIsPlacedInTheFrameAndLightsIt) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    FramePtr before = view->viewport()->image(Viewport::B);
    ASSERT_TRUE(before);
    // A white ring on black, 40 x 20.
    Image ring(40, 20, 3, PixelType::U8);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 40; ++x) {
            const double r = std::hypot((x + 0.5 - 20) / 2.0, y + 0.5 - 10);
            for (int c = 0; c < 3; ++c) ring.at<std::uint8_t>(x, y, c) = r > 6 && r < 9 ? 255 : 0;
        }
    ASSERT_TRUE(writeImage(dir.file("ring.png"), ring.view()).ok());
    studio.window->prompts().openFileName = [&](const QString&, const QString&) { return QString::fromStdString(dir.file("ring.png")); };
    QAction* import = studio.action("&Import…");
    ASSERT_NE(import, nullptr);
    import->trigger();
    EXPECT_TRUE(studio.errors.isEmpty()) << studio.errors.join("; ").toStdString();
    const json drawings = view->project()->root()["drawings"];
    ASSERT_EQ(drawings.size(), 1u);
    // Half the frame's width, the bitmap's aspect, in the middle of the 160 x 90 frame.
    EXPECT_EQ(drawings[0]["rect"], json::array({40.0, 25.0, 80.0, 40.0}));
    EXPECT_EQ(fs::path(drawings[0]["path"].get<std::string>()).filename(), "ring.png");
    EXPECT_EQ(view->session()->selection(), QList<app::editing::ItemRef>({{"drawing", 0, -1}}));
    test::settlePreview(view);
    FramePtr after = view->viewport()->image(Viewport::B);
    ASSERT_TRUE(after);
    EXPECT_GT(sumOf(after->view(), QRect(40, 25, 80, 40)), sumOf(before->view(), QRect(40, 25, 80, 40)) * 1.05)
        << "the drawing's light";

    // Its corner handle scales it (V, the selected drawing's bottom-right corner dragged).
    Viewport* vp = view->viewport();
    QTest::keyClick(vp, Qt::Key_V);
    dragImage(vp, {{120, 65}, {125, 68}, {130, 70}});
    const json rect = view->project()->root()["drawings"][0]["rect"];
    EXPECT_NEAR(rect[2].get<double>(), 90.0, 1.0);
    EXPECT_NEAR(rect[3].get<double>(), 45.0, 1.0);
    // With Shift the corner keeps the drawing's aspect (2:1): a mostly sideways drag.
    const QPointF corner(40 + rect[2].get<double>(), 25 + rect[3].get<double>());
    std::vector<QPointF> sideways;
    for (QPointF q : {corner, corner + QPointF(5, 1), corner + QPointF(10, 2)}) sideways.push_back(QPointF(test::spot(vp, q).widget));
    test::drag(vp, sideways, Qt::ShiftModifier);
    const json kept = view->project()->root()["drawings"][0]["rect"];
    EXPECT_NEAR(kept[2].get<double>() / kept[3].get<double>(), 2.0, 0.02) << kept.dump();
    EXPECT_GT(kept[2].get<double>(), rect[2].get<double>() + 5);
    test::settlePreview(view);
}


TEST(LightpaintEditor, ThePreparationsProblemsAreListedWithTheirFrames) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    auto bundle = lightpaint::preparedCapture(view->project()->loaded());
    ASSERT_TRUE(bundle.has_value());
    const auto& problems = (*bundle)->problems();
    ASSERT_FALSE(problems.empty()) << "the sample's pole hides the light on each pass";

    // A click on the tool bar's "Capture problems" opens the list: one row per problem, its
    // frames beside it.
    auto* action = studio.window->findChild<QAction*>("window-problems");
    ASSERT_NE(action, nullptr);
    QToolButton* button = nullptr;
    for (QToolButton* b : view->findChildren<QToolButton*>())
        if (b->defaultAction() == action) button = b;
    ASSERT_NE(button, nullptr);
    QTest::mouseClick(button, Qt::LeftButton);
    QWidget* window = view->pageWindow("problems");
    ASSERT_NE(window, nullptr);
    EXPECT_TRUE(window->isVisible());
    auto* tree = window->findChild<QTreeWidget*>("captureProblems");
    if (!tree) tree = qobject_cast<QTreeWidget*>(window);
    ASSERT_NE(tree, nullptr);
    ASSERT_EQ(tree->topLevelItemCount(), int(problems.size()));
    for (int i = 0; i < tree->topLevelItemCount(); ++i) {
        const QTreeWidgetItem* row = tree->topLevelItem(i);
        const auto& p = problems[std::size_t(i)];
        EXPECT_EQ(row->data(0, Qt::UserRole).toString().toStdString(), p.kind);
        EXPECT_EQ(row->text(0).toStdString(), p.message);
        QStringList frames;
        for (int f : p.frames) frames << QString::number(f);
        EXPECT_EQ(row->text(1), frames.join(", "));
    }
    window->grab().save(QString::fromStdString((test::artifactDir() / "lightpaint-problems.png").string()));
}

}  // namespace tl
