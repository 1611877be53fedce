// The editing toolkit driven as a person uses it: real mouse and key events on the studio's
// viewport, outliner and keyframe lanes (QTest under Xvfb), asserting the document JSON, the
// undo history, the overlay read back and the preview's pixels. The project is of a small test
// mode registered here ("testshapes": rectangles, brush strokes, pen paths and keyed lassos
// painted white over a black frame of the input's size), so the toolkit is tested without any
// real mode's names.
#include <gtest/gtest.h>

#include <QApplication>
#include <QContextMenuEvent>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QPushButton>
#include <QSlider>
#include <QMenu>
#include <QTimer>
#include <QSpinBox>
#include <QTest>
#include <QUndoStack>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "app/editing/bar_graph_editor.h"
#include "app/editors/editors.h"
#include "app/editing/edit_session.h"
#include "app/editing/inspector.h"
#include "app/editing/keyframe_lanes.h"
#include "app/editing/outliner.h"
#include "app/editing/viewport_tools.h"
#include "app/mode_page.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/shortcuts.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/geometry/polyline.h"
#include "core/geometry/raster.h"
#include "core/geometry/spline.h"
#include "core/color/transfer.h"
#include "core/io/image_io.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using nlohmann::json;
using namespace app::editing;
using test::drag;
using test::settle;
using test::settlePreview;
using test::spot;
using test::Spot;
using test::Studio;

namespace {

constexpr int kW = 200, kH = 120;

/// Milliseconds the test mode's render takes, in steps of 10 ms that each check for Cancel.
std::atomic<int> g_renderDelayMs{0};
std::atomic<int> g_rendersStarted{0};

std::vector<glm::vec2> points(const json& j) {
    std::vector<glm::vec2> out;
    for (const QPointF& p : pointsFromJson(j)) out.emplace_back(float(p.x()), float(p.y()));
    return out;
}

/// The test mode's engine: rectangles, strokes (their width) and lassos (at still_frame) in white.
Status renderShapes(const RenderJob& job, Progress& progress) {
    ++g_rendersStarted;
    const json& root = job.document.root;
    for (int waited = 0; waited < g_renderDelayMs; waited += 10) {
        if (!progress.step("painting", waited, g_renderDelayMs)) return Error::cancelled();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    Image out(kW, kH, 3, PixelType::Float);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c) out.at<float>(x, y, c) = 0.0f;
    for (const json& r : root.value("rects", json::array())) {
        if (!r.is_array() || r.size() != 4) return Error::badInput("rects: a rectangle has 4 numbers");
        for (int y = std::max(0, int(std::ceil(r[1].get<double>() - 0.5))); y < std::min(kH, int(std::ceil(r[3].get<double>() - 0.5))); ++y)
            for (int x = std::max(0, int(std::ceil(r[0].get<double>() - 0.5))); x < std::min(kW, int(std::ceil(r[2].get<double>() - 0.5))); ++x)
                for (int c = 0; c < 3; ++c) out.at<float>(x, y, c) = 1.0f;
    }
    Image mask(kW, kH, 1, PixelType::Float);
    for (const char* key : {"strokes", "paths"})
        for (const json& s : root.value(key, json::array()))
            drawStroke(mask.view(), points(s.value("points", json::array())), s.value("width_px", 1.0f));
    const double t = root.value("still_frame", 0);
    for (const json& l : root.value("lassos", json::array())) {
        Geometry g = keyedShapeKind("l", "L", "/lassos", app::editing::Shape::Polygon).geometry(l, t);
        std::vector<glm::vec2> poly;
        for (const QPointF& p : g.points) poly.emplace_back(float(p.x()), float(p.y()));
        if (poly.size() >= 3) fillLasso(mask.view(), poly);
    }
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c) out.at<float>(x, y, c) = std::max(out.at<float>(x, y, c), mask.at<float>(x, y, 0));
    return writeImage(job.output, out);
}

const ModeRegistrar kRegistrar(ModeInfo{"testshapes", "shapes in white (the editing toolkit's tests)", renderShapes,
                                        [](const fs::path&, Progress&) -> Expected<std::vector<DemoProject>> {
                                            return std::vector<DemoProject>{};
                                        },
                                        {}, "/input"});

/// The test mode's editor: what a mode's editor folder declares.
const bool kSpec = [] {
    EditorSpec spec;
    spec.page = "motionblur";  // any page: the toolkit names none
    spec.kinds.push_back(rectKind("rect", "Rectangles", "/rects"));
    ItemKind stroke = pointListKind("stroke", "Strokes", "/strokes");
    stroke.nameKey = "id";
    spec.kinds.push_back(stroke);
    spec.kinds.push_back(pointListKind("path", "Paths", "/paths"));
    spec.kinds.push_back(keyedShapeKind("lasso", "Lassos", "/lassos", app::editing::Shape::Polygon));
    spec.tools = {{ToolId::Rectangle, "rect", json::object(), "Drag to draw a rectangle"},
                  {ToolId::Brush, "stroke", {{"id", "stroke"}}, "Drag to paint a stroke"},
                  {ToolId::Erase, "stroke", {{"id", "erase"}, {"erase", true}}, "Drag to erase"},
                  {ToolId::Pen, "path", json::object(), "Click the path's points"},
                  {ToolId::Lasso, "lasso", json::object(), "Drag around the area"}};
    registerEditorSpec("testshapes", spec);
    return true;
}();

/// A second test mode whose marks live inside groups ("/groups/*/marks"): a nested kind.
const ModeRegistrar kGroupsRegistrar(ModeInfo{"testgroups", "groups of marks (the editing toolkit's tests)",
                                              [](const RenderJob& job, Progress&) -> Status {
                                                  return writeImage(job.output, Image(kW, kH, 3, PixelType::Float));
                                              },
                                              [](const fs::path&, Progress&) -> Expected<std::vector<DemoProject>> {
                                                  return std::vector<DemoProject>{};
                                              },
                                              {}, "/input"});
const bool kGroupsSpec = [] {
    EditorSpec spec;
    spec.page = "motionblur";
    ItemKind group = rectKind("group", "Groups", "/groups", "box");
    group.nameKey = "id";
    spec.kinds.push_back(group);
    spec.kinds.push_back(pointListKind("mark", "Marks", "/groups/*/marks"));
    spec.tools = {{ToolId::Rectangle, "group", {{"id", "g"}}, "Drag to draw a group"},
                  {ToolId::Brush, "mark", json::object(), "Drag to mark inside the selected group"}};
    registerEditorSpec("testgroups", spec);
    return true;
}();

/// A third test mode on a clip page: output frame f is a flat grey of f / 100, rendered in
/// g_renderDelayMs; a one-frame chunk (--frames) of a sequence pattern, as the studio asks.
const ModeRegistrar kClipRegistrar(ModeInfo{
    "testclip", "a clip whose frames are their numbers (the editing toolkit's tests)",
    [](const RenderJob& job, Progress& progress) -> Status {
        for (int waited = 0; waited < g_renderDelayMs; waited += 10) {
            if (!progress.step("rendering", waited, g_renderDelayMs)) return Error::cancelled();
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        const int f = job.options.frames ? job.options.frames->first : 0;
        Image out(16, 16, 3, PixelType::Float);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x)
                for (int c = 0; c < 3; ++c) out.at<float>(x, y, c) = f / 100.0f;
        char name[512];
        std::snprintf(name, sizeof name, job.output.c_str(), f);
        return writeImage(job.options.frames ? std::string(name) : job.output, out);
    },
    [](const fs::path&, Progress&) -> Expected<std::vector<DemoProject>> { return std::vector<DemoProject>{}; },
    {}, "/input"});
const bool kClipSpec = [] {
    EditorSpec spec;
    spec.page = "shutter";
    registerEditorSpec("testclip", spec);
    return true;
}();

Image grey(int w, int h) {
    Image img(w, h, 3, PixelType::U8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at<std::uint8_t>(x, y, c) = std::uint8_t(60 + (x / 20 + y / 20) % 2 * 40);
    return img;
}

/// A test-mode project on one photo, or on a 30-frame sequence (`clip`).
std::string writeShapesProject(const test::ScratchDir& dir, bool clip = false, json fields = json::object()) {
    if (clip) {
        for (int f = 0; f < 30; ++f) {
            char name[32];
            std::snprintf(name, sizeof name, "seq.%04d.png", f);
            EXPECT_TRUE(writeImage(dir.file(name), grey(kW, kH)).ok());
        }
    } else {
        EXPECT_TRUE(writeImage(dir.file("bg.png"), grey(kW, kH)).ok());
    }
    fields["input"] = {{"path", clip ? "seq.####.png" : "bg.png"}};
    const std::string path = dir.file("shapes.json");
    EXPECT_TRUE(saveDocument(path, "testshapes", fields).ok());
    return path;
}

/// A right click on a widget (the context-menu event a user's right button sends) and the choice
/// of the menu's action named `text`, as the user would click it.
void rightClickAndChoose(QWidget* w, QPoint at, const QString& text) {
    bool chosen = false;
    QTimer::singleShot(50, [&] {
        auto* menu = qobject_cast<QMenu*>(QApplication::activePopupWidget());
        if (!menu) return;
        for (QAction* a : menu->actions())
            if (a->text() == text) {
                QTest::mouseClick(menu, Qt::LeftButton, {}, menu->actionGeometry(a).center());
                chosen = true;
                return;
            }
        menu->close();
    });
    QContextMenuEvent e(QContextMenuEvent::Mouse, at, w->mapToGlobal(at));
    QApplication::sendEvent(w, &e);
    QTest::qWait(20);
    EXPECT_TRUE(chosen) << "the menu offers " << text.toStdString();
}

/// A saved rectangle [x0, y0, x1, y1] has the dragged corners, within half a pixel.
void expectCorners(const json& r, QPointF a, QPointF b, double zoom) {
    ASSERT_TRUE(r.is_array() && r.size() == 4u) << r.dump();
    EXPECT_NEAR(r[0].get<double>(), a.x(), 0.5) << "zoom " << zoom;
    EXPECT_NEAR(r[1].get<double>(), a.y(), 0.5) << "zoom " << zoom;
    EXPECT_NEAR(r[2].get<double>(), b.x(), 0.5) << "zoom " << zoom;
    EXPECT_NEAR(r[3].get<double>(), b.y(), 0.5) << "zoom " << zoom;
}

struct Page {
    Studio studio;
    ProjectView* view = nullptr;
    explicit Page(const std::string& project, const QString& clipMode = "shutter") : studio(clipMode) {
        view = studio.window->openFile(QString::fromStdString(project));
        EXPECT_NE(view, nullptr) << studio.errors.join("; ").toStdString();
        if (view) settle(*studio.window);
    }
    Viewport* vp() const { return view->viewport(); }
    json root() const { return view->project()->root(); }
    QUndoStack* undo() const { return view->project()->undoStack(); }
    void key(int k, Qt::KeyboardModifiers m = {}) { QTest::keyClick(vp(), Qt::Key(k), m); }
    void zoom(double z) {
        vp()->setZoom(z, QPointF(vp()->width() / 2.0, vp()->height() / 2.0));
        QTest::qWait(10);
    }
    void shot(const std::string& name) {
        QTest::qWait(30);
        view->grab().save(QString::fromStdString((test::artifactDir() / ("tool-" + name + ".png")).string()));
    }
};

}  // namespace

TEST(EditingTools, EveryToolKeyIsInTheShortcutTable) {
    QString all;
    for (const auto& g : app::studioShortcuts())
        for (const auto& s : g.shortcuts) all += s.keys + "\n";
    for (ToolId t : {ToolId::Select, ToolId::Rectangle, ToolId::Brush, ToolId::Erase, ToolId::Pen, ToolId::Lasso, ToolId::Hand})
        EXPECT_TRUE(all.contains(QString(toolKey(t)) + "\n")) << toolName(t);
    EXPECT_TRUE(all.contains("K\n"));
    // Every mode's own tool keys too, and none of them taken by the timeline or the viewer.
    app::editors::registerModeEditors();
    for (const char* mode : {"motionblur", "lightpaint", "shutter", "retime"}) {
        const app::editing::EditorSpec* spec = app::editing::editorSpec(mode);
        ASSERT_NE(spec, nullptr) << mode;
        for (const app::editing::ToolBinding& b : spec->tools) {
            for (QChar key : {b.shortcut(), b.cycleKey}) {
                if (key.isNull()) continue;
                EXPECT_TRUE(all.contains(QString(key) + "\n") || all.contains(QString(key) + ",")) << mode << " " << b.toolName().toStdString();
                for (const char* taken : {"J", "L", "I", "O", "F", "A", "S", "W", "T", "K"})
                    EXPECT_NE(QString(key), QString(taken)) << mode << " " << b.toolName().toStdString() << " takes a key in use";
            }
        }
    }
}

TEST(EditingTools, RectangleCornersFollowTheDragAtEveryZoom) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    page.key(Qt::Key_R);
    EXPECT_EQ(page.view->tools()->tool(), ToolId::Rectangle);
    EXPECT_TRUE(page.view->findChild<QLabel*>("toolHint")->text().contains("Esc cancels"));
    int expectedSteps = 0;
    for (double z : {1.0, 2.5, 0.3}) {
        page.zoom(z);
        // At 2.5 the image overflows the view: drag where its corner area is on screen.
        const QPointF a0 = z > 2 ? QPointF(60.3, 40.6) : QPointF(30.3, 20.6), b0 = a0 + QPointF(52.4, 31.2);
        const Spot a = spot(page.vp(), a0), b = spot(page.vp(), b0);
        drag(page.vp(), {QPointF(a.widget), QPointF(a.widget) + QPointF(7, 3), QPointF(b.widget)});
        ++expectedSteps;
        EXPECT_EQ(page.undo()->count(), expectedSteps) << "one drag is one undo step (zoom " << z << ")";
        expectCorners(page.root()["rects"].back(), a.image, b.image, z);
    }
    page.shot("rectangle");
    // Undo and redo restore the JSON exactly.
    const json three = page.root();
    page.undo()->undo();
    EXPECT_EQ(page.root()["rects"].size(), 2u);
    page.undo()->redo();
    EXPECT_EQ(page.root(), three);
    page.undo()->setIndex(0);
    EXPECT_FALSE(page.root().contains("rects")) << "undoing the first rectangle leaves the file as it was";
}

TEST(EditingTools, ToolsWorkOverTheRenderSideBySideAsOverTheInput) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    ASSERT_EQ(page.vp()->compare(), Viewport::Compare::SideBySide);
    page.key(Qt::Key_R);
    const QTransform overB = page.vp()->imageToWidget(Viewport::B);
    const QPoint a = overB.map(QPointF(40.2, 30.7)).toPoint(), b = overB.map(QPointF(90.6, 70.1)).toPoint();
    drag(page.vp(), {QPointF(a), QPointF(a) + QPointF(5, 5), QPointF(b)});
    expectCorners(page.root()["rects"][0], overB.inverted().map(QPointF(a)), overB.inverted().map(QPointF(b)), page.vp()->zoom());
}

TEST(EditingTools, BrushDragGivesAStrokeThroughTheDraggedPointsWithTheSetWidth) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    page.zoom(2.0);
    page.key(Qt::Key_B);
    EXPECT_EQ(page.view->tools()->tool(), ToolId::Brush);
    const double w0 = page.view->tools()->brushWidth();
    page.key(Qt::Key_BracketRight);
    page.key(Qt::Key_BracketRight);
    const double width = page.view->tools()->brushWidth();
    EXPECT_NEAR(width, w0 * 1.5625, 1e-9);
    std::vector<QPointF> path;
    std::vector<QPointF> imagePoints;
    for (int i = 0; i <= 8; ++i) {
        const Spot s = spot(page.vp(), QPointF(70 + 7 * i, 50 + 3 * std::sin(i)));
        path.push_back(QPointF(s.widget));
        imagePoints.push_back(s.image);
    }
    QTest::mouseMove(page.vp(), path[3].toPoint());
    page.shot("brush");
    drag(page.vp(), path);
    ASSERT_EQ(page.undo()->count(), 1);
    const json s = page.root()["strokes"][0];
    EXPECT_EQ(s["id"], "stroke") << "the binding's template is merged in";
    EXPECT_NEAR(s["width_px"].get<double>(), width, 1e-3);
    const std::vector<QPointF> got = pointsFromJson(s["points"]);
    for (const QPointF& want : imagePoints) {
        double best = 1e9;
        for (const QPointF& g : got) best = std::min(best, QLineF(g, want).length());
        EXPECT_LT(best, 0.5) << "the stroke passes through " << want.x() << ", " << want.y();
    }
    // The preview renders it: B is white under the stroke, black away from it.
    settlePreview(page.view);
    FramePtr b = page.vp()->image(Viewport::B);
    ASSERT_TRUE(b);
    EXPECT_FLOAT_EQ(b->at<float>(int(imagePoints[4].x()), int(imagePoints[4].y()), 0), 1.0f);
    EXPECT_FLOAT_EQ(b->at<float>(10, 10, 0), 0.0f);
}

TEST(EditingTools, PenClicksGiveExactlyTheClickedPoints) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    page.zoom(1.5);
    page.key(Qt::Key_P);
    std::vector<QPointF> want;
    for (QPointF p : {QPointF(20, 20), QPointF(80, 30), QPointF(120, 90), QPointF(150, 40), QPointF(170, 100)}) {
        const Spot s = spot(page.vp(), p);
        QTest::mouseClick(page.vp(), Qt::LeftButton, {}, s.widget);
        want.push_back(s.image);
    }
    EXPECT_EQ(page.undo()->count(), 0) << "a path in progress does not touch the document";
    page.shot("pen");
    page.key(Qt::Key_Backspace);  // removes the last point
    want.pop_back();
    page.key(Qt::Key_Return);
    ASSERT_EQ(page.undo()->count(), 1);
    const std::vector<QPointF> got = pointsFromJson(page.root()["paths"][0]["points"]);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_NEAR(got[i].x(), want[i].x(), 1e-3);
        EXPECT_NEAR(got[i].y(), want[i].y(), 1e-3);
    }
    // A double-click finishes too, with the double-clicked point as the last.
    const Spot a = spot(page.vp(), QPointF(30, 100)), b = spot(page.vp(), QPointF(90, 110));
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, a.widget);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, b.widget);
    QTest::mouseDClick(page.vp(), Qt::LeftButton, {}, b.widget);
    ASSERT_EQ(page.root()["paths"].size(), 2u);
    EXPECT_EQ(pointsFromJson(page.root()["paths"][1]["points"]).size(), 2u);
}

TEST(EditingTools, APenPointPlacedWithADragIsCurved) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    page.zoom(1.5);
    page.key(Qt::Key_P);
    const Spot a = spot(page.vp(), QPointF(20, 90)), b = spot(page.vp(), QPointF(100, 20)), c = spot(page.vp(), QPointF(180, 90));
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, a.widget);
    drag(page.vp(), {QPointF(b.widget), QPointF(b.widget) + QPointF(12, 0), QPointF(b.widget) + QPointF(24, 0)});  // a curved point
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, c.widget);
    page.shot("pen-curved");
    page.key(Qt::Key_Return);
    const std::vector<QPointF> got = pointsFromJson(page.root()["paths"][0]["points"]);
    // The path passes through the three clicked points and follows the curve through them.
    const std::vector<glm::vec2> ctrl{{float(a.image.x()), float(a.image.y())}, {float(b.image.x()), float(b.image.y())},
                                      {float(c.image.x()), float(c.image.y())}};
    ASSERT_GT(got.size(), 6u);
    for (const glm::vec2& q : ctrl) {
        double best = 1e9;
        for (const QPointF& g : got) best = std::min(best, QLineF(g, QPointF(q.x, q.y)).length());
        EXPECT_LT(best, 1e-3);
    }
    std::vector<glm::vec2> path;
    for (const QPointF& g : got) path.emplace_back(float(g.x()), float(g.y()));
    float worst = 0.0f, bulge = 0.0f;
    for (int k : {0, 1})
        for (int i = 0; i <= 200; ++i) {
            const glm::vec2 q = catmullRomPoint(ctrl, false, k, i / 200.0f);
            worst = std::max(worst, distanceToPolyline(q, path));
            bulge = std::max(bulge, distanceToPolyline(q, ctrl));
        }
    EXPECT_LE(worst, 0.26f) << "the path is the curve, within the flattening tolerance";
    EXPECT_GT(bulge, 2.0f) << "and the curve is not the straight control polygon";
    EXPECT_EQ(page.undo()->count(), 1);
}

TEST(EditingTools, TheHandPansTheViewAndLeavesTheDocument) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false, {{"rects", {{10, 10, 40, 40}}}}));
    ASSERT_NE(page.view, nullptr);
    page.zoom(2.0);
    page.key(Qt::Key_H);
    EXPECT_EQ(page.view->tools()->tool(), ToolId::Hand);
    const std::string before = page.root().dump();
    const QPointF probe(300, 200);
    const QPointF under = page.vp()->widgetToImage(probe);
    const Spot a = spot(page.vp(), QPointF(20, 20));  // on the rectangle: the hand does not move it
    drag(page.vp(), {QPointF(a.widget), QPointF(a.widget) + QPointF(20, 10), QPointF(a.widget) + QPointF(40, 20)});
    const QPointF after = page.vp()->widgetToImage(probe);
    EXPECT_NEAR(after.x() - under.x(), -40.0 / page.vp()->zoom(), 0.51 / page.vp()->zoom());
    EXPECT_NEAR(after.y() - under.y(), -20.0 / page.vp()->zoom(), 0.51 / page.vp()->zoom());
    EXPECT_EQ(page.root().dump(), before);
    EXPECT_EQ(page.undo()->count(), 0);
}

TEST(EditingPreview, TheSplitWipeShowsAOnTheLeftAndBOnTheRightOfItsDivider) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));  // B: black (no shapes); A: the grey checkerboard
    ASSERT_NE(page.view, nullptr);
    page.key(Qt::Key_W);
    ASSERT_EQ(page.vp()->compare(), Viewport::Compare::Wipe);
    auto shownAt = [&](double imageX) {
        page.vp()->repaint();
        const QImage shot = page.vp()->grabFramebuffer();
        const QPointF w = page.vp()->imageToWidget(Viewport::A).map(QPointF(imageX, 60.5)) * page.vp()->devicePixelRatioF();
        return qGray(shot.pixel(w.toPoint()));
    };
    EXPECT_GT(shownAt(kW * 0.3), 40) << "A (grey) left of the divider";
    EXPECT_LT(shownAt(kW * 0.7), 10) << "B (black) right of it";
    // Dragging the divider to a fifth of the width shows B from there.
    const QTransform t = page.vp()->imageToWidget(Viewport::A);
    const QPoint divider = t.map(QPointF(kW * 0.5, 60)).toPoint(), to = t.map(QPointF(kW * 0.2, 60)).toPoint();
    drag(page.vp(), {QPointF(divider), QPointF(divider) - QPointF(10, 0), QPointF(to)});
    EXPECT_NEAR(page.vp()->wipe(), 0.2, 0.02);
    EXPECT_LT(shownAt(kW * 0.3), 10) << "B now";
    EXPECT_GT(shownAt(kW * 0.1), 40) << "A still left of it";
    EXPECT_EQ(page.undo()->count(), 0) << "the divider is a view control, not an edit";
}

TEST(EditingTools, EscapeMidGestureLeavesTheDocumentByteIdentical) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false, {{"rects", {{10, 10, 40, 40}}}}));
    ASSERT_NE(page.view, nullptr);
    const std::string before = page.root().dump();
    for (int key : {Qt::Key_B, Qt::Key_R, Qt::Key_Q, Qt::Key_V}) {
        page.key(key);
        const Spot a = spot(page.vp(), QPointF(25, 25)), b = spot(page.vp(), QPointF(120, 80));
        QTest::mousePress(page.vp(), Qt::LeftButton, {}, a.widget);
        QMouseEvent move(QEvent::MouseMove, b.widget, page.vp()->mapToGlobal(b.widget), Qt::NoButton, Qt::LeftButton, {});
        QApplication::sendEvent(page.vp(), &move);
        EXPECT_TRUE(page.view->tools()->gestureInProgress());
        page.key(Qt::Key_Escape);
        EXPECT_FALSE(page.view->tools()->gestureInProgress());
        QTest::mouseRelease(page.vp(), Qt::LeftButton, {}, b.widget);
        EXPECT_EQ(page.root().dump(), before) << "tool key " << char(key);
        EXPECT_EQ(page.undo()->count(), 0);
    }
    // The pen too.
    page.key(Qt::Key_P);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(20, 20)).widget);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(60, 20)).widget);
    page.key(Qt::Key_Escape);
    page.key(Qt::Key_Return);
    EXPECT_EQ(page.root().dump(), before);
}

TEST(EditingTools, SelectMovesNudgesInsertsAndDeletes) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false,
                                 {{"rects", {{20, 20, 60, 50}}},
                                  {"paths", {{{"points", {{100, 30}, {160, 30}}}}}}}));
    ASSERT_NE(page.view, nullptr);
    page.zoom(2.0);
    page.key(Qt::Key_V);
    EditSession* session = page.view->session();
    // Click inside the rectangle selects it; a drag moves it by the dragged image offset.
    const Spot a = spot(page.vp(), QPointF(30, 30)), b = spot(page.vp(), QPointF(42, 35));
    drag(page.vp(), {QPointF(a.widget), QPointF(a.widget) + QPointF(5, 2), QPointF(b.widget)});
    ASSERT_EQ(session->selection().size(), 1);
    EXPECT_EQ(session->selection()[0], (ItemRef{"rect", 0}));
    EXPECT_EQ(page.undo()->count(), 1);
    const json r = page.root()["rects"][0];
    const QPointF d = b.image - a.image;
    EXPECT_NEAR(r[0].get<double>(), 20 + d.x(), 1e-3);
    EXPECT_NEAR(r[1].get<double>(), 20 + d.y(), 1e-3);
    EXPECT_NEAR(r[3].get<double>(), 50 + d.y(), 1e-3);
    // Arrows nudge by 1 px, Shift by 10.
    page.key(Qt::Key_Right);
    page.key(Qt::Key_Down, Qt::ShiftModifier);
    EXPECT_NEAR(page.root()["rects"][0][0].get<double>(), 21 + d.x(), 1e-3);
    EXPECT_NEAR(page.root()["rects"][0][1].get<double>(), 30 + d.y(), 1e-3);
    // Dragging a corner handle moves that corner only.
    const json moved = page.root()["rects"][0];
    const Spot corner = spot(page.vp(), QPointF(moved[2].get<double>(), moved[3].get<double>()));
    const Spot to = spot(page.vp(), QPointF(moved[2].get<double>() + 15, moved[3].get<double>() + 6));
    drag(page.vp(), {QPointF(corner.widget), QPointF(corner.widget) + QPointF(4, 4), QPointF(to.widget)});
    EXPECT_NEAR(page.root()["rects"][0][0].get<double>(), moved[0].get<double>(), 1e-3);
    EXPECT_NEAR(page.root()["rects"][0][2].get<double>(), to.image.x(), 0.51);
    EXPECT_NEAR(page.root()["rects"][0][3].get<double>(), to.image.y(), 0.51);
    // Double-clicking a path inserts a point there.
    const Spot on = spot(page.vp(), QPointF(130, 30));
    QTest::mouseDClick(page.vp(), Qt::LeftButton, {}, on.widget);
    const std::vector<QPointF> pts = pointsFromJson(page.root()["paths"][0]["points"]);
    ASSERT_EQ(pts.size(), 3u);
    EXPECT_NEAR(pts[1].x(), on.image.x(), 1e-3);
    // Ctrl+A selects all, Delete removes them, Ctrl+D selects none.
    page.key(Qt::Key_A, Qt::ControlModifier);
    EXPECT_EQ(session->selection().size(), 2);
    page.shot("select");
    const int steps = page.undo()->count();
    page.key(Qt::Key_Delete);
    EXPECT_EQ(page.root()["rects"].size(), 0u);
    EXPECT_EQ(page.root()["paths"].size(), 0u);
    EXPECT_EQ(page.undo()->count(), steps + 1) << "deleting a selection is one step";
    page.undo()->undo();
    EXPECT_EQ(page.root()["rects"].size(), 1u);
    page.key(Qt::Key_A, Qt::ControlModifier);
    page.key(Qt::Key_D, Qt::ControlModifier);
    EXPECT_TRUE(session->selection().isEmpty());
    // A rubber band selects what lies wholly inside it.
    const Spot r0 = spot(page.vp(), QPointF(2, 2)), r1 = spot(page.vp(), QPointF(99, 118));
    drag(page.vp(), {QPointF(r0.widget), QPointF(r0.widget) + QPointF(10, 10), QPointF(r1.widget)});
    ASSERT_EQ(session->selection().size(), 1);
    EXPECT_EQ(session->selection()[0].kind, "rect");
}

TEST(EditingTools, LassoFreehandMakesAPolygon) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir));
    ASSERT_NE(page.view, nullptr);
    page.key(Qt::Key_Q);
    std::vector<QPointF> ring;
    for (int i = 0; i < 24; ++i) {
        const double a = i * 2 * M_PI / 24;
        ring.push_back(QPointF(spot(page.vp(), QPointF(100 + 30 * std::cos(a), 60 + 25 * std::sin(a))).widget));
    }
    page.shot("lasso");
    drag(page.vp(), ring);
    ASSERT_EQ(page.undo()->count(), 1);
    const json key = page.root()["lassos"][0]["keys"][0];
    EXPECT_EQ(key["t"], 0);
    EXPECT_GE(pointsFromJson(key["points"]).size(), 20u);
    settlePreview(page.view);
    FramePtr b = page.vp()->image(Viewport::B);
    ASSERT_TRUE(b);
    EXPECT_FLOAT_EQ(b->at<float>(100, 60, 0), 1.0f) << "the lasso's inside is filled in the preview";
    EXPECT_FLOAT_EQ(b->at<float>(100, 5, 0), 0.0f);
}

TEST(EditingTools, ANestedItemGoesIntoTheSelectedParent) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("bg.png"), grey(kW, kH)).ok());
    ASSERT_TRUE(saveDocument(dir.file("groups.json"), "testgroups",
                             {{"input", {{"path", "bg.png"}}},
                              {"groups", {{{"id", "a"}, {"box", {10, 10, 60, 60}}}, {{"id", "b"}, {"box", {100, 10, 180, 60}}}}}})
                    .ok());
    Page page(dir.file("groups.json"));
    ASSERT_NE(page.view, nullptr);
    EditSession* session = page.view->session();
    // With nothing selected and two groups, a mark has no group to go in: nothing changes.
    page.key(Qt::Key_B);
    const std::string before = page.root().dump();
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(20, 30)).widget), QPointF(spot(page.vp(), QPointF(50, 30)).widget)});
    EXPECT_EQ(page.root().dump(), before);
    EXPECT_TRUE(page.view->findChild<QLabel*>("toolHint")->text().contains("belongs to first"));
    // Select group b (select tool), then brush: the mark lands in b.
    page.key(Qt::Key_V);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(140, 30)).widget);
    ASSERT_EQ(session->selection().size(), 1);
    page.key(Qt::Key_B);
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(110, 40)).widget), QPointF(spot(page.vp(), QPointF(170, 40)).widget)});
    ASSERT_TRUE(page.root()["groups"][1].contains("marks"));
    EXPECT_EQ(page.root()["groups"][1]["marks"].size(), 1u);
    EXPECT_FALSE(page.root()["groups"][0].contains("marks"));
    ASSERT_EQ(session->selection().size(), 1);
    EXPECT_EQ(session->selection()[0], (ItemRef{"mark", 0, 1}));
    EXPECT_EQ(session->name(session->selection()[0]), "b › Mark 1");
    // A second mark goes into the same group (the selected mark's parent).
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(110, 50)).widget), QPointF(spot(page.vp(), QPointF(170, 50)).widget)});
    EXPECT_EQ(page.root()["groups"][1]["marks"].size(), 2u);
    EXPECT_NE(page.view->outliner()->rowOf({"mark", 1, 1}), nullptr);
    // Rectangles stored as whole-pixel [x, y, w, h] round the dragged corners.
    const ItemKind k = rectKind("r", "R", "/r", "", true, true, true);
    Gesture g;
    g.tool = ToolId::Rectangle;
    g.points = {QPointF(10.4, 20.6), QPointF(30.2, 25.1)};
    EXPECT_EQ(k.create(g, 0), json({10, 21, 20, 4}));
    EXPECT_EQ(k.geometry(json({10, 21, 20, 4}), 0).points[1], QPointF(30, 25));
}

TEST(EditingKeyframes, KeysAtTwoFramesInterpolateInTheOverlayAndMoveByDrag) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, true));
    ASSERT_NE(page.view, nullptr);
    ASSERT_EQ(page.view->timeline()->frameCount(), 30);
    EditSession* session = page.view->session();
    // A lasso at frame 0 (click by click with Alt), selected.
    page.key(Qt::Key_Q);
    std::vector<QPointF> corners;
    for (const QPointF& c : {QPointF(40, 40), QPointF(80, 40), QPointF(80, 80), QPointF(40, 80)}) {
        const Spot s = spot(page.vp(), c);
        QTest::mouseClick(page.vp(), Qt::LeftButton, Qt::AltModifier, s.widget);
        corners.push_back(s.image);
    }
    page.key(Qt::Key_Return);
    ASSERT_EQ(page.root()["lassos"].size(), 1u);
    page.key(Qt::Key_V);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(60, 60)).widget);
    ASSERT_EQ(session->selection().size(), 1);
    page.key(Qt::Key_K);  // a key at frame 0 (there is one already: it is set again)
    // At frame 20, drag it 40 px right and set a key.
    page.view->timeline()->setFrame(20);
    const Spot a = spot(page.vp(), QPointF(60, 60)), b = spot(page.vp(), QPointF(100, 60));
    drag(page.vp(), {QPointF(a.widget), QPointF(a.widget) + QPointF(6, 0), QPointF(b.widget)});
    page.key(Qt::Key_K);
    const json keys = page.root()["lassos"][0]["keys"];
    ASSERT_EQ(keys.size(), 2u);
    EXPECT_EQ(keys[0]["t"], 0);
    EXPECT_EQ(keys[1]["t"], 20);
    const double dx = b.image.x() - a.image.x();
    // At frame 10 the overlay draws the handles halfway.
    page.view->timeline()->setFrame(10);
    page.vp()->repaint();
    QTest::qWait(30);
    page.shot("keyframes");
    const auto& handles = page.view->tools()->drawnHandles();
    ASSERT_EQ(handles.size(), 4u);
    const QTransform t = page.vp()->imageToWidget(Viewport::A);
    for (const auto& h : handles) {
        const QPointF want = t.map(corners[std::size_t(h.point)] + QPointF(dx / 2, 0));
        EXPECT_NEAR(h.at.x(), want.x(), 0.01) << "handle " << h.point;
        EXPECT_NEAR(h.at.y(), want.y(), 0.01) << "handle " << h.point;
    }
    // The lanes show both keys; dragging the second one to frame 15 moves it there.
    KeyframeLanes* lanes = page.view->lanes();
    ASSERT_TRUE(lanes->isVisible());
    const QPointF from = lanes->diamondCentre(1);
    const double x15 = page.view->timeline()->xOfFrame(15, lanes->width());
    drag(lanes, {from, QPointF(from.x() - 10, from.y()), QPointF(x15, from.y())});
    EXPECT_EQ(page.root()["lassos"][0]["keys"][1]["t"], 15);
    EXPECT_EQ(page.view->timeline()->frame(), 15);
    // Clicking the first key jumps there; Delete removes the selected key; undo brings it back.
    QTest::mouseClick(lanes, Qt::LeftButton, {}, lanes->diamondCentre(0).toPoint());
    EXPECT_EQ(page.view->timeline()->frame(), 0);
    QTest::keyClick(lanes, Qt::Key_Delete);
    EXPECT_EQ(page.root()["lassos"][0]["keys"].size(), 1u);
    page.undo()->undo();
    EXPECT_EQ(page.root()["lassos"][0]["keys"].size(), 2u);
    // Interpolation from the key's context menu (a right click on it).
    rightClickAndChoose(lanes, lanes->diamondCentre(0).toPoint(), "Interpolation: step");
    EXPECT_EQ(page.root()["lassos"][0]["keys"][0]["interp"], "step");
}

TEST(EditingOutliner, ListsRenamesHidesReordersAndSharesTheSelection) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false,
                                 {{"rects", {{10, 10, 30, 30}, {50, 10, 70, 30}}},
                                  {"strokes", {{{"id", "first"}, {"points", {{100, 60}, {150, 60}}}, {"width_px", 6}}}}}));
    ASSERT_NE(page.view, nullptr);
    Outliner* o = page.view->outliner();
    ASSERT_NE(o, nullptr);
    QTreeWidgetItem* second = o->rowOf({"rect", 1});
    ASSERT_NE(second, nullptr);
    EXPECT_EQ(second->text(0), "Rectangle 2");
    EXPECT_EQ(o->rowOf({"stroke", 0})->text(0), "first");
    // Clicking a row selects the item in the viewport too; clicking in the viewport selects the row.
    QTest::mouseClick(o->viewport(), Qt::LeftButton, {}, o->visualItemRect(second).center());
    ASSERT_EQ(page.view->session()->selection().size(), 1);
    EXPECT_EQ(page.view->session()->selection()[0], (ItemRef{"rect", 1}));
    page.key(Qt::Key_V);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(20, 20)).widget);
    EXPECT_TRUE(o->rowOf({"rect", 0})->isSelected());
    // Rename in place (double-click the name, type, Enter).
    QTreeWidgetItem* stroke = o->rowOf({"stroke", 0});
    o->scrollToItem(stroke);
    QTest::mouseClick(o->viewport(), Qt::LeftButton, {}, o->visualItemRect(stroke).center());
    QTest::qWait(20);
    QTest::mouseDClick(o->viewport(), Qt::LeftButton, {}, o->visualItemRect(stroke).center());
    QTest::qWait(20);
    QLineEdit* editor = o->findChild<QLineEdit*>();
    ASSERT_NE(editor, nullptr) << "current " << (o->currentItem() ? o->currentItem()->text(0).toStdString() : "none")
                               << " rect " << o->visualItemRect(stroke).y() << " h " << o->viewport()->height();
    editor->selectAll();
    QTest::keyClicks(editor, "sparkle");
    QTest::keyClick(editor, Qt::Key_Return);
    QTest::qWait(10);
    EXPECT_EQ(page.root()["strokes"][0]["id"], "sparkle");
    // Hiding the first rectangle takes it out of the preview (and of the viewport's hit tests).
    settlePreview(page.view);
    ASSERT_FLOAT_EQ(page.vp()->image(Viewport::B)->at<float>(20, 20, 0), 1.0f);
    QTreeWidgetItem* first = o->rowOf({"rect", 0});
    const QRect eye = o->visualItemRect(first);
    const int x = o->header()->sectionPosition(Outliner::VisibleColumn) + 6;
    QTest::mouseClick(o->viewport(), Qt::LeftButton, {}, QPoint(x, eye.center().y()));
    if (o->rowOf({"rect", 0})->checkState(Outliner::VisibleColumn) == Qt::Checked)  // the indicator's place varies by style
        o->rowOf({"rect", 0})->setCheckState(Outliner::VisibleColumn, Qt::Unchecked);
    EXPECT_TRUE(page.view->session()->isHidden({"rect", 0}));
    QTest::qWait(20);
    settlePreview(page.view);
    EXPECT_FLOAT_EQ(page.vp()->image(Viewport::B)->at<float>(20, 20, 0), 0.0f) << "a hidden item is not rendered";
    EXPECT_FLOAT_EQ(page.vp()->image(Viewport::B)->at<float>(60, 20, 0), 1.0f);
    EXPECT_EQ(page.root()["rects"].size(), 2u) << "hiding does not edit the document";
    // Reorder and duplicate from the row's context menu: one undo step each, the view state follows.
    const int steps = page.undo()->count();
    rightClickAndChoose(o->viewport(), o->visualItemRect(o->rowOf({"rect", 0})).center(), "Move down");
    EXPECT_EQ(page.root()["rects"][1], json({10, 10, 30, 30}));
    EXPECT_TRUE(page.view->session()->isHidden({"rect", 1})) << "the hidden rectangle stays hidden where it went";
    rightClickAndChoose(o->viewport(), o->visualItemRect(o->rowOf({"stroke", 0})).center(), "Duplicate");
    EXPECT_EQ(page.root()["strokes"][1]["id"], "sparkle-2");
    EXPECT_EQ(page.undo()->count(), steps + 2);
    page.shot("outliner");
}

TEST(EditingPreview, AStaleRenderIsCancelledAndTheNewestEditIsShown) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false, {{"rects", {{10, 10, 30, 30}}}}));
    ASSERT_NE(page.view, nullptr);
    g_renderDelayMs = 400;
    page.key(Qt::Key_V);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(20, 20)).widget);
    const int cancelled = page.view->cancelledPreviews();
    for (int i = 0; i < 5; ++i) {
        page.key(Qt::Key_Right, Qt::ShiftModifier);  // 10 px each
        QTest::qWait(100);                            // the render of the last edit has started
    }
    EXPECT_GE(page.view->cancelledPreviews() - cancelled, 2) << "each newer edit cancels the stale render";
    EXPECT_TRUE(page.vp()->label(Viewport::B).contains("rendering")) << page.vp()->label(Viewport::B).toStdString();
    settlePreview(page.view);
    g_renderDelayMs = 0;
    FramePtr b = page.vp()->image(Viewport::B);
    ASSERT_TRUE(b);
    EXPECT_FLOAT_EQ(b->at<float>(65, 20, 0), 1.0f) << "the newest edit's rectangle (60..80)";
    EXPECT_FLOAT_EQ(b->at<float>(20, 20, 0), 0.0f);
    // The preview of the saved project equals the engine's render of the saved file.
    ASSERT_TRUE(page.studio.window->save(page.view));
    auto doc = loadDocument(dir.file("shapes.json"));
    ASSERT_TRUE(doc.ok());
    SilentProgress p;
    ASSERT_TRUE(findMode("testshapes")->render(RenderJob{*doc, dir.file("cli.exr"), {}}, p).ok());
    auto cli = readImage(dir.file("cli.exr"));
    ASSERT_TRUE(cli.ok());
    EXPECT_TRUE(test::imagesNear(cli->view(), b->view(), 0.0f));
}

TEST(EditingPreview, AClipPageRendersTheFrameOfTheTimeline) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    for (int f = 0; f < 12; ++f) {
        Image img(48, 32, 3, PixelType::U8);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 48; ++x)
                for (int c = 0; c < 3; ++c) img.at<std::uint8_t>(x, y, c) = std::uint8_t((x * 5 + f * 20 + c * 30) % 256);
        char name[32];
        std::snprintf(name, sizeof name, "seq.%04d.png", f);
        ASSERT_TRUE(writeImage(dir.file(name), img).ok());
    }
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix", {{"input", {{"path", "seq.####.png"}}}, {"window", 3}, {"step", 1}}).ok());
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("mix.json")));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    settlePreview(v);
    v->timeline()->setFrame(6);
    settlePreview(v);
    EXPECT_TRUE(v->viewport()->label(Viewport::B).contains("frame 6")) << v->viewport()->label(Viewport::B).toStdString();
    // The command line's one-frame chunk of the same output frame.
    auto doc = loadDocument(dir.file("mix.json"));
    ASSERT_TRUE(doc.ok());
    RenderOptions o;
    o.frames = FrameRange{6, 6};
    SilentProgress p;
    ASSERT_TRUE(findMode("mix")->render(RenderJob{*doc, dir.file("cli.%04d.exr"), o}, p).ok());
    auto cli = readImage(dir.file("cli.0006.exr"));
    ASSERT_TRUE(cli.ok());
    FramePtr b = v->viewport()->image(Viewport::B);
    ASSERT_TRUE(b);
    EXPECT_TRUE(test::imagesNear(toLinearFloat(cli->view(), ColorSpace::linear()).view(), b->view(), 0.0f));
}

/// A photo of a bright square on a dark ground, or a clip of it moving right 2 px a frame.
Image squareFrame(int f) {
    Image img(96, 64, 3, PixelType::U8);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x) {
            const bool in = x >= 30 + 2 * f && x < 54 + 2 * f && y >= 20 && y < 44;
            for (int c = 0; c < 3; ++c) img.at<std::uint8_t>(x, y, c) = in ? std::uint8_t(220 - c * 40) : std::uint8_t(30 + (x + y) % 7);
        }
    return img;
}

/// `frames` frames of squareFrame(frame % period) as "clip.####.png".
void writeSquareClip(const test::ScratchDir& dir, int frames, int period = 1000) {
    for (int f = 0; f < frames; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "clip.%04d.png", f);
        ASSERT_TRUE(writeImage(dir.file(name), squareFrame(f % period)).ok());
    }
}

/// Saving the page's project and rendering the file as the command line does gives B exactly.
void expectPreviewEqualsRenderOfTheSavedFile(Page& page, const std::string& path, bool atFrame) {
    ASSERT_TRUE(page.studio.window->save(page.view, QString::fromStdString(path)));
    settlePreview(page.view);
    auto doc = loadDocument(path);
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    RenderOptions o;
    const std::string out = path + (atFrame ? ".%04d.exr" : ".exr");
    if (atFrame) o.frames = FrameRange{page.view->timeline()->frame(), page.view->timeline()->frame()};
    SilentProgress p;
    Status s = findMode(doc->mode)->render(RenderJob{*doc, out, o}, p);
    ASSERT_TRUE(s.ok()) << s.error().message;
    char name[64];
    std::snprintf(name, sizeof name, ".%04d.exr", page.view->timeline()->frame());
    auto cli = readImage(atFrame ? path + name : out);
    ASSERT_TRUE(cli.ok());
    FramePtr b = page.vp()->image(Viewport::B);
    ASSERT_TRUE(b) << page.vp()->label(Viewport::B).toStdString();
    EXPECT_TRUE(test::imagesNear(toLinearFloat(cli->view(), ColorSpace::linear()).view(), b->view(), 0.0f));
}

TEST(EditingModes, TheMotionBlurPagesToolsDrawWhatItsEngineReads) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("square.png"), squareFrame(0)).ok());
    Page page(dir.file("square.png"));  // a photo opens as a new motion blur project
    ASSERT_NE(page.view, nullptr);
    ASSERT_EQ(page.view->project()->mode(), "motionblur");
    page.key(Qt::Key_R);
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(22, 12)).widget), QPointF(spot(page.vp(), QPointF(40, 30)).widget),
                     QPointF(spot(page.vp(), QPointF(62, 52)).widget)});
    page.key(Qt::Key_B);
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(36, 32)).widget), QPointF(spot(page.vp(), QPointF(48, 32)).widget)});
    page.key(Qt::Key_E);
    drag(page.vp(), {QPointF(spot(page.vp(), QPointF(24, 14)).widget), QPointF(spot(page.vp(), QPointF(60, 14)).widget)});
    const json root = page.root();
    ASSERT_TRUE(root["rect"].is_array());
    EXPECT_EQ(root["rect"].size(), 4u);
    ASSERT_EQ(root["scribbles"].size(), 2u);
    EXPECT_EQ(root["scribbles"][0]["label"], "layer1");
    EXPECT_EQ(root["scribbles"][1]["label"], "background");
    EXPECT_EQ(page.undo()->count(), 3);
    // Selecting the rectangle (a single value) shows it in the inspector, as four whole-pixel boxes.
    page.key(Qt::Key_V);
    QTest::mouseClick(page.vp(), Qt::LeftButton, {}, spot(page.vp(), QPointF(22, 40)).widget);
    ASSERT_EQ(page.view->session()->selection().size(), 1);
    EXPECT_EQ(page.view->session()->selection()[0].kind, "rect");
    QTest::qWait(20);
    EXPECT_NE(page.view->inspector()->editorFor("/rect"), nullptr);
    page.shot("motionblur-page");
    expectPreviewEqualsRenderOfTheSavedFile(page, dir.file("mb.json"), false);
}

TEST(EditingModes, TheRetimePagesBoxMakesAnObjectAndItsBrushScribblesInIt) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSquareClip(dir, 8);
    Page page(dir.file("clip.####.png"), "retime");
    ProjectView* v = page.view;
    ASSERT_NE(v, nullptr);
    ASSERT_EQ(v->project()->mode(), "retime");
    settlePreview(v);
    auto key = [&](int k) { QTest::keyClick(v->viewport(), Qt::Key(k)); };
    key(Qt::Key_R);
    drag(v->viewport(), {QPointF(spot(v->viewport(), QPointF(26.4, 16.2)).widget), QPointF(spot(v->viewport(), QPointF(40, 30)).widget),
                         QPointF(spot(v->viewport(), QPointF(58.6, 48.3)).widget)});
    key(Qt::Key_B);
    drag(v->viewport(), {QPointF(spot(v->viewport(), QPointF(36, 32)).widget), QPointF(spot(v->viewport(), QPointF(48, 32)).widget)});
    const json o = v->project()->root()["objects"][0];
    EXPECT_EQ(o["id"], "obj1");
    EXPECT_EQ(o["start_frame"], 0);
    ASSERT_EQ(o["rect"].size(), 4u);
    EXPECT_TRUE(o["rect"][0].is_number_integer()) << "the object's box is stored in whole pixels";
    ASSERT_EQ(o["scribbles"].size(), 1u) << "the brush scribbles in the selected object";
    EXPECT_EQ(o["scribbles"][0]["erase"], false);
    // A second box is a second object, with an id of its own.
    key(Qt::Key_R);
    drag(v->viewport(), {QPointF(spot(v->viewport(), QPointF(2, 2)).widget), QPointF(spot(v->viewport(), QPointF(12, 12)).widget)});
    EXPECT_EQ(v->project()->root()["objects"][1]["id"], "obj2");
    v->project()->undoStack()->undo();
    expectPreviewEqualsRenderOfTheSavedFile(page, dir.file("retime.json"), true);
}

TEST(EditingPreview, PlaybackPlaysBAndCountsTheFramesItDrops) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSquareClip(dir, 24, 12);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix", {{"input", {{"path", "clip.####.png"}}}, {"window", 2}, {"step", 1}, {"fps", 24}}).ok());
    Page page(dir.file("mix.json"));
    ASSERT_NE(page.view, nullptr);
    EXPECT_DOUBLE_EQ(page.view->timeline()->fps(), 24.0) << "the project's stated rate";
    EXPECT_FALSE(page.view->findChild<QLabel*>("timecode")->text().contains("assumed"));
    page.key(Qt::Key_Space);
    QTest::qWait(600);
    page.key(Qt::Key_Space);
    settlePreview(page.view);
    EXPECT_GT(page.view->shownPreviews(), 2) << "B follows playback";
    const int f = page.view->timeline()->frame();
    EXPECT_TRUE(page.vp()->label(Viewport::B).contains(QString("frame %1").arg(f))) << page.vp()->label(Viewport::B).toStdString();
}

TEST(EditingPreview, BSlowerThanPlaybackDropsFramesAndSaysSo) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSquareClip(dir, 30);
    ASSERT_TRUE(saveDocument(dir.file("slow.json"), "testclip", {{"input", {{"path", "clip.####.png"}}}, {"fps", 24}}).ok());
    Page page(dir.file("slow.json"));
    ASSERT_NE(page.view, nullptr);
    ASSERT_TRUE(page.view->timeline()->isVisible());
    g_renderDelayMs = 150;  // six times a 24 fps frame
    page.key(Qt::Key_Space);
    QTest::qWait(900);
    const QString playing = page.vp()->label(Viewport::B);
    const int dropped = page.view->droppedPreviewFrames();
    page.key(Qt::Key_Space);
    settlePreview(page.view);
    g_renderDelayMs = 0;
    EXPECT_GT(dropped, 3) << "B renders about one frame in six of the clip's";
    EXPECT_TRUE(playing.contains("frames dropped") || playing.contains("rendering")) << playing.toStdString();
    // Stopped, B shows the frame the timeline stopped on: the test engine paints frame f as f / 100.
    const int f = page.view->timeline()->frame();
    FramePtr b = page.vp()->image(Viewport::B);
    ASSERT_TRUE(b);
    EXPECT_NEAR(b->at<float>(5, 5, 0), f / 100.0f, 1e-6f) << "frame " << f;
}

TEST(EditingInspector, ListsEveryFieldWithItsDefaultAndTheSelectedItemsFields) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    // A motion blur project with an empty object list and nothing else set.
    ASSERT_TRUE(writeImage(dir.file("photo.png"), grey(kW, kH)).ok());
    ASSERT_TRUE(saveDocument(dir.file("mb.json"), "motionblur", {{"photo", {{"path", "photo.png"}}}, {"objects", json::array()}}).ok());
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("mb.json")));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    settle(*s.window);
    auto* inspector = v->inspector();
    // Fields absent from the file are listed with their defaults.
    auto* grow = qobject_cast<QSpinBox*>(inspector->editorFor("/edge_grow_px"));
    ASSERT_NE(grow, nullptr);
    EXPECT_EQ(grow->value(), 1);
    EXPECT_EQ(grow->maximum(), 8) << "the field's range";
    EXPECT_TRUE(grow->toolTip().contains("anti-aliased")) << grow->toolTip().toStdString();
    // An empty list of objects is not offered as a list of numbers.
    EXPECT_EQ(qobject_cast<QLineEdit*>(inspector->editorFor("/objects")), nullptr);
    EXPECT_NE(inspector->editorFor("/segmentation/iterations"), nullptr) << "nested objects list their fields";
    // An edit is one undo step and writes the value.
    grow->setFocus();
    QTest::keyClick(grow, Qt::Key_Up);
    QTest::keyClick(grow, Qt::Key_Up);
    EXPECT_EQ(v->project()->value("/edge_grow_px"), 3);
    EXPECT_EQ(v->project()->undoStack()->count(), 1);
    v->project()->undoStack()->undo();
    EXPECT_TRUE(v->project()->value("/edge_grow_px").is_null()) << "undo leaves the field absent again";
    settle(*s.window);
}

TEST(EditingInspector, ShutterWeightsArePaintedOnABarGraphInOneStep) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSquareClip(dir, 12);
    const json weights = {1, 1, 1, 1, 1, 1, 1, 1};
    ASSERT_TRUE(saveDocument(dir.file("sh.json"), "shutter",
                             {{"input", {{"path", "clip.####.png"}}}, {"window", 8}, {"shutters", {{{"name", "fast"}, {"weights", weights}}}}})
                    .ok());
    Page page(dir.file("sh.json"));
    ASSERT_NE(page.view, nullptr);
    Outliner* o = page.view->outliner();
    ASSERT_NE(o, nullptr);
    QTreeWidgetItem* row = o->rowOf({"shutter", 0});
    ASSERT_NE(row, nullptr);
    EXPECT_EQ(row->text(0), "fast");
    QTest::mouseClick(o->viewport(), Qt::LeftButton, {}, o->visualItemRect(row).center());
    QTest::qWait(20);
    auto* bars = qobject_cast<BarGraphEditor*>(page.view->inspector()->editorFor("/shutters/0/weights"));
    ASSERT_NE(bars, nullptr);
    bars->show();
    // Paint from bar 2 at height 0 to bar 5 at height 0 (closing the shutter there), in one drag.
    const QPointF from = bars->barPoint(2, 0.0), to = bars->barPoint(5, 0.0);
    drag(bars, {from, (from + to) / 2, to});
    const json w = page.root()["shutters"][0]["weights"];
    ASSERT_EQ(w.size(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(w[std::size_t(i)].get<double>(), i >= 2 && i <= 5 ? 0.0 : 1.0, 0.02) << "bar " << i;
    EXPECT_EQ(page.undo()->count(), 1);
    page.undo()->undo();
    EXPECT_EQ(page.root()["shutters"][0]["weights"], weights);
    QTest::qWait(20);
    // The page's preset library, made for the window: a 180° shutter opens the first half.
    bars = qobject_cast<BarGraphEditor*>(page.view->inspector()->editorFor("/shutters/0/weights"));
    ASSERT_NE(bars, nullptr);
    rightClickAndChoose(bars, bars->rect().center(), "180° cinema shutter");
    EXPECT_EQ(page.root()["shutters"][0]["weights"], json({1, 1, 1, 1, 0, 0, 0, 0}));
    EXPECT_EQ(page.undo()->count(), 1) << "a preset is one step (the undone drag is dropped)";
}

TEST(EditingInspector, AColourIsAHueWithItsHdrIntensityBeside) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false, {{"light_color", {4.0, 2.0, 1.0}}}));
    ASSERT_NE(page.view, nullptr);
    QWidget* row = page.view->inspector()->editorFor("/light_color");
    ASSERT_NE(row, nullptr);
    auto* intensity = row->findChild<QDoubleSpinBox*>("intensity");
    auto* swatch = row->findChild<QPushButton*>("colourSwatch");
    ASSERT_NE(intensity, nullptr);
    ASSERT_NE(swatch, nullptr);
    EXPECT_DOUBLE_EQ(intensity->value(), 4.0) << "the largest linear component";
    // Typing an intensity of 8 scales the colour, keeping its hue: one step.
    intensity->setFocus();
    intensity->selectAll();
    QTest::keyClicks(intensity, "8");
    QTest::keyClick(intensity, Qt::Key_Return);
    EXPECT_EQ(page.root()["light_color"], json({8.0, 4.0, 2.0}));
    EXPECT_EQ(page.undo()->count(), 1);
    // Picking a hue (the colour dialog, answered as a user would) keeps the intensity.
    QTimer::singleShot(100, [] {
        if (auto* d = qobject_cast<QColorDialog*>(QApplication::activeModalWidget())) {
            d->setCurrentColor(QColor(0, 0, 255));
            d->accept();
        }
    });
    QTest::mouseClick(swatch, Qt::LeftButton);
    QTest::qWait(20);
    const json blue = page.root()["light_color"];
    ASSERT_EQ(blue.size(), 3u);
    EXPECT_NEAR(blue[0].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(blue[1].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(blue[2].get<double>(), 8.0, 1e-4);
    EXPECT_EQ(page.undo()->count(), 2);
}

TEST(EditingInspector, ChoicesAreComboBoxesAndBoundedNumbersSliders) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("photo.png"), grey(kW, kH)).ok());
    ASSERT_TRUE(saveDocument(dir.file("mb.json"), "motionblur", {{"photo", {{"path", "photo.png"}}}}).ok());
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("mb.json")));
    ASSERT_NE(v, nullptr);
    settle(*s.window);
    // The camera is a choice: a combo box of its names; the keyboard picks the next one.
    auto* camera = qobject_cast<QComboBox*>(v->inspector()->editorFor("/camera"));
    ASSERT_NE(camera, nullptr);
    EXPECT_EQ(camera->count(), 2);
    EXPECT_EQ(camera->currentText(), "static");
    camera->setFocus();
    QTest::keyClick(camera, Qt::Key_Down);
    EXPECT_EQ(v->project()->value("/camera"), "panning");
    // The kernel margin (0 … 8) is a slider beside its box; a page step of the slider is one step.
    QWidget* grow = v->inspector()->editorFor("/psf/grow_px");
    ASSERT_NE(grow, nullptr);
    auto* slider = grow->findChild<QSlider*>("slider");
    ASSERT_NE(slider, nullptr);
    slider->setFocus();
    QTest::keyClick(slider, Qt::Key_PageUp);  // a tenth of the range: 0.8 px
    ASSERT_TRUE(v->project()->value("/psf/grow_px").is_number());
    EXPECT_NEAR(v->project()->value("/psf/grow_px").get<double>(), 2.0 + 0.8, 1e-6);
    EXPECT_EQ(v->project()->undoStack()->count(), 2);
    // The panel fits its column: no field runs past its right edge.
    auto* inspector = v->inspector();
    ASSERT_NE(inspector->parentWidget(), nullptr);
    EXPECT_LE(inspector->width(), inspector->parentWidget()->width());
    for (const char* pointer : {"/camera", "/psf/grow_px", "/photo/path", "/edge_grow_px"}) {
        QWidget* e = inspector->editorFor(pointer);
        ASSERT_NE(e, nullptr) << pointer;
        EXPECT_LE(e->mapTo(inspector, QPoint(e->width(), 0)).x(), inspector->width()) << pointer;
    }
    settle(*s.window);
}

TEST(EditingInspector, AnInvalidValueLosesItsRedBorderOnUndo) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    Page page(writeShapesProject(dir, false, {{"weights", {1, 2, 4}}, {"gain", 0.5}}));
    ASSERT_NE(page.view, nullptr);
    auto* weights = qobject_cast<QLineEdit*>(page.view->inspector()->editorFor("/weights"));
    ASSERT_NE(weights, nullptr);
    weights->setFocus();
    weights->selectAll();
    QTest::keyClicks(weights, "1, 2, 3, 5, 8");
    QTest::keyClick(weights, Qt::Key_Return);
    EXPECT_EQ(page.root()["weights"], json({1.0, 2.0, 3.0, 5.0, 8.0}));
    QTest::qWait(10);
    weights = qobject_cast<QLineEdit*>(page.view->inspector()->editorFor("/weights"));
    weights->setFocus();
    weights->selectAll();
    QTest::keyClicks(weights, "1, x");
    QTest::keyClick(weights, Qt::Key_Return);
    EXPECT_TRUE(weights->styleSheet().contains("border")) << "an invalid value is marked";
    page.undo()->undo();
    QTest::qWait(10);
    weights = qobject_cast<QLineEdit*>(page.view->inspector()->editorFor("/weights"));
    ASSERT_NE(weights, nullptr);
    EXPECT_EQ(weights->text(), "1, 2, 4");
    EXPECT_TRUE(weights->styleSheet().isEmpty()) << "undo shows the document's value, unmarked";
}

}  // namespace tl
