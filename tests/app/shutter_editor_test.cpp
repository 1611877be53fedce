// The shutter page driven as an editor uses it, with real mouse and key events on the window: a
// new shutter painted on its bars, a scribble drawn with B into it, keys at two frames and the
// interpolated shape, coefficient overlay and probe between them; the timeline walks the output's
// frames, and the page's frame is the command line's render of the saved project.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QPushButton>
#include <QSpinBox>
#include <QTest>
#include <QToolButton>
#include <QTreeWidgetItem>

#include <cmath>
#include <filesystem>

#include "app/editing/bar_graph_editor.h"
#include "app/editing/edit_session.h"
#include "app/editing/inspector.h"
#include "app/editing/keyframe_lanes.h"
#include "app/editing/outliner.h"
#include "app/editing/viewport_tools.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/mode_registry.h"
#include "shutter/render.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using app::editing::BarGraphEditor;
using nlohmann::json;

namespace {

/// The demo clip (320 × 180, 96 frames at 240 fps) in `dir`, and a project on it with `shutters`
/// (window 16, every 8th frame, a sharp default).
std::string project(const test::ScratchDir& dir, const json& shutters) {
    SilentProgress progress;
    auto demo = shutter::makeShutterDemo(dir.path(), progress);
    EXPECT_TRUE(demo.ok()) << (demo ? "" : demo.error().message);
    json f = shutter::demoProjectFields("media/speeds.####.exr", 320, 180);
    f["shutters"] = shutters;
    const std::string path = dir.file("design.json");
    EXPECT_TRUE(saveDocument(path, "shutter", f).ok());
    return path;
}

QPointF pointOf(const json& j) { return {j[0].get<double>(), j[1].get<double>()}; }

/// The viewport's pixel over an image point of slot A, as the user sees it.
QColor shownAt(Viewport* vp, QPointF image) {
    const QImage shot = vp->grab().toImage();
    return shot.pixelColor(test::spot(vp, image).widget);
}

const std::vector<float> kOnes(16, 1.0f);

/// A box shutter "long" with one scribble (its one key at input frame 0), open on its page, the
/// scribble selected.
struct OneScribblePage {
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = nullptr;
    Viewport* vp = nullptr;
    const app::editing::ItemRef scribble{"annotation", 0, 0};
    OneScribblePage(json annotationFields, const json& points) {
        annotationFields["kind"] = "scribble";
        annotationFields["keys"] = {{{"t", 0}, {"points", points}}};
        const std::string path = project(dir, json::array({{{"name", "long"}, {"weights", kOnes}, {"annotations", {annotationFields}}}}));
        view = test::openProject(studio, path);
        if (!view) return;
        vp = view->viewport();
        test::clickRow(view->outliner(), scribble);
    }
};

}  // namespace

TEST(ShutterEditor, ANewShutterPaintedOnItsBarsAndAScribbleDrawnWithBAreTheDocumentAndTheRender) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string path = project(dir, json::array());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, path);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();

    // The timeline walks the output: every 8th frame whose 16-frame window fits 96 frames.
    EXPECT_EQ(view->timeline()->frameCount(), 11);

    // The default shutter's row, then "New shutter": a box over the window, selected.
    test::clickRow(view->outliner(), {"default", 0});
    auto* add = studio.window->findChild<QPushButton*>("action-new-shutter");
    ASSERT_NE(add, nullptr);
    QTest::mouseClick(add, Qt::LeftButton);
    QTest::qWait(30);
    ASSERT_EQ(view->project()->root()["shutters"].size(), 1u);
    EXPECT_EQ(view->project()->root()["shutters"][0]["name"], "shutter 1");
    const app::editing::ItemRef first{"shutter", 0};
    ASSERT_EQ(view->session()->selection().size(), 1);
    EXPECT_EQ(view->session()->selection().front(), first);

    // Paint its bars: the second half closed, in one drag across bars 8 … 15 at height 0.
    auto* bars = qobject_cast<BarGraphEditor*>(view->inspector()->editorFor("/shutters/0/weights"));
    ASSERT_NE(bars, nullptr);
    const QPointF from = bars->barPoint(8, 0.0), to = bars->barPoint(15, 0.0);
    test::drag(bars, {from, (from + to) / 2, to});
    const json w = view->project()->root()["shutters"][0]["weights"];
    ASSERT_EQ(w.size(), 16u);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(w[std::size_t(i)].get<double>(), i < 8 ? 1.0 : 0.0, 1e-6) << "bar " << i;

    // B: a scribble on the current frame goes into the selected shutter, as drawn.
    QTest::keyClick(vp, Qt::Key_B);
    ASSERT_EQ(view->tools()->toolNamed(), "brush");
    const std::vector<QPointF> drawn = {{40, 120}, {70, 126}, {100, 130}, {130, 128}};
    test::dragImage(vp, drawn);
    test::settlePreview(view);
    const json annotations = view->project()->root()["shutters"][0]["annotations"];
    ASSERT_EQ(annotations.size(), 1u);
    const json& a = annotations[0];
    EXPECT_EQ(a["kind"], "scribble");
    EXPECT_DOUBLE_EQ(a["width"].get<double>(), view->tools()->brushWidth());
    ASSERT_EQ(a["keys"].size(), 1u);
    EXPECT_EQ(a["keys"][0]["t"], 0);
    ASSERT_EQ(a["keys"][0]["points"].size(), drawn.size());
    for (std::size_t i = 0; i < drawn.size(); ++i) {
        const QPointF at = test::spot(vp, drawn[i]).image;
        EXPECT_NEAR(pointOf(a["keys"][0]["points"][i]).x(), at.x(), 1e-3) << i;
        EXPECT_NEAR(pointOf(a["keys"][0]["points"][i]).y(), at.y(), 1e-3) << i;
    }

    // The page's frame at output frame 3 is the command line's render of the saved file there.
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    test::goToFrame(view, 3);
    EXPECT_EQ(view->session()->frame(), 24.0) << "output frame 3 sits at input frame M(3) = 24";
    ASSERT_TRUE(test::waitShown(view, 24));
    ASSERT_TRUE(vp->image(Viewport::B));
    test::renderSaved(path, dir.file("cli.####.exr"), FrameRange{3, 3});
    const Image cli = test::readLinear(dir.file("cli.0003.exr"));
    ASSERT_FALSE(cli.empty());
    EXPECT_LE(test::meanDifferenceRgb(vp->image(Viewport::B)->view(), cli.view()), 1.0 / 1024);
    EXPECT_TRUE(view->lastPreview().startsWith("frame: ")) << view->lastPreview().toStdString();

    // The timeline shows the input's frames instead: the same moment, every input frame.
    auto* output = studio.window->findChild<QAction*>("timeline-output");
    ASSERT_NE(output, nullptr);
    output->trigger();
    test::settlePreview(view);
    EXPECT_EQ(view->timeline()->frameCount(), 96);
    EXPECT_EQ(view->timeline()->frame(), 24);
    EXPECT_EQ(view->session()->frame(), 24.0);
    // There B is the output as it would be at that input frame: the same frame 3 here.
    EXPECT_LE(test::meanDifferenceRgb(vp->image(Viewport::B)->view(), cli.view()), 1.0 / 1024);
    output->trigger();
    EXPECT_EQ(view->timeline()->frameCount(), 11);
    EXPECT_EQ(view->timeline()->frame(), 3);

    test::settlePreview(view);
    test::clickRow(view->outliner(), {"shutter", 0});
    view->grab().save(QString::fromStdString((test::artifactDir() / "shutter-bars.png").string()));

    // K on the shutter keys its weights at this frame, on its lane.
    QTest::keyClick(vp, Qt::Key_K);
    const json keys = view->project()->root()["shutters"][0]["keys"];
    ASSERT_EQ(keys.size(), 1u);
    EXPECT_EQ(keys[0]["t"], 24);
    EXPECT_EQ(keys[0]["weights"], w);
    ASSERT_TRUE(view->lanes()->shownItem().has_value());
    EXPECT_EQ(view->lanes()->shownItem()->kind, "shutter");
    EXPECT_NEAR(view->lanes()->diamondCentre(0).x(), view->timeline()->xOfFrame(3, view->lanes()->width()), 0.5)
        << "the key at input frame 24 sits at output frame 3";
}

TEST(ShutterEditor, KeysAtTwoFramesInterpolateTheScribbleAndTheOverlayAndProbeFollowIt) {
    SKIP_WITHOUT_DISPLAY();
    OneScribblePage page({{"width", 20}, {"influence_radius", 0.05}}, {{60, 90}, {80, 90}});
    ASSERT_NE(page.view, nullptr);
    test::Studio& studio = page.studio;
    ProjectView* view = page.view;
    Viewport* vp = page.vp;
    const app::editing::ItemRef scribble = page.scribble;
    // At output frame 8 (input frame 64) the scribble is dragged 80 px right: a key there.
    test::goToFrame(view, 8);
    ASSERT_EQ(view->session()->frame(), 64.0);
    QTest::keyClick(vp, Qt::Key_V);
    test::dragImage(vp, {{70, 90}, {100, 90}, {150, 90}});
    const QPointF moved = test::spot(vp, {150, 90}).image - test::spot(vp, {70, 90}).image;
    EXPECT_NEAR(moved.x(), 80.0, 1.0);
    json keys = view->project()->root()["shutters"][0]["annotations"][0]["keys"];
    ASSERT_EQ(keys.size(), 2u);
    EXPECT_EQ(keys[0]["t"], 0);
    EXPECT_EQ(keys[1]["t"], 64);
    // The move is the key's position; its shape stays the first key's.
    EXPECT_EQ(pointOf(keys[1]["points"][0]), QPointF(60, 90));
    EXPECT_EQ(pointOf(keys[1]["points"][1]), QPointF(80, 90));
    EXPECT_NEAR(keys[1]["position"][0].get<double>(), moved.x(), 1e-3);
    EXPECT_NEAR(keys[1]["position"][1].get<double>(), moved.y(), 1e-3);
    // K at the first key's frame keeps the shape as it is there (no new key).
    test::goToFrame(view, 0);
    QTest::keyClick(vp, Qt::Key_K);
    keys = view->project()->root()["shutters"][0]["annotations"][0]["keys"];
    ASSERT_EQ(keys.size(), 2u);
    EXPECT_EQ(pointOf(keys[0]["points"][0]), QPointF(60, 90));

    // The middle frame: output 4, input 32, the scribble half way.
    test::goToFrame(view, 4);
    const app::editing::Geometry g = view->session()->geometry(scribble);
    ASSERT_EQ(g.points.size(), 2u);
    // Off the centre line (drawn over the overlay), inside the scribble's band.
    const QPointF middle((60 + 80) / 2.0 + moved.x() / 2, 96);
    EXPECT_NEAR(g.points[0].x(), 60 + moved.x() / 2, 1e-3);
    EXPECT_NEAR(g.points[1].x(), 80 + moved.x() / 2, 1e-3);

    // The coefficient overlay, opaque: the shutter's colour on the scribble where it is now, the
    // default's far from it and where the scribble was at the first key.
    auto* overlay = studio.window->findChild<QAction*>("overlay-coefficients");
    ASSERT_NE(overlay, nullptr);
    overlay->setChecked(true);
    auto* opacity = studio.window->findChild<QSpinBox*>("overlay-opacity-coefficients");
    ASSERT_NE(opacity, nullptr);
    opacity->setValue(100);
    view->session()->setSelection({});
    QTest::qWait(30);
    const QColor on = shownAt(vp, middle), far = shownAt(vp, {250, 40}), before = shownAt(vp, {58, 90});
    EXPECT_NEAR(on.red(), 255, 3);
    EXPECT_NEAR(on.green(), 160, 3);
    EXPECT_NEAR(on.blue(), 50, 3);
    EXPECT_NEAR(far.red(), 200, 3);
    EXPECT_NEAR(far.blue(), 200, 3);
    EXPECT_GT(before.blue() - on.blue(), 60) << "the first key's place is no longer the shutter's";
    view->grab().save(QString::fromStdString((test::artifactDir() / "shutter-coefficients.png").string()));

    // The probe (X): under the scribble that shutter's weights exactly; far from it the default's.
    QTest::keyClick(vp, Qt::Key_X);
    ASSERT_EQ(view->tools()->toolNamed(), "probe");
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, middle).widget);
    ASSERT_TRUE(view->tools()->probeReading().has_value());
    EXPECT_EQ(view->tools()->probeReading()->values, kOnes);
    EXPECT_TRUE(view->tools()->probeReading()->text.startsWith("long 1.00")) << view->tools()->probeReading()->text.toStdString();
    view->grab().save(QString::fromStdString((test::artifactDir() / "shutter-probe.png").string()));
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {250, 40}).widget);
    ASSERT_TRUE(view->tools()->probeReading().has_value());
    std::vector<float> sharp(16, 0.0f);
    sharp[0] = 1.0f;  // the demo's default: a delta at the window's first frame
    EXPECT_EQ(view->tools()->probeReading()->values, sharp);
    EXPECT_FALSE(view->tools()->probeBox().isEmpty());
    // Esc hides it; the document never changed for the probe.
    const json root = view->project()->root();
    QTest::keyClick(vp, Qt::Key_Escape);
    EXPECT_FALSE(view->tools()->probeReading().has_value());
    EXPECT_EQ(view->project()->root(), root);
}


TEST(ShutterEditor, ANewProjectOnAClipAsksHowItWasShot) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    project(dir, json::array());
    const QString clip = QString::fromStdString(dir.file("media/speeds.####.exr"));
    test::Studio studio;
    QStringList offered;
    studio.chooseAnswer = [&](const QString&, const QStringList& items) {
        offered = items;
        return -1;
    };
    // Cancelled: no project.
    EXPECT_EQ(studio.window->newProject("shutter", clip), nullptr);
    ASSERT_EQ(studio.chooseAsked.size(), 1);
    EXPECT_TRUE(studio.chooseAsked[0].contains("shutter angle"));
    // A sequence has no frame rate: 180° is offered first, fully exposed second.
    ASSERT_GE(offered.size(), 2);
    EXPECT_TRUE(offered[0].startsWith("180°")) << offered[0].toStdString();
    EXPECT_TRUE(offered[1].startsWith("Fully exposed")) << offered[1].toStdString();

    studio.chooseAnswer = [](const QString&, const QStringList&) { return 0; };
    ProjectView* shot180 = studio.window->newProject("shutter", clip);
    ASSERT_NE(shot180, nullptr);
    EXPECT_EQ(shot180->project()->root()["source"], json({{"fully_exposed", false}, {"shutter_angle", 180.0}}));
    // The default shutter is there to edit: a box over the window.
    EXPECT_EQ(shot180->project()->root()["default_shutter"], json({{"name", "default"}, {"weights", kOnes}}));
    ASSERT_NE(shot180->outliner()->rowOf({"default", 0}), nullptr);
    EXPECT_FALSE(shot180->project()->isModified()) << "the answer is the new document, not an edit";
    // Its timeline walks the output of the prepared clip: 95 intervals × 2 + 1 frames, window 16.
    EXPECT_EQ(shot180->timeline()->frameCount(), 95 * 2 + 1 - 15);
    studio.window->jobs()->cancel();
    test::settle(*studio.window);

    studio.chooseAnswer = [](const QString&, const QStringList&) { return 1; };
    ProjectView* full = studio.window->newProject("shutter", clip);
    ASSERT_NE(full, nullptr);
    EXPECT_EQ(full->project()->root()["source"], json({{"fully_exposed", true}}));
    EXPECT_EQ(full->timeline()->frameCount(), 96 - 15);
    test::settle(*studio.window);
}


TEST(ShutterEditor, TheRotateAndScaleHandlesKeyTheTurnAndTheSizeAndTheyInterpolate) {
    SKIP_WITHOUT_DISPLAY();
    OneScribblePage page({{"width", 10}}, {{100, 90}, {140, 90}});
    ASSERT_NE(page.view, nullptr);
    ProjectView* view = page.view;
    Viewport* vp = page.vp;
    const app::editing::ItemRef scribble = page.scribble;
    test::goToFrame(view, 8);  // input frame 64
    QTest::keyClick(vp, Qt::Key_V);
    auto frame = view->tools()->transformFrame();
    ASSERT_TRUE(frame.has_value());
    // A quarter turn clockwise: the handle above the shape dragged round to its right.
    const QPointF c = frame->centre, v = frame->rotateHandle - c;
    const QPointF quarter = c + QPointF(-v.y(), v.x());
    const QPointF half = c + QPointF(v.x() - v.y(), v.y() + v.x()) / std::sqrt(2.0);
    test::drag(vp, {frame->rotateHandle, half, quarter});
    json keys = view->project()->root()["shutters"][0]["annotations"][0]["keys"];
    ASSERT_EQ(keys.size(), 2u);
    EXPECT_EQ(keys[1]["t"], 64);
    EXPECT_NEAR(keys[1]["rotation"].get<double>(), 90.0, 1.5);
    // Twice the size: a corner dragged to twice its distance from the centre.
    frame = view->tools()->transformFrame();
    ASSERT_TRUE(frame.has_value());
    const QPointF corner = frame->box.bottomRight();
    test::drag(vp, {corner, frame->centre + (corner - frame->centre) * 1.5, frame->centre + (corner - frame->centre) * 2.0});
    keys = view->project()->root()["shutters"][0]["annotations"][0]["keys"];
    ASSERT_EQ(keys.size(), 2u);
    EXPECT_NEAR(keys[1]["scale"].get<double>(), 2.0, 0.05);
    // The shape at input frame 64: vertical, 80 px long, about the same centre.
    app::editing::Geometry g = view->session()->geometry(scribble);
    ASSERT_EQ(g.points.size(), 2u);
    EXPECT_NEAR(QLineF(g.points[0], g.points[1]).length(), 80.0, 2.0);
    EXPECT_NEAR(std::abs(g.points[1].x() - g.points[0].x()), 0.0, 2.5);
    EXPECT_NEAR((g.points[0].x() + g.points[1].x()) / 2, 120.0, 0.5);
    // Half way (output frame 4, input 32) it has turned 45° and grown by half: a turn, not a fold.
    test::goToFrame(view, 4);
    g = view->session()->geometry(scribble);
    ASSERT_EQ(g.points.size(), 2u);
    const QLineF segment(g.points[0], g.points[1]);
    EXPECT_NEAR(segment.length(), 60.0, 2.0);
    EXPECT_NEAR(std::fmod(360.0 - segment.angle(), 180.0), 45.0, 1.5) << "clockwise on screen (y down)";
    view->grab().save(QString::fromStdString((test::artifactDir() / "shutter-transform.png").string()));
}

}  // namespace tl
