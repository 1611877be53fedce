// The motion blur page driven as a photographer uses it, with real mouse and key events on the
// window: a selection boxed and scribbled (through the incremental segmentation session, and
// equal to the command line's), a motion vector dragged from the car, objects reordered in the
// outliner, a path, a direction field, undo; the preview of the saved project is its render.
#include <gtest/gtest.h>

#include <QAction>
#include <QCheckBox>
#include <QApplication>
#include <QDropEvent>
#include <QMimeData>
#include <QTest>
#include <QTreeWidgetItem>

#include <cmath>
#include <filesystem>

#include "app/editing/edit_session.h"
#include "app/editing/outliner.h"
#include "app/editing/viewport_tools.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "motionblur/document.h"
#include "motionblur/render.h"
#include "motionblur/selection_session.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using nlohmann::json;

namespace {

Image renderOf(const std::string& project, const std::string& out) { return test::renderedImage(project, out); }

/// Mean absolute difference over RGB, in a rectangle (the whole image when empty).
double meanDifference(ConstImageView a, ConstImageView b, QRect r = {}) {
    if (a.width() != b.width() || a.height() != b.height()) return 1e9;
    if (r.isNull()) r = QRect(0, 0, a.width(), a.height());
    double sum = 0;
    for (int y = r.top(); y <= r.bottom(); ++y)
        for (int x = r.left(); x <= r.right(); ++x)
            for (int c = 0; c < 3; ++c) sum += std::abs(sampleAsFloat(a, x, y, c) - sampleAsFloat(b, x, y, c));
    return sum / (3.0 * r.width() * r.height());
}

using test::dragImage;

/// The demo's street photo and projects, made in `dir`.
std::vector<DemoProject> streetDemo(const test::ScratchDir& dir) {
    SilentProgress progress;
    auto demos = motionblur::makeMotionBlurDemo(dir.path(), progress);
    EXPECT_TRUE(demos.ok()) << (demos ? "" : demos.error().message);
    return demos ? *demos : std::vector<DemoProject>{};
}

/// The demo's objects project (the car and the ball on the street), made in `dir`; "" if not.
std::string streetProject(const test::ScratchDir& dir) {
    const auto demos = streetDemo(dir);
    return demos.empty() ? std::string() : demos.front().project;
}

void undo(test::Studio& studio) {
    for (QAction* a : studio.window->findChildren<QAction*>())
        if (a->shortcut() == QKeySequence(QKeySequence::Undo)) return a->trigger();
    ADD_FAILURE() << "no Undo action";
}

/// Intersection over union of the pixels two label images put on a layer (> 0).
double foregroundIoU(const Image& a, const Image& b) {
    long both = 0, either = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const bool u = a.at<std::uint8_t>(x, y) > 0, v = b.at<std::uint8_t>(x, y) > 0;
            both += u && v;
            either += u || v;
        }
    return either ? double(both) / double(either) : 1.0;
}

/// Pixels of a rectangle where some channel differs by more than `by`.
int changedPixels(ConstImageView a, ConstImageView b, QRect r, double by) {
    int n = 0;
    for (int y = r.top(); y <= r.bottom(); ++y)
        for (int x = r.left(); x <= r.right(); ++x) {
            bool changed = false;
            for (int c = 0; c < 3; ++c) changed = changed || std::abs(sampleAsFloat(a, x, y, c) - sampleAsFloat(b, x, y, c)) > by;
            n += changed;
        }
    return n;
}

/// The outliner's derived row under "Layers" › `layer` named `name` (null if none).
QTreeWidgetItem* layerRow(app::editing::Outliner* o, const QString& layer, const QString& name) {
    for (int i = 0; i < o->topLevelItemCount(); ++i) {
        QTreeWidgetItem* g = o->topLevelItem(i);
        if (g->text(0) != "Layers") continue;
        for (int j = 0; j < g->childCount(); ++j)
            if (g->child(j)->text(0) == layer)
                for (int k = 0; k < g->child(j)->childCount(); ++k)
                    if (g->child(j)->child(k)->text(0).startsWith(name)) return g->child(j)->child(k);
    }
    return nullptr;
}

QPointF pointOf(const json& j) { return {j[0].get<double>(), j[1].get<double>()}; }

}  // namespace

TEST(MotionBlurEditor, ABoxAndTwoScribblesSelectAsTheCommandLineDoesIncrementally) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const auto demos = streetDemo(dir);
    ASSERT_FALSE(demos.empty());
    const std::string photo = (fs::path(demos.front().project).parent_path() / "media" / "street.png").string();
    ASSERT_TRUE(fs::exists(photo));
    const std::string project = dir.file("select.json");
    ASSERT_TRUE(saveDocument(project, "motionblur", {{"photo", {{"path", photo}}}}).ok());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    const motionblur::SessionCounts before = motionblur::sessionCounts();

    // R: the rectangle around the car and the ball.
    QTest::keyClick(vp, Qt::Key_R);
    const test::Spot a = test::spot(vp, {130, 150}), b = test::spot(vp, {420, 310});
    test::drag(vp, {QPointF(a.widget), QPointF((a.widget + b.widget) / 2), QPointF(b.widget)});
    test::settlePreview(view);
    // B: a layer-1 scribble along the car; E: a background scribble over the road.
    QTest::keyClick(vp, Qt::Key_B);
    const std::vector<QPointF> car = {test::spot(vp, {160, 235}).image, test::spot(vp, {250, 235}).image,
                                      test::spot(vp, {320, 215}).image};
    dragImage(vp, car);
    test::settlePreview(view);
    QTest::keyClick(vp, Qt::Key_E);
    // (Along the whole road in the box: the lane marks outside a background scribble are
    // ambiguous to GrabCut; from scratch it took two of them as foreground, 0.98 IoU.)
    const std::vector<QPointF> road = {test::spot(vp, {140, 300}).image, test::spot(vp, {300, 300}).image,
                                       test::spot(vp, {415, 300}).image};
    dragImage(vp, road);
    test::settlePreview(view);

    // The document holds exactly what was drawn.
    const json root = view->project()->root();
    ASSERT_TRUE(root["rect"].is_array());
    EXPECT_NEAR(root["rect"][0].get<double>(), a.image.x(), 1e-3);
    EXPECT_NEAR(root["rect"][1].get<double>(), a.image.y(), 1e-3);
    EXPECT_NEAR(root["rect"][2].get<double>(), b.image.x(), 1e-3);
    EXPECT_NEAR(root["rect"][3].get<double>(), b.image.y(), 1e-3);
    ASSERT_EQ(root["scribbles"].size(), 2u);
    EXPECT_EQ(root["scribbles"][0]["label"], "layer1");
    EXPECT_EQ(root["scribbles"][1]["label"], "background");
    ASSERT_EQ(root["scribbles"][0]["points"].size(), car.size());
    for (std::size_t i = 0; i < car.size(); ++i) {
        EXPECT_NEAR(pointOf(root["scribbles"][0]["points"][i]).x(), car[i].x(), 1e-3);
        EXPECT_NEAR(pointOf(root["scribbles"][0]["points"][i]).y(), car[i].y(), 1e-3);
    }
    ASSERT_EQ(root["scribbles"][1]["points"].size(), road.size());

    // One full segmentation (the rectangle), then each scribble added to the session.
    const motionblur::SessionCounts after = motionblur::sessionCounts();
    EXPECT_EQ(after.starts - before.starts, 1);
    EXPECT_EQ(after.scribblesAdded - before.scribblesAdded, 2);

    // The overlay's selection is this document's, and the command line's from scratch.
    ASSERT_TRUE(studio.window->save(view));
    auto doc = loadDocument(project);
    ASSERT_TRUE(doc.ok());
    auto d = motionblur::readMotionBlurDocument(*doc);
    ASSERT_TRUE(d.ok());
    const auto shown = motionblur::lastSelection();
    ASSERT_TRUE(shown && shown->labels);
    EXPECT_EQ(shown->key, motionblur::labelsCacheKey(*d, *doc).value());
    auto img = readImage(photo);
    ASSERT_TRUE(img.ok());
    SilentProgress p;
    auto scratch = motionblur::documentLabels(*d, img->view(), {}, doc->at(), p);
    ASSERT_TRUE(scratch.ok());
    const double iou = foregroundIoU(*shown->labels, *scratch);
    if (iou < 0.99) {  // what differs, for a person to look at
        Image diff(scratch->width(), scratch->height(), 3, PixelType::U8);
        for (int y = 0; y < diff.height(); ++y)
            for (int x = 0; x < diff.width(); ++x) {
                diff.at<std::uint8_t>(x, y, 0) = shown->labels->at<std::uint8_t>(x, y) ? 255 : 0;
                diff.at<std::uint8_t>(x, y, 1) = scratch->at<std::uint8_t>(x, y) ? 255 : 0;
            }
        (void)writeImage((test::artifactDir() / "motionblur-selection-difference.png").string(), diff.view());
    }
    EXPECT_GE(iou, 0.99) << "the page's incremental selection against segmentLayers from scratch";
    long carPixels = 0;
    for (int y = 200; y < 280; ++y)
        for (int x = 170; x < 300; ++x) carPixels += shown->labels->at<std::uint8_t>(x, y) == 1;
    EXPECT_GT(carPixels, 0.6 * 130 * 80) << "the car is selected";

    // The pixels: the car tinted green under the overlay, not with it hidden.
    const QPoint onCar = test::spot(vp, {230, 225}).widget;
    const QImage with = vp->grab().toImage();
    QAction* toggle = view->findChild<QAction*>("overlay-selection");
    ASSERT_NE(toggle, nullptr);
    toggle->trigger();
    QTest::qWait(20);
    const QImage without = vp->grab().toImage();
    toggle->trigger();
    const double scale = with.width() / double(vp->width());
    const QColor tinted = with.pixelColor(onCar * scale), plain = without.pixelColor(onCar * scale);
    EXPECT_GT(tinted.green() - plain.green(), 25) << "layer 1 is tinted green";
    with.save(QString::fromStdString((test::artifactDir() / "motionblur-selection.png").string()));
    vp->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-selection-page.png").string()));
    view->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-selection-view.png").string()));

    // The outliner lists the layers' components: no object picks them yet, so they are static.
    QTest::qWait(50);
    EXPECT_NE(layerRow(view->outliner(), "Layer 1", "component"), nullptr);

    // Undo of the background scribble: the selection of the rectangle and one scribble again.
    const std::uint64_t twoScribbles = shown->key;
    undo(studio);
    test::settlePreview(view);
    EXPECT_EQ(view->project()->root()["scribbles"].size(), 1u);
    const auto back = motionblur::lastSelection();
    ASSERT_TRUE(back);
    EXPECT_NE(back->key, twoScribbles);
    auto one = motionblur::readMotionBlurDocument(view->project()->loaded());
    ASSERT_TRUE(one.ok());
    EXPECT_EQ(back->key, motionblur::labelsCacheKey(*one, view->project()->loaded()).value());
}

TEST(MotionBlurEditor, AVectorDraggedFromTheCarIsItsMotionAndThePreviewIsTheRender) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string project = streetProject(dir);
    ASSERT_FALSE(project.empty());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    const json motionBefore = view->project()->root()["objects"][0]["motion"];
    FramePtr previewBefore = vp->image(Viewport::B);
    ASSERT_TRUE(previewBefore);

    // The outliner's layers: the car in layer 1, the ball in layer 2; the car's row selects it.
    QTreeWidgetItem* carRow = layerRow(view->outliner(), "Layer 1", "car");
    ASSERT_NE(carRow, nullptr);
    EXPECT_NE(layerRow(view->outliner(), "Layer 2", "ball"), nullptr);
    view->outliner()->scrollToItem(carRow);
    QTest::mouseClick(view->outliner()->viewport(), Qt::LeftButton, {}, view->outliner()->visualItemRect(carRow).center());
    EXPECT_EQ(view->session()->selection(), QList<app::editing::ItemRef>({{"object", 0, -1}}));
    view->session()->setSelection({});

    // A click on the car's body (inside GrabCut's rectangle) selects the car; its Harris
    // shutter switched on in the inspector shows in the preview, and undo takes it back.
    QTest::keyClick(vp, Qt::Key_V);
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, {200, 205}).widget);
    auto* tools = view->findChild<app::editing::ViewportTools*>();
    ASSERT_NE(tools, nullptr);
    ASSERT_EQ(tools->session()->selection(), QList<app::editing::ItemRef>({{"object", 0, -1}}));
    QTest::qWait(50);  // the inspector shows the selection
    auto* harris = studio.window->findChild<QCheckBox*>("field:/objects/0/harris");
    ASSERT_NE(harris, nullptr);
    QTest::mouseClick(harris, Qt::LeftButton, {}, QPoint(8, harris->height() / 2));
    EXPECT_EQ(view->project()->root()["objects"][0]["harris"], true);
    test::settlePreview(view);
    EXPECT_GT(meanDifference(vp->image(Viewport::B)->view(), previewBefore->view()), 1e-3) << "the Harris shutter shows";
    undo(studio);
    EXPECT_EQ(view->project()->root()["objects"][0].value("harris", false), false);
    test::settlePreview(view);

    QTest::keyClick(vp, Qt::Key_M);
    EXPECT_EQ(view->findChild<QAction*>("tool-vector")->isChecked(), true);
    const test::Spot from = test::spot(vp, {238, 232}), to = test::spot(vp, {286, 244});
    test::drag(vp, {QPointF(from.widget), QPointF((from.widget + to.widget) / 2), QPointF(to.widget)});
    const json car = view->project()->root()["objects"][0];
    EXPECT_EQ(car["id"], "car");
    EXPECT_EQ(car["motion"]["type"], "vector");
    EXPECT_EQ(car["motion"]["anchor"], "middle");
    EXPECT_NEAR(car["motion"]["vector"][0].get<double>(), to.image.x() - from.image.x(), 0.5);
    EXPECT_NEAR(car["motion"]["vector"][1].get<double>(), to.image.y() - from.image.y(), 0.5);
    EXPECT_EQ(view->project()->root()["objects"].size(), 2u) << "the car's own object, no new one";
    test::settlePreview(view);
    FramePtr b = vp->image(Viewport::B);
    ASSERT_TRUE(b);
    vp->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-vector.png").string()));
    ASSERT_TRUE(studio.window->save(view));
    const Image cli = renderOf(project, dir.file("cli.exr"));
    EXPECT_LE(meanDifference(b->view(), cli.view()), 1e-4) << "the preview of the saved project is its render";
    EXPECT_GT(meanDifference(b->view(), previewBefore->view()), 1e-3) << "the new motion shows";

    // Undo: the old motion, and the old preview.
    undo(studio);
    EXPECT_EQ(view->project()->root()["objects"][0]["motion"], motionBefore);
    test::settlePreview(view);
    EXPECT_LE(meanDifference(vp->image(Viewport::B)->view(), previewBefore->view()), 1e-6);
}

TEST(MotionBlurEditor, ReorderingTwoObjectsInTheOutlinerSwapsWhoCoversWhom) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string project = streetProject(dir);
    ASSERT_FALSE(project.empty());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    FramePtr ballInFront = view->viewport()->image(Viewport::B);
    ASSERT_TRUE(ballInFront);

    // Drag the ball's row onto the car's (the top half: before it, further back).
    app::editing::Outliner* outliner = view->outliner();
    QTreeWidgetItem* ball = outliner->rowOf({"object", 1, -1});
    QTreeWidgetItem* car = outliner->rowOf({"object", 0, -1});
    ASSERT_TRUE(ball && car);
    outliner->scrollToItem(ball);
    QTest::qWait(20);
    QTest::mouseClick(outliner->viewport(), Qt::LeftButton, {}, outliner->visualItemRect(ball).center());
    ASSERT_EQ(outliner->currentItem()->text(0), "ball");
    // The rows again: selecting may have rebuilt them.
    car = outliner->rowOf({"object", 0, -1});
    ASSERT_TRUE(car);
    const QRect target = outliner->visualItemRect(car);
    ASSERT_FALSE(target.isEmpty());
    QMimeData mime;
    mime.setData("application/x-qabstractitemmodeldatalist", QByteArray());
    const QPoint at(target.center().x(), target.top() + 2);
    // The drop as the drag ends on the car's row (QTest cannot run a QDrag's own event loop, and
    // a drop sent without one is not delivered): the outliner's handler gets the real position.
    struct Dropping : app::editing::Outliner {
        using app::editing::Outliner::dropEvent;
    };
    QDropEvent drop(QPointF(at), Qt::MoveAction, &mime, Qt::LeftButton, Qt::NoModifier);
    static_cast<Dropping*>(outliner)->dropEvent(&drop);
    const json root = view->project()->root();
    EXPECT_EQ(root["objects"][0]["id"], "ball");
    EXPECT_EQ(root["order"], json::array({"ball", "car"})) << "the outliner's order is the back-to-front order";

    test::settlePreview(view);
    FramePtr carInFront = view->viewport()->image(Viewport::B);
    ASSERT_TRUE(carInFront);
    // Where the ball overlaps the car's streak, the picture changes; elsewhere it is the same.
    // (The ball's blur sweeps over the car's front; the car's streak over the ball.)
    const QRect overlap(200, 140, 230, 170), sky(20, 20, 100, 60);
    const int changed = changedPixels(carInFront->view(), ballInFront->view(), overlap, 0.05);
    EXPECT_GT(changed, 3000) << "pixels where the ball's and the car's blur meet";
    EXPECT_EQ(changedPixels(carInFront->view(), ballInFront->view(), QRect(0, 0, 640, 360), 0.05), changed)
        << "nothing changes away from where they meet";
    EXPECT_LT(meanDifference(carInFront->view(), ballInFront->view(), sky), 1e-6);
    view->viewport()->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-reordered.png").string()));
    ASSERT_TRUE(studio.window->save(view));
    const Image cli = renderOf(project, dir.file("cli.exr"));
    EXPECT_LE(meanDifference(carInFront->view(), cli.view()), 1e-4);

    undo(studio);
    EXPECT_EQ(view->project()->root()["objects"][0]["id"], "car");
    EXPECT_FALSE(view->project()->root().contains("order"));
}

TEST(MotionBlurEditor, APathAndDirectionSegmentsAreDrawnFromTheirObjects) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string project = streetProject(dir);
    ASSERT_FALSE(project.empty());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();

    // P on the car: three clicked points and Enter make its path.
    QTest::keyClick(vp, Qt::Key_P);
    ASSERT_TRUE(view->findChild<QAction*>("tool-path")->isChecked());
    std::vector<QPointF> path;
    for (QPointF q : {QPointF(240, 232), QPointF(270, 222), QPointF(300, 236)}) {
        const test::Spot s = test::spot(vp, q);
        QTest::mouseClick(vp, Qt::LeftButton, {}, s.widget);
        path.push_back(s.image);
    }
    QTest::keyClick(vp, Qt::Key_Return);
    json car = view->project()->root()["objects"][0];
    EXPECT_EQ(car["motion"]["type"], "path");
    ASSERT_EQ(car["motion"]["path"].size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(pointOf(car["motion"]["path"][i]).x(), path[i].x(), 1e-3);
    test::settlePreview(view);
    vp->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-path.png").string()));

    // D on the sky: two direction segments make the background's field motion.
    QTest::keyClick(vp, Qt::Key_D);
    ASSERT_TRUE(view->findChild<QAction*>("tool-field")->isChecked());
    dragImage(vp, {{60, 40}, {80, 40}, {100, 40}});
    dragImage(vp, {{500, 40}, {520, 60}, {540, 80}});
    const json bg = view->project()->root()["background"];
    EXPECT_EQ(bg["motion"]["type"], "field");
    ASSERT_EQ(bg["motion"]["segments"].size(), 2u);
    EXPECT_NEAR(pointOf(bg["motion"]["segments"][1]["to"]).x(), test::spot(vp, {540, 80}).image.x(), 1e-3);
    // U brushes the last direction's area.
    QTest::keyClick(vp, Qt::Key_U);
    ASSERT_TRUE(view->findChild<QAction*>("tool-direction-area")->isChecked());
    dragImage(vp, {{500, 30}, {540, 60}, {580, 90}});
    const json brushed = view->project()->root()["background"]["motion"]["segments"][1];
    ASSERT_TRUE(brushed.contains("brush")) << brushed.dump();
    EXPECT_EQ(brushed["brush"].size(), 3u);
    EXPECT_NEAR(pointOf(brushed["brush"][2]).x(), test::spot(vp, {580, 90}).image.x(), 1e-3);
    EXPECT_GT(brushed["brush_width_px"].get<double>(), 1.0);
    test::settlePreview(view);
    EXPECT_TRUE(view->previewUpToDate());
    vp->grab().save(QString::fromStdString((test::artifactDir() / "motionblur-field.png").string()));
    // The diffused field as streamlines over the sky, where the overlay is on, not where it is off.
    QAction* fields = view->findChild<QAction*>("overlay-fields");
    ASSERT_NE(fields, nullptr);
    ASSERT_TRUE(fields->isChecked());
    const QImage on = vp->grab().toImage();
    fields->trigger();
    QTest::qWait(20);
    const QImage off = vp->grab().toImage();
    fields->trigger();
    int drawn = 0;
    const QRect sky = QRect(test::spot(vp, {200, 10}).widget, test::spot(vp, {440, 90}).widget);
    for (int y = sky.top(); y <= sky.bottom(); ++y)
        for (int x = sky.left(); x <= sky.right(); ++x) drawn += on.pixel(x, y) != off.pixel(x, y);
    EXPECT_GT(drawn, 100) << "streamlines between the segments, where the field is diffused";

    // N steps the scribble's label; the next scribble has it.
    QTest::keyClick(vp, Qt::Key_B);
    QTest::keyClick(vp, Qt::Key_N);
    auto* tools = view->findChild<app::editing::ViewportTools*>();
    ASSERT_NE(tools, nullptr);
    EXPECT_EQ(tools->options()["label"], "layer2");
    const std::size_t n = view->project()->root()["scribbles"].size();
    dragImage(vp, {{360, 262}, {380, 262}});
    EXPECT_EQ(view->project()->root()["scribbles"][n]["label"], "layer2");
    test::settlePreview(view);
}


TEST(MotionBlurEditor, AnImportedMaskTakesOverItsLayerAndAWrongSizeIsRefused) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string project = streetProject(dir);
    ASSERT_FALSE(project.empty());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    // A disc where the ball is, as layer 2; and a mask of the wrong size.
    Image disc(640, 360, 1, PixelType::U8);
    long inDisc = 0;
    for (int y = 0; y < 360; ++y)
        for (int x = 0; x < 640; ++x) {
            const bool in = std::hypot(x + 0.5 - 372, y + 0.5 - 262) < 22;
            disc.at<std::uint8_t>(x, y) = in ? 255 : 0;
            inDisc += in;
        }
    ASSERT_TRUE(writeImage(dir.file("ball-mask.png"), disc.view()).ok());
    ASSERT_TRUE(writeImage(dir.file("small-mask.png"), Image(320, 180, 1, PixelType::U8).view()).ok());
    QString file = QString::fromStdString(dir.file("small-mask.png"));
    auto& prompts = studio.window->prompts();
    prompts.openFileName = [&](const QString&, const QString&) { return file; };
    prompts.chooseItem = [](const QString&, const QStringList& items) { return items.size() == 4 ? 1 : -1; };
    QAction* import = studio.action("&Import…");
    ASSERT_NE(import, nullptr);

    const json before = view->project()->root();
    import->trigger();
    ASSERT_EQ(studio.errors.size(), 1);
    EXPECT_TRUE(studio.errors[0].contains("320x180") && studio.errors[0].contains("640x360")) << studio.errors[0].toStdString();
    EXPECT_EQ(view->project()->root(), before) << "a refused mask changes nothing";

    file = QString::fromStdString(dir.file("ball-mask.png"));
    import->trigger();
    ASSERT_EQ(studio.errors.size(), 1);
    const json masks = view->project()->root()["masks"];
    ASSERT_EQ(masks.size(), 1u);
    EXPECT_EQ(masks[0]["layer"], 2);
    EXPECT_EQ(fs::path(masks[0]["mask"]["path"].get<std::string>()).filename(), "ball-mask.png");
    test::settlePreview(view);
    const auto shown = motionblur::lastSelection();
    ASSERT_TRUE(shown && shown->labels);
    long layer2 = 0, layer2InDisc = 0;
    for (int y = 0; y < 360; ++y)
        for (int x = 0; x < 640; ++x)
            if (shown->labels->at<std::uint8_t>(x, y) == 2) {
                ++layer2;
                layer2InDisc += disc.at<std::uint8_t>(x, y) > 0;
            }
    EXPECT_EQ(layer2, layer2InDisc) << "layer 2 is the mask, nothing outside it";
    EXPECT_GE(layer2InDisc, long(0.99 * inDisc));
    undo(studio);
    EXPECT_EQ(view->project()->root(), before);
}


TEST(MotionBlurEditor, TheHdrAndMirrorAxisToolsDrawWhatTheEngineReads) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string project = streetProject(dir);
    ASSERT_FALSE(project.empty());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, project);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    const std::size_t regions = view->project()->root()["hdr"].size();
    const QImage before = vp->grab().toImage();

    // G: an HDR region over the sky, exactly the dragged rectangle.
    QTest::keyClick(vp, Qt::Key_G);
    ASSERT_TRUE(view->findChild<QAction*>("tool-hdr")->isChecked());
    const test::Spot a = test::spot(vp, {40, 40}), b = test::spot(vp, {100, 80});
    test::drag(vp, {QPointF(a.widget), QPointF((a.widget + b.widget) / 2), QPointF(b.widget)});
    const json hdr = view->project()->root()["hdr"];
    ASSERT_EQ(hdr.size(), regions + 1);
    EXPECT_NEAR(hdr.back()["rect"][0].get<double>(), a.image.x(), 1e-3);
    EXPECT_NEAR(hdr.back()["rect"][3].get<double>(), b.image.y(), 1e-3);

    // X: the mirror axis, from and to where the drag began and ended.
    QTest::keyClick(vp, Qt::Key_X);
    ASSERT_TRUE(view->findChild<QAction*>("tool-mirror")->isChecked());
    const test::Spot top = test::spot(vp, {500, 20}), bottom = test::spot(vp, {500, 340});
    test::drag(vp, {QPointF(top.widget), QPointF((top.widget + bottom.widget) / 2), QPointF(bottom.widget)});
    const json mirror = view->project()->root()["mirror"];
    ASSERT_TRUE(mirror.is_object());
    EXPECT_NEAR(pointOf(mirror["from"]).y(), top.image.y(), 1e-3);
    EXPECT_NEAR(pointOf(mirror["to"]).y(), bottom.image.y(), 1e-3);

    // Both are drawn on the viewer: pixels along the axis and the region's edge changed.
    test::settlePreview(view);
    const QImage after = vp->grab().toImage();
    int onAxis = 0, onEdge = 0;
    for (int y = top.widget.y() + 5; y < bottom.widget.y() - 5; ++y)
        onAxis += after.pixel(top.widget.x(), y) != before.pixel(top.widget.x(), y);
    for (int x = a.widget.x() + 3; x < b.widget.x() - 3; ++x) onEdge += after.pixel(x, a.widget.y()) != before.pixel(x, a.widget.y());
    EXPECT_GT(onAxis, (bottom.widget.y() - top.widget.y()) / 2);
    EXPECT_GT(onEdge, (b.widget.x() - a.widget.x()) / 2);
    // And the preview is still the saved project's render.
    ASSERT_TRUE(studio.window->save(view));
    EXPECT_LE(meanDifference(vp->image(Viewport::B)->view(), renderOf(project, dir.file("cli.exr")).view()), 1e-4);
}

}  // namespace tl
