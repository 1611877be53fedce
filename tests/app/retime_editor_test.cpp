// The retime page driven as an editor uses it, with real mouse and key events on the window: a
// rectangle and Track give the masks `timelight retime segment` gives; a correction stroke on a
// frame tracks the object again by itself, from that frame on (the earlier frames are kept, not
// made again); a time-map key dragged up by six
// frames is a shift of six and the page's frame is the render; the hole strip is zero where
// nothing moved and non-zero where a frozen object left its place.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QPushButton>
#include <QTest>
#include <QTreeWidgetItem>

#include <cmath>
#include <filesystem>

#include "app/editing/bar_graph_editor.h"
#include "app/editing/edit_session.h"
#include "app/editing/inspector.h"
#include "app/editing/outliner.h"
#include "app/editing/timeline_strips.h"
#include "app/editing/viewport_tools.h"
#include "app/editors/retime/time_map_editor.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app/timeline.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/document/mode_registry.h"
#include "retime/document.h"
#include "retime/masks/mask_store.h"
#include "retime/composite.h"
#include "retime/drag.h"
#include "retime/reconstruct/fill.h"
#include "retime/render.h"
#include "retime/timemap.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::ProjectView;
using app::Viewport;
using nlohmann::json;

namespace {

/// The demo's crossing clip (320 × 180, 32 frames) in `dir` and a project on it with `objects`.
std::string project(const test::ScratchDir& dir, const json& objects) {
    SilentProgress progress;
    auto demo = retime::makeRetimeDemo(dir.path(), progress);
    EXPECT_TRUE(demo.ok()) << (demo ? "" : demo.error().message);
    const std::string path = dir.file("edit.json");
    EXPECT_TRUE(saveDocument(path, "retime",
                             {{"input", {{"path", "media/crossing.####.exr"}, {"color_space", "linear"}}},
                              {"static_camera", true},
                              {"objects", objects}})
                    .ok());
    return path;
}

/// Every frame's mask of object `o` as the project's cache has it (empty when missing).
std::vector<Image> cachedMasks(const std::string& path, int o) {
    std::vector<Image> out;
    auto doc = loadDocument(path);
    if (!doc) return out;
    auto d = retime::readRetimeDocument(*doc);
    if (!d) return out;
    auto clip = retime::RetimeClip::open(*doc, *d);
    if (!clip) return out;
    SilentProgress p;
    auto masks = retime::MaskSet::open(*doc, *d, **clip, true, p);
    if (!masks) return out;
    for (int f = 0; f < (*clip)->info().frameCount; ++f) {
        auto m = masks->mask(o, f);
        if (!m) return {};
        out.push_back((*m)->clone());
    }
    return out;
}

/// The inode of a file (0 when it cannot be read): a mask taken from an older cache entry is a
/// hard link to its file there.
ino_t inodeOf(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

bool sameMask(const Image& a, const Image& b) {
    if (a.width() != b.width() || a.height() != b.height()) return false;
    for (int y = 0; y < a.height(); ++y)
        if (std::memcmp(a.row<std::uint8_t>(y), b.row<std::uint8_t>(y), std::size_t(a.width())) != 0) return false;
    return true;
}

/// The engine's scene of a document as it is (its masks from the project's cache, never made
/// here); `scene` is null when it cannot be opened (`error` says why).
struct EngineScene {
    std::optional<retime::RetimeDocument> d;
    std::unique_ptr<retime::RetimeClip> clip;
    std::optional<retime::MaskSet> masks;
    std::unique_ptr<retime::RetimeScene> scene;
    std::string error = "not opened";
    explicit EngineScene(const LoadedDocument& doc) {
        auto rd = retime::readRetimeDocument(doc);
        if (!rd) {
            error = rd.error().message;
            return;
        }
        d = std::move(*rd);
        auto c = retime::RetimeClip::open(doc, *d);
        if (!c) {
            error = c.error().message;
            return;
        }
        clip = std::move(*c);
        SilentProgress quiet;
        auto m = retime::MaskSet::open(doc, *d, *clip, true, quiet);
        if (!m) {
            error = m.error().message;
            return;
        }
        masks = std::move(*m);
        scene = std::make_unique<retime::RetimeScene>(*d, *clip, *masks);
        error.clear();
    }
};

/// The demo clip's disc as an object with a time map, open on its page at `frame`.
struct DiscPage {
    test::ScratchDir dir;
    std::string path;
    test::Studio studio;
    ProjectView* view = nullptr;
    DiscPage(const json& timeMap, int frame) {
        json disc = {{"id", "disc"}, {"rect", {16, 61, 64, 64}}};
        if (!timeMap.empty()) disc["time_map"] = timeMap;
        path = project(dir, json::array({disc}));
        view = test::openProject(studio, path);
        if (view && frame != 0) test::goToFrame(view, frame);
    }
};

/// The disc frozen from frame 16, at frame 28 (its holes: where the disc has moved on to).
struct FrozenDiscPage : DiscPage {
    FrozenDiscPage() : DiscPage(json::array({{{"t", 16}, {"shift", 0}, {"speed", 0}}}), 28) {}
};

/// The strip named `label` (null if none).
const app::editing::TimelineStrip* strip(ProjectView* view, const QString& label) {
    for (const auto& s : view->strips()->strips())
        if (s.label == label) return &s;
    return nullptr;
}

}  // namespace

TEST(RetimeEditor, ARectangleAndTrackGiveTheMasksOfRetimeSegmentAndACorrectionChangesFramesFromItsOwnOn) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string path = project(dir, json::array());
    test::Studio studio;
    ProjectView* view = test::openProject(studio, path);
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();

    // R on frame 0: a box around the disc (the demo's is at 16, 61, 64 × 64).
    QTest::keyClick(vp, Qt::Key_R);
    test::dragImage(vp, {{14, 59}, {50, 90}, {82, 127}});
    json objects = view->project()->root()["objects"];
    ASSERT_EQ(objects.size(), 1u);
    EXPECT_EQ(objects[0]["start_frame"], 0);
    const json rect = objects[0]["rect"];
    ASSERT_EQ(rect.size(), 4u);
    EXPECT_NEAR(rect[0].get<double>(), 14, 1.0);
    EXPECT_NEAR(rect[2].get<double>(), 68, 1.5);

    // Track (Ctrl+T) with the object selected: a job; then its strip covers every frame.
    view->session()->setSelection({app::editing::ItemRef{"object", 0}});
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    QTest::keyClick(vp, Qt::Key_T, Qt::ControlModifier);
    test::settle(*studio.window, 120000);
    test::settlePreview(view);
    const std::vector<Image> page = cachedMasks(path, 0);
    ASSERT_EQ(page.size(), 32u) << "the masks are in the project's cache";
    const auto* tracked = strip(view, QString::fromStdString(objects[0]["id"].get<std::string>()));
    ASSERT_NE(tracked, nullptr);
    for (int f = 0; f < 32; ++f) EXPECT_EQ(tracked->values[std::size_t(f)], 1.0f) << f;
    long area = 0;
    for (int y = 0; y < page[10].height(); ++y)
        for (int x = 0; x < page[10].width(); ++x) area += page[10].at<std::uint8_t>(x, y) > 127;
    EXPECT_GT(area, 2000) << "the disc (about 3200 px) is tracked to frame 10";

    // The command line's segmentation of the saved project makes the same masks.
    SilentProgress quiet;
    ASSERT_TRUE(retime::segmentCommand({path, "--force", "--quiet"}, quiet).ok());
    const std::vector<Image> cli = cachedMasks(path, 0);
    ASSERT_EQ(cli.size(), 32u);
    for (int f = 0; f < 32; ++f) EXPECT_TRUE(sameMask(page[std::size_t(f)], cli[std::size_t(f)])) << "frame " << f;
    const auto maskFile = [&](int f) {
        char b[32];
        std::snprintf(b, sizeof b, "%06d.png", f);
        return (projectCacheFolder(path) / retime::maskKind(objects[0]["id"].get<std::string>()) / b).string();
    };
    std::vector<ino_t> cliInodes;
    for (int f = 0; f < 32; ++f) cliInodes.push_back(inodeOf(maskFile(f)));

    // A correction on frame 10 (B: add a band beside the disc), tracked again.
    test::goToFrame(view, 10);
    view->session()->setSelection({app::editing::ItemRef{"object", 0}});
    QTest::keyClick(vp, Qt::Key_B);
    test::dragImage(vp, {{200, 20}, {230, 20}, {260, 20}});
    objects = view->project()->root()["objects"];
    ASSERT_EQ(objects[0]["corrections"].size(), 1u);
    EXPECT_EQ(objects[0]["corrections"][0]["frame"], 10);
    EXPECT_EQ(objects[0]["corrections"][0]["feed_back"], true);
    EXPECT_EQ(objects[0]["corrections"][0]["stroke"]["erase"], false);
    // Fed back, the stroke tracks the object again by itself, from frame 10 on: the frames
    // before are the older entry's files (hard links, the same inodes), not made again.
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    test::settle(*studio.window, 120000);
    const std::vector<Image> corrected = cachedMasks(path, 0);
    ASSERT_EQ(corrected.size(), 32u) << "the correction was tracked on";
    for (int f = 0; f < 32; ++f)
        if (f < 10) EXPECT_EQ(inodeOf(maskFile(f)), cliInodes[std::size_t(f)]) << "frame " << f << " was made again";
        else EXPECT_NE(inodeOf(maskFile(f)), cliInodes[std::size_t(f)]) << "frame " << f;
    for (int f = 0; f < 10; ++f) EXPECT_TRUE(sameMask(corrected[std::size_t(f)], page[std::size_t(f)])) << "frame " << f << " is before the correction";
    EXPECT_FALSE(sameMask(corrected[10], page[10])) << "frame 10 has the stroke";
    EXPECT_GT(corrected[10].at<std::uint8_t>(230, 20), 127);

    // Q on frame 20: a lasso (a key at 20) around a patch of background, also tracked again by
    // itself from its frame on.
    std::vector<ino_t> correctedInodes;
    for (int f = 0; f < 32; ++f) correctedInodes.push_back(inodeOf(maskFile(f)));
    test::goToFrame(view, 20);
    view->session()->setSelection({app::editing::ItemRef{"object", 0}});
    QTest::keyClick(vp, Qt::Key_Q);
    test::dragImage(vp, {{250, 140}, {290, 140}, {290, 170}, {250, 170}});
    objects = view->project()->root()["objects"];
    ASSERT_EQ(objects[0]["lassos"].size(), 1u) << objects[0].dump();
    EXPECT_EQ(objects[0]["lassos"][0]["keys"][0]["frame"], 20);
    test::settle(*studio.window, 120000);
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    const std::vector<Image> lassoed = cachedMasks(path, 0);
    ASSERT_EQ(lassoed.size(), 32u) << "the lasso was tracked on";
    for (int f = 0; f < 20; ++f) EXPECT_EQ(inodeOf(maskFile(f)), correctedInodes[std::size_t(f)]) << "frame " << f << " was made again";
    EXPECT_GT(lassoed[20].at<std::uint8_t>(270, 155), 127) << "the lasso's inside joins the mask on its frame";
    EXPECT_EQ(corrected[20].at<std::uint8_t>(270, 155), 0);
}

TEST(RetimeEditor, ATimeMapKeyDraggedUpSixFramesIsAShiftOfSixAndThePageFrameIsTheRender) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    const std::string path = project(dir, json::array({{{"id", "disc"}, {"rect", {16, 61, 64, 64}},
                                                         {"time_map", {{{"t", 0}, {"shift", 0}, {"speed", 1}}}}}}));
    test::Studio studio;
    ProjectView* view = test::openProject(studio, path);
    ASSERT_NE(view, nullptr);
    test::clickRow(view->outliner(), {"object", 0});
    auto* plot = view->inspector()->findChild<app::editors::TimeMapPlot*>("timeMapPlot");
    ASSERT_NE(plot, nullptr);
    plot->show();
    const QPointF key = plot->keyPoint(0);
    const QPointF up = plot->toWidget(0, 6);
    test::drag(plot, {key, (key + up) / 2, up});
    json keys = view->project()->root()["objects"][0]["time_map"];
    ASSERT_EQ(keys.size(), 1u);
    EXPECT_EQ(keys[0]["shift"], 6);
    EXPECT_EQ(keys[0]["speed"], 1);

    // The segment's handle dragged to half the slope.
    QTest::qWait(50);
    plot = view->inspector()->findChild<app::editors::TimeMapPlot*>("timeMapPlot");
    ASSERT_NE(plot, nullptr);
    const QPointF handle = plot->handlePoint(0);
    const QPointF frames = plot->toFrames(handle);
    const QPointF half = plot->toWidget(frames.x(), 6 + 0.5 * frames.x());
    test::drag(plot, {handle, (handle + half) / 2, half});
    keys = view->project()->root()["objects"][0]["time_map"];
    EXPECT_NEAR(keys[0]["speed"].get<double>(), 0.5, 0.03);
    EXPECT_EQ(keys[0]["shift"], 6);

    // The page's frame 10 is the command line's render of the saved file there.
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    test::goToFrame(view, 10);
    ASSERT_TRUE(view->viewport()->image(Viewport::B));
    test::renderSaved(path, dir.file("cli.####.exr"), FrameRange{10, 10});
    const Image cli = test::readLinear(dir.file("cli.0010.exr"));
    ASSERT_FALSE(cli.empty());
    EXPECT_LE(test::meanDifferenceRgb(view->viewport()->image(Viewport::B)->view(), cli.view()), 1.0 / 1024);
    view->grab().save(QString::fromStdString((test::artifactDir() / "retime-curve.png").string()));

    // Loop: from frame 20 on, the in–out range 4 … 9 again and again.
    test::goToFrame(view, 4);
    view->timeline()->setInMark();
    test::goToFrame(view, 9);
    view->timeline()->setOutMark();
    test::goToFrame(view, 20);
    auto* loop = view->inspector()->findChild<QPushButton*>("timemap-loop");
    ASSERT_NE(loop, nullptr);
    QTest::mouseClick(loop, Qt::LeftButton);
    const json looped = view->project()->root()["objects"][0]["time_map"];
    ASSERT_EQ(looped.size(), 3u) << looped.dump();
    auto d = retime::readRetimeDocument(view->project()->loaded());
    ASSERT_TRUE(d.ok());
    for (int t : {20, 22, 25, 26, 31})
        EXPECT_DOUBLE_EQ(retime::evaluateTimeMap(d->objects[0].timeMap, t), 4 + (t - 20) % 6) << "output frame " << t;
    EXPECT_DOUBLE_EQ(retime::evaluateTimeMap(d->objects[0].timeMap, 10), 6 + keys[0]["speed"].get<double>() * 10)
        << "before the loop: as it was";
    QTest::qWait(50);

    // Duplicate: a second disc that shares the first's masks and starts with its timing.
    view->session()->duplicate({"object", 0});
    const json copy = view->project()->root()["objects"][1];
    EXPECT_EQ(copy["id"], "disc-2");
    EXPECT_EQ(copy["source"], "disc");
    EXPECT_EQ(copy["time_map"], looped);
    EXPECT_FALSE(copy.contains("rect"));
    EXPECT_TRUE(retime::readRetimeDocument(view->project()->loaded()).ok()) << "a valid document";
}

TEST(RetimeEditor, TheHoleStripIsZeroWhereNothingMovedAndNonZeroWhereAFrozenObjectLeftItsPlace) {
    SKIP_WITHOUT_DISPLAY();
    DiscPage page(json::array(), 0);
    test::Studio& studio = page.studio;
    ProjectView* view = page.view;
    ASSERT_NE(view, nullptr);
    auto holes = [&] {
        // The survey runs on a thread of its own: wait until the strip has settled.
        std::vector<float> last;
        for (int waited = 0; waited < 20000; waited += 200) {
            QTest::qWait(200);
            view->strips()->refresh();
            const auto* s = strip(view, "Holes");
            if (s && s->values == last) return last;
            if (s) last = s->values;
        }
        return last;
    };
    std::vector<float> h = holes();
    ASSERT_EQ(h.size(), 32u);
    for (int f = 0; f < 32; ++f) EXPECT_EQ(h[std::size_t(f)], 0.0f) << "frame " << f << ": no edit, no hole";

    // Freeze the disc from frame 16: it stays there while its original moves on.
    test::clickRow(view->outliner(), {"object", 0});
    test::goToFrame(view, 16);
    auto* freeze = view->inspector()->findChild<QPushButton*>("timemap-freeze");
    ASSERT_NE(freeze, nullptr);
    QTest::mouseClick(freeze, Qt::LeftButton);
    test::settlePreview(view);
    EXPECT_EQ(view->project()->root()["objects"][0]["time_map"], json({{{"t", 16}, {"shift", 0}, {"speed", 0}}}));
    h = holes();
    ASSERT_EQ(h.size(), 32u);
    for (int f = 0; f <= 16; ++f) EXPECT_EQ(h[std::size_t(f)], 0.0f) << "frame " << f;
    for (int f = 18; f < 32; ++f) EXPECT_GT(h[std::size_t(f)], 0.0f) << "frame " << f << ": the disc moved on from where it is held";

    // The mismatch volume: the frames in 3D, the holes of the frames after the freeze in red,
    // the selected (held) disc in green.
    auto* volumeAction = studio.window->findChild<QAction*>("window-volume");
    ASSERT_NE(volumeAction, nullptr);
    volumeAction->setChecked(true);
    QWidget* volume = view->pageWindow("volume");
    ASSERT_NE(volume, nullptr);
    EXPECT_TRUE(volume->isVisible());
    int red = 0, green = 0;
    for (int waited = 0; waited < 10000 && (red < 200 || green < 200); waited += 300) {
        QTest::qWait(300);
        const QImage shot = volume->grab().toImage();
        red = green = 0;
        for (int y = 0; y < shot.height(); ++y)
            for (int x = 0; x < shot.width(); ++x) {
                const QColor c = shot.pixelColor(x, y);
                red += c.red() > 150 && c.green() < 80 && c.blue() < 80;
                green += c.green() > 130 && c.red() < 100 && c.blue() < 120;
            }
    }
    EXPECT_GT(red, 200) << "holes drawn";
    EXPECT_GT(green, 200) << "the selected object drawn";
    volume->grab().save(QString::fromStdString((test::artifactDir() / "retime-volume.png").string()));
    volumeAction->setChecked(false);
    EXPECT_FALSE(volume->isVisible());

    // The mismatch overlay of a frozen frame: holes red, the held disc green.
    auto* overlay = studio.window->findChild<QAction*>("overlay-mismatches");
    ASSERT_NE(overlay, nullptr);
    overlay->setChecked(true);
    test::goToFrame(view, 28);
    view->grab().save(QString::fromStdString((test::artifactDir() / "retime-mismatches.png").string()));

    // The early preview: the holes black; off again, the complete frame fills them.
    auto* quick = studio.window->findChild<QAction*>("quick-preview");
    ASSERT_NE(quick, nullptr);
    quick->setChecked(true);
    test::settlePreview(view);
    EXPECT_TRUE(view->lastPreview().startsWith("quick frame: early preview")) << view->lastPreview().toStdString();
    EngineScene engine(view->project()->loaded());  // the document as the page has it
    ASSERT_TRUE(engine.scene) << engine.error;
    retime::RetimeScene& scene = *engine.scene;
    SilentProgress quiet;
    auto c = scene.composite(28, quiet);
    ASSERT_TRUE(c.ok());
    int holePixels = 0, black = 0, filled = 0;
    FramePtr early = view->viewport()->image(Viewport::B);
    ASSERT_TRUE(early);
    for (int y = 0; y < c->mismatch.height(); ++y)
        for (int x = 0; x < c->mismatch.width(); ++x)
            if (c->mismatch.at<std::uint8_t>(x, y) > 127) {
                ++holePixels;
                black += sampleAsFloat(early->view(), x, y, 0) == 0.0f && sampleAsFloat(early->view(), x, y, 1) == 0.0f;
            }
    EXPECT_GT(holePixels, 500);
    EXPECT_EQ(black, holePixels) << "the early preview leaves every hole black";
    quick->setChecked(false);
    test::settlePreview(view);
    EXPECT_TRUE(view->lastPreview().startsWith("frame: complete")) << view->lastPreview().toStdString();
    FramePtr complete = view->viewport()->image(Viewport::B);
    for (int y = 0; y < c->mismatch.height(); ++y)
        for (int x = 0; x < c->mismatch.width(); ++x)
            if (c->mismatch.at<std::uint8_t>(x, y) > 127) filled += sampleAsFloat(complete->view(), x, y, 0) > 0.05f;
    EXPECT_GT(filled, holePixels * 9 / 10) << "the complete frame fills the holes";
}


TEST(RetimeEditor, APatchFillDrawnOnAHoleCopiesTheSourcePatchIntoIt) {
    SKIP_WITHOUT_DISPLAY();
    FrozenDiscPage page;
    ASSERT_NE(page.view, nullptr);
    test::Studio& studio = page.studio;
    ProjectView* view = page.view;
    Viewport* vp = view->viewport();
    const std::string& path = page.path;
    // Where the frame's hole is, as the engine finds it.
    EngineScene engine(view->project()->loaded());
    ASSERT_TRUE(engine.scene) << engine.error;
    SilentProgress quiet;
    auto c = engine.scene->composite(28, quiet);
    ASSERT_TRUE(c.ok());
    QRect hole;
    for (int y = 0; y < c->mismatch.height(); ++y)
        for (int x = 0; x < c->mismatch.width(); ++x)
            if (c->mismatch.at<std::uint8_t>(x, y) > 127) hole |= QRect(x, y, 1, 1);
    ASSERT_FALSE(hole.isEmpty());

    // C: a lasso around the hole; U: from it to the background above, on frame 2.
    QTest::keyClick(vp, Qt::Key_C);
    const QRectF around = QRectF(hole).adjusted(-4, -4, 4, 4);
    test::dragImage(vp, {around.topLeft(), around.topRight(), around.bottomRight(), around.bottomLeft()});
    json fills = view->project()->root()["fills"];
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(fills[0]["kind"], "patch");
    EXPECT_EQ(fills[0]["frame"], 28);
    ASSERT_EQ(fills[0]["region"].size(), 4u);
    view->session()->setSelection({app::editing::ItemRef{"fill", 0}});
    test::goToFrame(view, 2);
    QTest::keyClick(vp, Qt::Key_U);
    ASSERT_EQ(view->tools()->toolNamed(), "patch-source");
    const QPointF from = around.center(), to = from - QPointF(0, around.top() - 1);
    // While the mouse moves, the patch's outline follows it (yellow, over the source).
    const QPoint pressAt = test::spot(vp, from).widget, moveTo = test::spot(vp, to).widget;
    QTest::mousePress(vp, Qt::LeftButton, {}, pressAt);
    QMouseEvent move(QEvent::MouseMove, QPointF(moveTo), vp->mapToGlobal(QPointF(moveTo)), Qt::NoButton, Qt::LeftButton, {});
    QApplication::sendEvent(vp, &move);
    QTest::qWait(30);
    const QImage dragging = vp->grab().toImage();
    int yellow = 0;
    const QRect movedOutline = vp->imageToWidget(Viewport::A).mapRect(around.translated(to - from)).toAlignedRect().adjusted(-3, -3, 3, 3);
    for (int y = movedOutline.top(); y <= movedOutline.bottom(); ++y)
        for (int x = movedOutline.left(); x <= movedOutline.right(); ++x) {
            const QColor c = dragging.pixelColor(x, y);
            yellow += c.red() > 200 && c.green() > 180 && c.blue() < 140;
        }
    EXPECT_GT(yellow, 40) << "the patch's outline is drawn where it will copy from";
    QTest::mouseRelease(vp, Qt::LeftButton, {}, moveTo);
    fills = view->project()->root()["fills"];
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(fills[0]["src_frame"], 2);
    const int dx = fills[0]["offset"][0].get<int>(), dy = fills[0]["offset"][1].get<int>();
    EXPECT_NEAR(dy, -(around.top() - 1), 1.0);
    EXPECT_NEAR(dx, 0, 1.0);

    // Before the blend, R over the hole is the source patch, pixel for pixel.
    ASSERT_TRUE(view->project()->save(QString::fromStdString(path)).ok());
    EngineScene edited(view->project()->loaded());
    ASSERT_TRUE(edited.scene) << edited.error;
    auto placed = retime::placeFill(*edited.scene, edited.d->fills[0], 28, quiet);
    ASSERT_TRUE(placed.ok() && placed->has_value());
    auto r = retime::patchFill(*edited.scene, (*placed)->region.view(), 2, {float(dx), float(dy)}, edited.d->fills[0].valid, -1, quiet);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto source = edited.clip->frame(2);
    ASSERT_TRUE(source.ok());
    int compared = 0;
    for (int y = hole.top(); y <= hole.bottom(); ++y)
        for (int x = hole.left(); x <= hole.right(); ++x) {
            if (c->mismatch.at<std::uint8_t>(x, y) <= 127 || r->filled.at<std::uint8_t>(x, y) <= 127) continue;
            for (int ch = 0; ch < 3; ++ch)
                ASSERT_EQ(sampleAsFloat(r->content.view(), x, y, ch), sampleAsFloat((*source)->view(), x + dx, y + dy, ch))
                    << x << "," << y;
            ++compared;
        }
    EXPECT_GT(compared, 500) << "the hole is filled";
    // And the page shows the filled frame: no black hole left at frame 28.
    test::goToFrame(view, 28);
    auto* sources = studio.window->findChild<QAction*>("overlay-fill-sources");
    ASSERT_NE(sources, nullptr);
    view->session()->setSelection({app::editing::ItemRef{"fill", 0}});
    view->grab().save(QString::fromStdString((test::artifactDir() / "retime-patch.png").string()));

    // N: an anchor pair from the hole's centre to the background above, a new anchor fill; a
    // second pair goes into it while it is selected.
    QTest::keyClick(vp, Qt::Key_N);
    ASSERT_EQ(view->tools()->toolNamed(), "anchor");
    view->session()->setSelection({});
    const QPointF dst = around.center(), src = dst - QPointF(0, 50);
    test::dragImage(vp, {dst, (dst + src) / 2, src});
    fills = view->project()->root()["fills"];
    ASSERT_EQ(fills.size(), 2u);
    EXPECT_EQ(fills[1]["kind"], "anchors");
    EXPECT_EQ(fills[1]["frame"], 28);
    ASSERT_EQ(fills[1]["anchors"].size(), 1u);
    EXPECT_NEAR(fills[1]["anchors"][0]["dst"][1].get<double>(), test::spot(vp, dst).image.y(), 1e-3);
    EXPECT_NEAR(fills[1]["anchors"][0]["src"][1].get<double>(), test::spot(vp, src).image.y(), 1e-3);
    EXPECT_EQ(fills[1]["anchors"][0]["src_frame"], 28);
    test::dragImage(vp, {dst + QPointF(10, 0), src + QPointF(10, 0)});
    fills = view->project()->root()["fills"];
    ASSERT_EQ(fills.size(), 2u);
    EXPECT_EQ(fills[1]["anchors"].size(), 2u);
    EXPECT_TRUE(retime::readRetimeDocument(view->project()->loaded()).ok());
    test::settlePreview(view);
    EXPECT_TRUE(view->lastPreview().startsWith("frame: complete")) << view->lastPreview().toStdString();
}


TEST(RetimeEditor, DraggingAnObjectAlongItsMotionMovesItInTime) {
    SKIP_WITHOUT_DISPLAY();
    DiscPage page(json::array(), 10);
    ProjectView* view = page.view;
    ASSERT_NE(view, nullptr);
    Viewport* vp = view->viewport();
    // The disc's place and motion at frame 10, as the engine measures them.
    EngineScene engine(view->project()->loaded());  // the document as the page has it
    ASSERT_TRUE(engine.scene) << engine.error;
    retime::RetimeScene& scene = *engine.scene;
    SilentProgress quiet;
    auto v = retime::objectMotion(scene, 0, 10, quiet);
    ASSERT_TRUE(v.ok());
    ASSERT_GT(std::hypot(v->x, v->y), 1.0) << "the disc moves";
    auto m = engine.masks->mask(0, 10);
    ASSERT_TRUE(m.ok());
    double cx = 0, cy = 0, n = 0;
    for (int y = 0; y < (*m)->height(); ++y)
        for (int x = 0; x < (*m)->width(); ++x)
            if ((*m)->at<std::uint8_t>(x, y) > 127) cx += x, cy += y, ++n;
    ASSERT_GT(n, 0);
    const QPointF centre(cx / n, cy / n), along(5 * v->x, 5 * v->y);

    // D: five frames' worth of its own motion forward.
    QTest::keyClick(vp, Qt::Key_D);
    ASSERT_EQ(view->tools()->toolNamed(), "retime-drag");
    test::dragImage(vp, {centre, centre + along / 2, centre + along});
    const json keys = view->project()->root()["objects"][0]["time_map"];
    ASSERT_EQ(keys.size(), 1u) << keys.dump();
    EXPECT_EQ(keys[0]["t"], 10);
    EXPECT_NEAR(keys[0]["shift"].get<double>(), 5.0, 0.3);
    EXPECT_NEAR(keys[0]["speed"].get<double>(), 1.0, 1e-9);
    // A drag across its motion is refused and changes nothing.
    const QPointF across(-v->y * 5, v->x * 5);
    test::dragImage(vp, {centre, centre + across});
    EXPECT_EQ(view->project()->root()["objects"][0]["time_map"], keys);

    // Alt+drag with the select tool does the same, and the preview follows the mouse: half way,
    // the page renders the key the drag would set while the document is unchanged. The disc is
    // now shown five frames on (input frame 15): the drag starts there and goes back.
    QTest::keyClick(vp, Qt::Key_Escape);
    QTest::keyClick(vp, Qt::Key_V);
    ASSERT_EQ(view->tools()->toolNamed(), "select");
    const test::Spot from = test::spot(vp, centre + along), half = test::spot(vp, centre + along / 2), to = test::spot(vp, centre);
    auto v15 = retime::objectMotion(scene, 0, 15, quiet);
    ASSERT_TRUE(v15.ok());
    const auto framesAlong = [&](const test::Spot& a, const test::Spot& b) {  // the engine's k
        const QPointF d = b.image - a.image;
        return (d.x() * v15->x + d.y() * v15->y) / (v15->x * v15->x + v15->y * v15->y);
    };
    const double shift0 = keys[0]["shift"].get<double>();
    const double shiftHalf = shift0 + framesAlong(from, half), shiftEnd = shift0 + framesAlong(from, to);
    EXPECT_NEAR(shiftHalf, 2.5, 0.5);
    QTest::mousePress(vp, Qt::LeftButton, Qt::AltModifier, from.widget);
    for (const QPoint& at : {from.widget + (half.widget - from.widget) / 2, half.widget}) {
        QMouseEvent move(QEvent::MouseMove, at, vp->mapToGlobal(at), Qt::NoButton, Qt::LeftButton, Qt::AltModifier);
        QApplication::sendEvent(vp, &move);
    }
    const json live = view->previewRoot()["objects"][0]["time_map"];
    ASSERT_EQ(live.size(), 1u) << live.dump();
    EXPECT_NEAR(live[0]["shift"].get<double>(), shiftHalf, 0.01) << "the key as the drag would set it";
    EXPECT_EQ(view->project()->root()["objects"][0]["time_map"], keys) << "the document waits for the release";
    test::settlePreview(view);
    QTest::mouseRelease(vp, Qt::LeftButton, Qt::AltModifier, to.widget);
    const json moved = view->project()->root()["objects"][0]["time_map"];
    ASSERT_EQ(moved.size(), 1u) << moved.dump();
    EXPECT_NEAR(moved[0]["shift"].get<double>(), shiftEnd, 0.01) << "back along the path from the key's five";
    EXPECT_NEAR(shiftEnd, 0.0, 0.6);
    EXPECT_EQ(view->tools()->toolNamed(), "select") << "the select tool is back after the drag";
    EXPECT_EQ(view->previewRoot()["objects"][0]["time_map"], moved);
}


TEST(RetimeEditor, AnObjectGetsItsOwnShutterAsABarGraphFromTheInspector) {
    SKIP_WITHOUT_DISPLAY();
    DiscPage page(json::array(), 10);
    ProjectView* view = page.view;
    ASSERT_NE(view, nullptr);
    test::clickRow(view->outliner(), {"object", 0});
    auto* add = view->inspector()->findChild<QPushButton*>("action-object-shutter");
    ASSERT_NE(add, nullptr);
    EXPECT_EQ(add->text(), "Add a shutter");
    QTest::mouseClick(add, Qt::LeftButton);
    QTest::qWait(50);
    EXPECT_EQ(view->project()->root()["objects"][0]["shutter"]["weights"], json::array({1.0, 1.0, 1.0}));
    // The weights are a bar graph with the shutter library's presets; the button now removes it.
    auto* bars = view->inspector()->findChild<app::editing::BarGraphEditor*>();
    ASSERT_NE(bars, nullptr) << "the weights show as bars";
    EXPECT_EQ(bars->values().size(), 3u);
    auto* remove = view->inspector()->findChild<QPushButton*>("action-object-shutter");
    ASSERT_NE(remove, nullptr);
    EXPECT_EQ(remove->text(), "Remove its shutter");
    QTest::mouseClick(remove, Qt::LeftButton);
    QTest::qWait(50);
    EXPECT_TRUE(view->project()->root()["objects"][0]["shutter"]["weights"].empty());
    // One undo step each.
    view->project()->undoStack()->undo();
    EXPECT_EQ(view->project()->root()["objects"][0]["shutter"]["weights"].size(), 3u) << "undo brings it back";
}

TEST(RetimeEditor, AClickOnAHoleWithTheTemporalFillOutlinesThatHole) {
    SKIP_WITHOUT_DISPLAY();
    FrozenDiscPage page;
    ASSERT_NE(page.view, nullptr);
    ProjectView* view = page.view;
    Viewport* vp = view->viewport();
    EngineScene engine(view->project()->loaded());  // the document as the page has it
    ASSERT_TRUE(engine.scene) << engine.error;
    retime::RetimeScene& scene = *engine.scene;
    SilentProgress quiet;
    auto c = scene.composite(28, quiet);
    ASSERT_TRUE(c.ok());
    QRect hole;
    QPoint inside;
    for (int y = 0; y < c->mismatch.height(); ++y)
        for (int x = 0; x < c->mismatch.width(); ++x)
            if (c->mismatch.at<std::uint8_t>(x, y) > 127) hole |= QRect(x, y, 1, 1);
    ASSERT_FALSE(hole.isEmpty());
    inside = hole.center();
    while (c->mismatch.at<std::uint8_t>(inside.x(), inside.y()) <= 127 && inside.x() < hole.right()) inside.rx()++;

    // G, then a click on the hole: a temporal fill whose region outlines it.
    QTest::keyClick(vp, Qt::Key_G);
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, QPointF(inside) + QPointF(0.5, 0.5)).widget);
    const json fills = view->project()->root()["fills"];
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(fills[0]["kind"], "temporal");
    EXPECT_EQ(fills[0]["frame"], 28);
    QRectF outline;
    for (const json& q : fills[0]["region"]) outline |= QRectF(q[0].get<double>(), q[1].get<double>(), 0.001, 0.001);
    EXPECT_NEAR(outline.left(), hole.left() - 2, 1.5);
    EXPECT_NEAR(outline.right(), hole.right() + 2, 1.5);
    EXPECT_NEAR(outline.top(), hole.top() - 2, 1.5);
    EXPECT_NEAR(outline.bottom(), hole.bottom() + 2, 1.5);
    // A click where there is no hole changes nothing.
    QTest::mouseClick(vp, Qt::LeftButton, {}, test::spot(vp, QPointF(5, 5)).widget);
    EXPECT_EQ(view->project()->root()["fills"].size(), 1u);
}

}  // namespace tl
