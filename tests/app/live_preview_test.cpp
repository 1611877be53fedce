// The live preview with the real engines, driven as a person uses the studio: a light painting
// repainted incrementally under the brush, a motion blur shown first as a half-size proxy and
// then at full size — and, once settled, B equals `timelight render` of the saved project.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QMouseEvent>
#include <QTest>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "app/editing/edit_session.h"
#include "app/editing/inspector.h"
#include "app/editing/viewport_tools.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "lightpaint/coverage.h"
#include "lightpaint/sample_capture.h"
#include "motionblur/render.h"
#include "painting_support.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using nlohmann::json;

namespace {

Image renderOfSaved(const std::string& project, const std::string& out) { return test::renderedImage(project, out); }

/// The largest difference relative to the larger image's peak (RGB only).
double relativeDifference(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e9;
    double peak = 1e-6, worst = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double u = sampleAsFloat(a.view(), x, y, c), v = sampleAsFloat(b.view(), x, y, c);
                peak = std::max({peak, std::abs(u), std::abs(v)});
                worst = std::max(worst, std::abs(u - v));
            }
    return worst / peak;
}

/// The window's action with a standard shortcut (Edit › Undo's text names the command).
QAction* shortcutAction(const test::Studio& studio, QKeySequence::StandardKey key) {
    for (QAction* a : studio.window->findChildren<QAction*>())
        if (!a->shortcut().isEmpty() && a->shortcut() == QKeySequence(key)) return a;
    return nullptr;
}

/// Text typed into a number box and confirmed, as a user does.
void typeInto(QDoubleSpinBox* box, const QString& text) {
    box->selectAll();
    QTest::keyClicks(box, text);
    QTest::keyClick(box, Qt::Key_Return);
}

/// The mouse moved to an image point with the left button held (a drag in progress).
void moveHeld(Viewport* vp, QPointF image) {
    const QPoint w = test::spot(vp, image).widget;
    QMouseEvent move(QEvent::MouseMove, QPointF(w), vp->mapToGlobal(QPointF(w)), Qt::NoButton, Qt::LeftButton, {});
    QApplication::sendEvent(vp, &move);
}

void brushStroke(Viewport* vp, QPointF from, QPointF to) {
    std::vector<QPointF> path;
    for (int i = 0; i <= 12; ++i) path.push_back(QPointF(test::spot(vp, from + (to - from) * (i / 12.0)).widget));
    test::drag(vp, path);
}

}  // namespace

/// The sum of B's green channel over an image rectangle.
double lightIn(const FramePtr& b, QRect r) {
    double sum = 0;
    for (int y = r.top(); y <= r.bottom(); ++y)
        for (int x = r.left(); x <= r.right(); ++x) sum += b->at<float>(x, y, 1);
    return sum;
}

TEST(LivePreview, ALightPaintingIsRepaintedIncrementallyAndEqualsTheRender) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    const std::string project = dir.file("painting.json");
    EXPECT_TRUE(view->lastPreview().startsWith("incremental: rebuilt")) << view->lastPreview().toStdString();

    Viewport* vp = view->viewport();
    const json untouched = view->project()->root();
    FramePtr ambientOnly = vp->image(Viewport::B);
    ASSERT_TRUE(ambientOnly);
    QTest::keyClick(vp, Qt::Key_B);
    // While the brush moves, B shows its light before the release; the document is untouched.
    auto moveTo = [&](QPointF image) { moveHeld(vp, image); };
    QTest::mousePress(vp, Qt::LeftButton, {}, test::spot(vp, {30, 30}).widget);
    for (int i = 1; i <= 4; ++i) moveTo(QPointF(30 + 10 * i, 30 + i));
    test::settlePreview(view);
    EXPECT_EQ(view->project()->root(), untouched);
    EXPECT_EQ(view->lastPreview().toStdString(), "incremental: 1 stroke added, 0 removed");
    FramePtr drawing = vp->image(Viewport::B);
    ASSERT_TRUE(drawing);
    EXPECT_GT(drawing->at<float>(50, 32, 1), 1.3f * ambientOnly->at<float>(50, 32, 1)) << "lit under the brush";
    for (int i = 5; i <= 8; ++i) moveTo(QPointF(30 + 10 * i, 30 + i));
    test::settlePreview(view);
    EXPECT_TRUE(view->lastPreview().startsWith("incremental: 1 stroke changed in place")) << view->lastPreview().toStdString();
    // Esc drops the stroke: B is the painting before it, pixel for pixel.
    QTest::keyClick(vp, Qt::Key_Escape);
    test::settlePreview(view);
    EXPECT_EQ(view->lastPreview().toStdString(), "incremental: restored the painting before the last new stroke");
    EXPECT_TRUE(identical(vp->image(Viewport::B)->view(), ambientOnly->view()));
    QTest::mouseRelease(vp, Qt::LeftButton, {}, test::spot(vp, {110, 38}).widget);
    EXPECT_EQ(view->project()->root(), untouched);

    // Drawn again and released: lit while it was drawn, so the release lights nothing new.
    QTest::mousePress(vp, Qt::LeftButton, {}, test::spot(vp, {30, 30}).widget);
    for (int i = 1; i <= 9; ++i) {
        moveTo(QPointF(30 + 10 * i, 30 + i));
        QTest::qWait(5);
    }
    test::settlePreview(view);
    QTest::mouseRelease(vp, Qt::LeftButton, {}, test::spot(vp, {120, 39}).widget);
    test::settlePreview(view);
    ASSERT_EQ(view->project()->root()["strokes"].size(), 1u);
    EXPECT_EQ(view->lastPreview().toStdString(), "incremental: composed again");
    FramePtr oneStroke = vp->image(Viewport::B);
    ASSERT_TRUE(oneStroke);
    brushStroke(vp, {40, 70}, {130, 60});
    test::settlePreview(view);
    ASSERT_EQ(view->project()->root()["strokes"].size(), 2u);
    // Undo takes the second stroke's light away again: the exact pixels of the first alone.
    ASSERT_NE(shortcutAction(studio, QKeySequence::Undo), nullptr);
    shortcutAction(studio, QKeySequence::Undo)->trigger();
    test::settlePreview(view);
    ASSERT_EQ(view->project()->root()["strokes"].size(), 1u);
    EXPECT_EQ(view->lastPreview().toStdString(), "incremental: restored the painting before the last new stroke");
    EXPECT_TRUE(identical(vp->image(Viewport::B)->view(), oneStroke->view()));
    ASSERT_NE(shortcutAction(studio, QKeySequence::Redo), nullptr);
    shortcutAction(studio, QKeySequence::Redo)->trigger();
    test::settlePreview(view);
    ASSERT_EQ(view->project()->root()["strokes"].size(), 2u);

    FramePtr b = vp->image(Viewport::B);
    ASSERT_TRUE(b);
    ASSERT_TRUE(studio.window->save(view));
    const Image cli = renderOfSaved(project, dir.file("cli.exr"));
    // The render file holds half floats: B rounded the same way.
    const Image half = convert(convert(b->view(), PixelType::Half).view(), PixelType::Float);
    EXPECT_LT(relativeDifference(half, cli), 1e-3) << "the preview of the saved project is its render";
    // The strokes are lit: B is brighter than the ambient image where the brush went.
    EXPECT_GT(b->at<float>(75, 35, 0), 1.3f * b->at<float>(150, 85, 0));
    view->grab().save(QString::fromStdString((test::artifactDir() / "studio-live-lightpaint.png").string()));
}

TEST(LivePreview, AMotionBlurShowsAHalfSizeProxyFirstThenTheFullSize) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    SilentProgress progress;
    auto demos = motionblur::makeMotionBlurDemo(dir.path(), progress);
    ASSERT_TRUE(demos.ok()) << demos.error().message;
    const std::string project = demos->front().project;
    test::Studio studio;
    ProjectView* view = studio.window->openFile(QString::fromStdString(project));
    ASSERT_NE(view, nullptr) << studio.errors.join("; ").toStdString();
    test::settlePreview(view);
    EXPECT_EQ(view->proxyPreviews(), 1);
    EXPECT_EQ(view->lastPreview().toStdString(), "full");

    // An edit: a background scribble drawn with the erasing brush, then watch B.
    Viewport* vp = view->viewport();
    const int proxies = view->proxyPreviews(), shown = view->shownPreviews();
    const std::size_t scribbles = view->project()->root()["scribbles"].size();
    QTest::keyClick(vp, Qt::Key_E);
    brushStroke(vp, {20, 330}, {110, 340});
    ASSERT_EQ(view->project()->root()["scribbles"].size(), scribbles + 1);
    QString proxyLabel;
    QSize proxySize;
    for (int waited = 0; waited < 60000 && view->proxyPreviews() == proxies; waited += 2) QTest::qWait(2);
    ASSERT_EQ(view->proxyPreviews(), proxies + 1);
    proxyLabel = vp->label(Viewport::B);
    if (FramePtr p = vp->image(Viewport::B)) proxySize = QSize(p->width(), p->height());
    EXPECT_TRUE(proxyLabel.contains("proxy at 50 %")) << proxyLabel.toStdString();
    EXPECT_EQ(proxySize, QSize(640, 360)) << "the proxy is shown at the full size, under the same overlay";
    EXPECT_EQ(view->shownPreviews(), shown) << "the full size is not there yet";
    test::settlePreview(view);
    EXPECT_EQ(view->shownPreviews(), shown + 1);
    EXPECT_EQ(view->lastPreview().toStdString(), "full");

    FramePtr b = vp->image(Viewport::B);
    ASSERT_TRUE(b);
    ASSERT_TRUE(studio.window->save(view));
    const Image cli = renderOfSaved(project, dir.file("cli.exr"));
    EXPECT_TRUE(test::imagesNear(b->view(), cli.view(), 0.0f)) << "the preview of the saved project is its render";
}

TEST(LivePreview, TheBrushsOptionsLightTheNextStrokeAndSpeedModeMakesSlowBrighter) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    QTest::keyClick(vp, Qt::Key_B);
    // The options as a user sets them: typed into the tool bar's boxes, the switch clicked.
    auto* intensity = view->findChild<QDoubleSpinBox*>("option-intensity");
    auto* thickness = view->findChild<QDoubleSpinBox*>("option-thickness");
    auto* speed = view->findChild<QCheckBox*>("option-speed");
    ASSERT_TRUE(intensity && thickness && speed);
    typeInto(intensity, "0.05");
    typeInto(thickness, "6");
    QTest::mouseClick(speed, Qt::LeftButton);
    ASSERT_TRUE(speed->isChecked());
    FramePtr ambient = vp->image(Viewport::B);
    ASSERT_TRUE(ambient);
    // One stroke along y = 45: its left half drawn slowly, its right half fast.
    const QPoint start = test::spot(vp, {20, 45}).widget;
    QTest::mousePress(vp, Qt::LeftButton, {}, start);
    auto moveTo = [&](double x) { moveHeld(vp, {x, 45}); };
    // Slow: 100 ms per 5 px (the window repaints meanwhile); fast: the moves at once.
    for (int i = 1; i <= 12; ++i) {
        moveTo(20 + 5 * i);
        QTest::qWait(100);
    }
    for (int i = 13; i <= 24; ++i) moveTo(20 + 5 * i);
    QTest::mouseRelease(vp, Qt::LeftButton, {}, test::spot(vp, {140, 45}).widget);
    test::settlePreview(view);
    const json stroke = view->project()->root()["strokes"][0];
    EXPECT_EQ(stroke.value("speed_sensitive", false), true);
    const json& pts = stroke["points"];
    ASSERT_GE(pts.size(), 20u);
    EXPECT_DOUBLE_EQ(pts[3]["intensity"].get<double>(), 0.05);
    EXPECT_DOUBLE_EQ(pts[3]["thickness"].get<double>(), 6.0);
    double previous = -1;
    for (const json& p : pts) {
        ASSERT_TRUE(p.contains("t"));
        EXPECT_GE(p["t"].get<double>(), previous) << "the pointer's timing, in order";
        previous = p["t"].get<double>();
    }
    // Slow light is brighter: more light cast below the slow half than below the fast half (the
    // same length), beyond the ambient both have, and away from the visible trail (the same).
    FramePtr b = vp->image(Viewport::B);
    ASSERT_TRUE(b);
    const QRect slowPart(30, 55, 35, 20), fastPart(95, 55, 35, 20);
    const double slow = lightIn(b, slowPart) - lightIn(ambient, slowPart);
    const double fast = lightIn(b, fastPart) - lightIn(ambient, fastPart);
    EXPECT_GT(slow, 1.5 * fast) << "slow " << slow << ", fast " << fast;
    std::printf("light below the slow half %.1f, below the fast half %.1f\n", slow, fast);
    view->grab().save(QString::fromStdString((test::artifactDir() / "studio-lightpaint-speed.png").string()));
    // The next stroke takes the options as they are now; the drawn one keeps its own.
    typeInto(intensity, "0.5");
    std::vector<QPointF> path;
    for (int i = 0; i <= 6; ++i) path.push_back(QPointF(test::spot(vp, {30.0 + 10 * i, 75}).widget));
    test::drag(vp, path);
    const json root = view->project()->root();
    ASSERT_EQ(root["strokes"].size(), 2u);
    EXPECT_DOUBLE_EQ(root["strokes"][1]["points"][0]["intensity"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(root["strokes"][0]["points"][0]["intensity"].get<double>(), 0.05);
}

TEST(LivePreview, TheExposureInStopsOnTheToolBarScalesThePaintingInOneUndoStep) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    FramePtr before = vp->image(Viewport::B);
    ASSERT_TRUE(before);
    auto* exposure = view->findChild<QDoubleSpinBox*>("stops-exposure");
    ASSERT_NE(exposure, nullptr);
    EXPECT_DOUBLE_EQ(exposure->value(), 0.0) << "exposure 1 is 0 EV";
    const int steps = view->project()->undoStack()->count();
    typeInto(exposure, "-1");
    test::settlePreview(view);
    EXPECT_DOUBLE_EQ(view->project()->root()["exposure"].get<double>(), 0.5);
    EXPECT_EQ(view->project()->undoStack()->count(), steps + 1) << "typing is one undo step";
    EXPECT_EQ(view->lastPreview().toStdString(), "incremental: composed again");
    FramePtr after = vp->image(Viewport::B);
    ASSERT_TRUE(after);
    EXPECT_NEAR(after->at<float>(80, 45, 1), 0.5f * before->at<float>(80, 45, 1), 1e-6f);
    view->project()->undoStack()->undo();
    EXPECT_DOUBLE_EQ(exposure->value(), 0.0) << "the box follows the document";
}

TEST(LivePreview, TheLightPositionsOverlayShowsTheCaptureAndHatchesStrokesOutsideIt) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio);
    ASSERT_NE(view, nullptr);
    auto bundle = lightpaint::preparedCapture(view->project()->loaded());
    ASSERT_TRUE(bundle.has_value()) << "the page prepared the capture";
    const lightpaint::CaptureCoverage c = lightpaint::captureCoverage(**bundle);
    ASSERT_FALSE(c.positions.empty());
    // A stroke where the capture never went (a frame corner outside the covered region).
    std::optional<QPointF> outside;
    for (int y = 4; y < 86 && !outside; y += 2)
        for (int x = 4; x < 40 && !outside; x += 2)
            if (!c.inside({float(x), float(y)}) && !c.inside({float(x + 20), float(y)})) outside = QPointF(x, y);
    ASSERT_TRUE(outside.has_value());
    Viewport* vp = view->viewport();
    QTest::keyClick(vp, Qt::Key_B);
    brushStroke(vp, *outside, *outside + QPointF(20, 0));
    test::settlePreview(view);
    QTest::keyClick(vp, Qt::Key_V);
    QTest::keyClick(vp, Qt::Key_D, Qt::ControlModifier);  // nothing selected: no handles on top
    QTest::qWait(50);
    auto* toggle = view->findChild<QAction*>("overlay-lights");
    ASSERT_NE(toggle, nullptr);
    EXPECT_TRUE(toggle->isChecked()) << "shown by default";
    auto pixelsAt = [&](QPointF image) {
        const QImage shot = view->grab().toImage();
        const QPoint at = vp->mapTo(view, test::spot(vp, image).widget);
        return shot.pixelColor(at);
    };
    // Red hatch pixels in the band around the stroke on A (the screen pixels of the grab).
    auto hatchedPixels = [&] {
        const QImage shot = view->grab().toImage();
        const QPoint a = vp->mapTo(view, test::spot(vp, *outside).widget);
        const QPoint b = vp->mapTo(view, test::spot(vp, *outside + QPointF(20, 0)).widget);
        int n = 0;
        for (int y = a.y() - 6; y <= a.y() + 6; ++y)
            for (int x = a.x(); x <= b.x(); ++x) {
                const QColor q = shot.pixelColor(x, y);
                n += q.red() > q.green() + 60 && q.red() > q.blue() + 60;
            }
        return n;
    };
    // The hatch lies over the stroke outside; a captured light is a dot.
    const int hatched = hatchedPixels();
    EXPECT_GT(hatched, 20) << "the stroke outside the capture is hatched";
    const glm::vec2 light = c.positions[c.positions.size() / 2];
    const QColor on = pixelsAt({light.x, light.y});
    view->grab().save(QString::fromStdString((test::artifactDir() / "studio-lightpaint-positions.png").string()));
    toggle->trigger();
    EXPECT_FALSE(view->tools()->overlayShown("lights"));
    QTest::qWait(50);
    EXPECT_EQ(hatchedPixels(), 0);
    EXPECT_NE(pixelsAt({light.x, light.y}), on) << "the light's dot goes with the overlay";
}

TEST(LivePreview, AControlPointsIntensityInTheInspectorChangesTheLightNearIt) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    test::Studio studio;
    ProjectView* view = openPainting(dir, studio, 15.0f);  // a light close to the wall lights near it
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    QTest::keyClick(vp, Qt::Key_B);
    std::vector<QPointF> path;
    for (int i = 0; i < 5; ++i) path.push_back(QPointF(test::spot(vp, {10.0 + 35 * i, 45}).widget));
    test::drag(vp, path);
    test::settlePreview(view);
    ASSERT_EQ(view->project()->root()["strokes"][0]["points"].size(), 5u);
    FramePtr before = vp->image(Viewport::B);
    ASSERT_TRUE(before);
    // Select the stroke, then its middle control point, as a user clicks them.
    QTest::keyClick(vp, Qt::Key_V);
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {27, 45}).widget);
    QTest::qWait(30);
    ASSERT_EQ(view->session()->selection().size(), 1);
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {80, 45}).widget);
    QTest::qWait(60);
    ASSERT_EQ(view->session()->selectedPoint(), 2);
    QWidget* editor = view->inspector()->editorFor("/strokes/0/points/2/intensity");
    ASSERT_NE(editor, nullptr) << "the inspector shows the selected point's fields";
    auto* box = editor->findChild<QDoubleSpinBox*>();
    if (!box) box = qobject_cast<QDoubleSpinBox*>(editor);
    ASSERT_NE(box, nullptr);
    typeInto(box, "1");
    test::settlePreview(view);
    EXPECT_DOUBLE_EQ(view->project()->root()["strokes"][0]["points"][2]["intensity"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(view->project()->root()["strokes"][0]["points"][0]["intensity"].get<double>(), 0.02);
    FramePtr after = vp->image(Viewport::B);
    ASSERT_TRUE(after);
    auto gain = [&](QRect r) { return lightIn(after, r) / lightIn(before, r) - 1.0; };
    const double near = gain(QRect(70, 55, 20, 15)), far = gain(QRect(2, 55, 12, 15));
    EXPECT_GT(near, 0.2) << "brighter where the point is";
    // Measured 113 % and 42 %: the light between points 1 and 3 follows point 2, the rest does not.
    EXPECT_GT(near, 2 * far) << "near " << near << ", far " << far;
    std::printf("light gained near the point %.0f %%, near the stroke's start %.0f %%\n", near * 100, far * 100);
    EXPECT_LE(studio.window->width(), 1280) << "no panel or hint widens the window";
    view->grab().save(QString::fromStdString((test::artifactDir() / "studio-lightpaint-point.png").string()));
}

}  // namespace tl
