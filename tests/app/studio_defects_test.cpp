// Defects found trying the studio as a new user would, each pinned: Render to File proposes the
// movie format for a clip, Ctrl+Shift+S is Save As, an untitled project keeps its derived data in
// the user's cache folder (and takes it along when saved), a relative media path typed into an
// untitled project survives a restart from another folder, and the photo page speaks of photos.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QDir>
#include <QLabel>
#include <QMenuBar>
#include <QStandardPaths>
#include <QTest>
#include <QUndoStack>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "app/commands/set_field.h"
#include "app/job.h"
#include "app/main_window.h"
#include "app/mode_page.h"
#include "app/modes.h"
#include "app/preferences.h"
#include "app/project.h"
#include "app/project_view.h"
#include "app_test.h"
#include "studio_support.h"
#include "core/cache/disk_cache.h"
#include "core/document/document.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "support/test_support.h"

namespace tl {

namespace fs = std::filesystem;
using app::MainWindow;
using app::ProjectView;
using test::Studio;

/// The light-painting capture a test prepares may take a while.
static void settle(app::MainWindow& w) { test::settle(w, 120000); }

namespace {

constexpr int kW = 96, kH = 64;

/// An 8-bit RGB frame that changes with `f`.
Image frameOf(int f) {
    Image img(kW, kH, 3, PixelType::U8);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            img.at<std::uint8_t>(x, y, 0) = std::uint8_t(x * 255 / kW);
            img.at<std::uint8_t>(x, y, 1) = std::uint8_t(y * 255 / kH);
            img.at<std::uint8_t>(x, y, 2) = std::uint8_t((f * 23) % 256);
        }
    return img;
}

void writeSequence(const fs::path& dir, int frames) {
    for (int f = 0; f < frames; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "seq.%04d.png", f);
        ASSERT_TRUE(writeImage((dir / name).string(), frameOf(f)).ok());
    }
}


/// The working directory for a scope (the folder the studio "was started from").
struct WorkingDirectory {
    QString before = QDir::currentPath();
    explicit WorkingDirectory(const fs::path& dir) { EXPECT_TRUE(QDir::setCurrent(QString::fromStdString(dir.string()))); }
    ~WorkingDirectory() { QDir::setCurrent(before); }
};

std::set<std::string> namesIn(const fs::path& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
    return out;
}

}  // namespace

TEST(StudioDefects, RenderToFileProposesTheMovieFormatForAClipAndWritesAMovie) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSequence(dir.path(), 12);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix",
                             {{"input", {{"path", "seq.####.png"}, {"color_space", "srgb"}}}, {"window", 4}, {"step", 1}})
                    .ok());
    ASSERT_TRUE(writeImage(dir.file("photo.png"), frameOf(0)).ok());
    app::Preferences prefs;
    prefs.movieFormat = "mkv";
    prefs.stillFormat = "exr";
    prefs.save();

    Studio s;
    QAction* render = s.action("Render to &File…");
    ASSERT_NE(render, nullptr);
    ProjectView* clip = s.window->openFile(QString::fromStdString(dir.file("mix.json")));
    ASSERT_NE(clip, nullptr) << s.errors.join("; ").toStdString();
    settle(*s.window);
    s.saveAnswer = [](const QString& proposed) { return proposed; };  // the user takes the name offered
    render->trigger();
    ASSERT_EQ(s.saveAsked.size(), 1);
    EXPECT_EQ(s.saveAsked[0].title, "Render to File");
    EXPECT_EQ(s.saveAsked[0].proposed, QString::fromStdString(dir.file("mix.mkv")))
        << "a clip project renders a movie, in the movie format preference";
    EXPECT_TRUE(s.saveAsked[0].filter.startsWith("Movies")) << s.saveAsked[0].filter.toStdString();
    settle(*s.window);
    EXPECT_TRUE(s.errors.isEmpty()) << s.errors.join("; ").toStdString();
    auto movie = openFrameSource(dir.file("mix.mkv"));
    ASSERT_TRUE(movie.ok()) << movie.error().message;
    EXPECT_GT((*movie)->info().frameCount, 1) << "a movie, not a single still";

    // A photo project still proposes the still format.
    s.saveAnswer = [](const QString&) { return QString(); };
    ProjectView* photo = s.window->openFile(QString::fromStdString(dir.file("photo.png")));
    ASSERT_NE(photo, nullptr);
    settle(*s.window);
    render->trigger();
    ASSERT_EQ(s.saveAsked.size(), 2);
    EXPECT_TRUE(s.saveAsked[1].proposed.endsWith("/render.exr")) << s.saveAsked[1].proposed.toStdString();
    app::Preferences{}.save();
}

TEST(StudioDefects, RenderToFileNeverReplacesTheProjectsInput) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("photo.png"), frameOf(0)).ok());
    ASSERT_TRUE(saveDocument(dir.file("blur.json"), "motionblur", {{"photo", {{"path", "photo.png"}}}}).ok());
    auto readBytes = [](const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string before = readBytes(dir.file("photo.png"));
    Studio s;
    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("blur.json")));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    settle(*s.window);
    // The user picks the photo itself as the render's file.
    s.saveAnswer = [&](const QString&) { return QString::fromStdString(dir.file("photo.png")); };
    s.action("Render to &File…")->trigger();
    settle(*s.window);
    ASSERT_EQ(s.errors.size(), 1);
    EXPECT_TRUE(s.errors[0].contains("photo.png")) << s.errors[0].toStdString();
    EXPECT_EQ(readBytes(dir.file("photo.png")), before) << "the photo is untouched";
}

TEST(StudioDefects, CtrlShiftSIsSaveAs) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    writeSequence(dir.path(), 8);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix",
                             {{"input", {{"path", "seq.####.png"}, {"color_space", "srgb"}}}, {"window", 4}, {"step", 1}})
                    .ok());
    Studio s;
    QAction* saveAs = s.action("Save &As…");
    ASSERT_NE(saveAs, nullptr);
    EXPECT_EQ(saveAs->shortcut(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S))
        << "the menu shows " << saveAs->shortcut().toString().toStdString();
    // The other keys docs/studio.md promises for the File and Edit menus.
    const std::pair<const char*, QKeySequence> documented[] = {
        {"&Open…", QKeySequence("Ctrl+O")}, {"&Save", QKeySequence("Ctrl+S")}, {"&Close", QKeySequence("Ctrl+W")},
        {"Render to &File…", QKeySequence("Ctrl+Shift+R")}};
    for (const auto& [text, key] : documented) {
        QAction* a = s.action(text);
        ASSERT_NE(a, nullptr) << text;
        EXPECT_TRUE(a->shortcuts().contains(key)) << text << " has " << a->shortcut().toString().toStdString();
    }

    ProjectView* v = s.window->openFile(QString::fromStdString(dir.file("mix.json")));
    ASSERT_NE(v, nullptr);
    settle(*s.window);
    const QString copy = QString::fromStdString(dir.file("copy.json"));
    s.saveAnswer = [copy](const QString&) { return copy; };
    // Opening the project's viewer loses the activation Xvfb (no window manager) had: give it back.
    QApplication::setActiveWindow(s.window.get());
    ASSERT_EQ(QApplication::activeWindow(), s.window.get());
    QTest::keyClick(s.window.get(), Qt::Key_S, Qt::ControlModifier | Qt::ShiftModifier);
    ASSERT_EQ(s.saveAsked.size(), 1) << "Ctrl+Shift+S asks where to save";
    EXPECT_EQ(s.saveAsked[0].title, "Save As");
    EXPECT_EQ(s.saveAsked[0].proposed, QString::fromStdString(dir.file("mix.json")));
    EXPECT_EQ(v->project()->path(), copy);
    EXPECT_TRUE(fs::exists(dir.file("copy.json")));
    settle(*s.window);
}

TEST(StudioDefects, AnUntitledProjectKeepsItsCacheInTheUserCacheFolderAndTakesItAlongWhenSaved) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    fs::create_directories(dir.path() / "started-here");
    fs::create_directories(dir.path() / "saved");
    lightpaint::SampleCaptureParams cp;
    cp.width = 160;
    cp.height = 90;
    cp.passFrames = 30;
    cp.heightPx = 60.0f;
    const std::string capture = dir.file("capture.mkv");
    ASSERT_TRUE(lightpaint::writeSampleCapture(cp, capture).ok());

    WorkingDirectory cwd(dir.path() / "started-here");
    Studio s;
    ProjectView* v = s.window->newProject("lightpaint", QString::fromStdString(capture));
    ASSERT_NE(v, nullptr) << s.errors.join("; ").toStdString();
    app::Project* p = v->project();
    const QString data = p->untitledDataFolder();
    const QString userCache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation);
    EXPECT_TRUE(data.startsWith(userCache + "/untitled/")) << data.toStdString();
    EXPECT_EQ(QString::fromStdString(p->loaded().folder.string()), data);
    settle(*s.window);  // the preview prepares the capture

    EXPECT_TRUE(namesIn(dir.path() / "started-here").empty())
        << "nothing is written into the folder the studio was started from: " << *namesIn(dir.path() / "started-here").begin();
    const fs::path untitledCache = documentCacheFolder(p->loaded());
    EXPECT_EQ(untitledCache.parent_path(), fs::path(data.toStdString()));
    ASSERT_TRUE(fs::exists(untitledCache / "lightpaint-capture" / "manifest.json")) << "the preparation lies in " << data.toStdString();

    // The first save: the project's folder is the saved file's, and the preparation came along.
    const std::string saved = (dir.path() / "saved" / "painting.json").string();
    ASSERT_TRUE(s.window->save(v, QString::fromStdString(saved)));
    EXPECT_EQ(p->loaded().folder, fs::path(saved).parent_path());
    auto doc = p->loaded();
    auto d = lightpaint::readLightpaintDocument(doc);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_TRUE(findCacheEntry(projectCacheFolder(saved), "lightpaint-capture", lightpaint::captureCacheKey(doc, *d)))
        << "the saved project finds its capture prepared";

    // Closing removes the untitled folder; the saved project keeps its cache.
    ASSERT_TRUE(s.window->closeProject(v));
    settle(*s.window);
    EXPECT_FALSE(QFileInfo::exists(data)) << data.toStdString();
    EXPECT_TRUE(fs::exists(projectCacheFolder(saved) / "lightpaint-capture" / "manifest.json"));

    // An untitled project discarded on close leaves nothing in the user's cache either.
    ASSERT_TRUE(writeImage(dir.file("photo.png"), frameOf(1)).ok());
    ProjectView* photo = s.window->newProject("motionblur", QString::fromStdString(dir.file("photo.png")));
    ASSERT_NE(photo, nullptr);
    settle(*s.window);
    const QString photoData = photo->project()->untitledDataFolder();
    ASSERT_TRUE(QDir().mkpath(photoData + "/Untitled.cache/some-kind"));  // derived data, whatever the engine made
    photo->project()->undoStack()->push(new app::SetFieldCommand(photo->project(), "/edge_grow_px", {}, 2));
    ASSERT_TRUE(photo->project()->isModified());
    ASSERT_TRUE(s.window->closeProject(photo));  // the prompt answers Discard
    settle(*s.window);
    EXPECT_FALSE(QFileInfo::exists(photoData)) << photoData.toStdString();
    EXPECT_TRUE(namesIn(dir.path() / "started-here").empty());
}

TEST(StudioDefects, ARelativeMediaPathTypedIntoAnUntitledProjectSurvivesARestartElsewhere) {
    SKIP_WITHOUT_DISPLAY();
    test::ScratchDir dir;
    fs::create_directories(dir.path() / "first" / "media");
    fs::create_directories(dir.path() / "second");
    ASSERT_TRUE(writeImage(dir.file("first/photo.png"), frameOf(2)).ok());
    ASSERT_TRUE(writeImage(dir.file("first/media/other.png"), frameOf(3)).ok());
    const QString other = QString::fromStdString((dir.path() / "first" / "media" / "other.png").string());
    QString name;
    {
        WorkingDirectory cwd(dir.path() / "first");
        Studio s;
        ProjectView* v = s.window->newProject("motionblur", QString::fromStdString(dir.file("first/photo.png")));
        ASSERT_NE(v, nullptr);
        settle(*s.window);
        app::Project* p = v->project();
        name = p->displayName();
        const std::string pointer = p->inputPointer() + "/path";
        // Typed into the properties: a path relative to where the studio runs.
        p->undoStack()->push(new app::SetFieldCommand(p, pointer, p->value(pointer), "media/other.png"));
        EXPECT_EQ(QString::fromStdString(p->value(pointer).get<std::string>()), other) << "stored absolute";
        EXPECT_EQ(p->inputPath(), other);
        // Every string under a key "path", also inside an object set at once.
        p->setValue("/masks", nlohmann::json::array({{{"mask", {{"path", "media/other.png"}}}}}));
        EXPECT_EQ(QString::fromStdString(p->value("/masks/0/mask/path").get<std::string>()), other);
        p->setValue("/masks", nullptr);
        settle(*s.window);
        s.window->autosaveNow();
        // A crash: the window goes without closing, and the autosave stays.
        s.window.reset();
    }
    {
        WorkingDirectory cwd(dir.path() / "second");
        Studio s;  // offers the untitled autosave back at start
        QTest::qWait(50);
        ProjectView* recovered = nullptr;
        for (ProjectView* v : s.window->page("motionblur")->views())
            if (v->project()->displayName() == name) recovered = v;
        ASSERT_NE(recovered, nullptr) << "the untitled project " << name.toStdString() << " is recovered under its own name; offers: "
                                      << s.recoverOffers.join(", ").toStdString();
        EXPECT_EQ(recovered->project()->inputPath(), other);
        EXPECT_NE(recovered->source(), nullptr) << recovered->inputError().toStdString();
        settle(*s.window);
        // A saved project keeps relative paths relative (to its own folder).
        ASSERT_TRUE(s.window->save(recovered, QString::fromStdString(dir.file("first/shot.json"))));
        const std::string pointer = recovered->project()->inputPointer() + "/path";
        recovered->project()->setValue(pointer, "media/other.png");
        EXPECT_EQ(recovered->project()->value(pointer), "media/other.png");
        EXPECT_EQ(recovered->project()->inputPath(), other);
        settle(*s.window);
    }
}

TEST(StudioDefects, ThePhotoPageSpeaksOfPhotosOnly) {
    SKIP_WITHOUT_DISPLAY();
    Studio s;
    for (const app::StudioMode& m : app::studioModes()) {
        auto* summary = s.window->page(m.id)->findChild<QLabel*>("emptySummary");
        ASSERT_NE(summary, nullptr) << m.id.toStdString();
        const QString text = summary->text();
        if (m.video) {
            EXPECT_TRUE(text.contains("clip") && text.contains("image sequence")) << text.toStdString();
        } else {
            EXPECT_TRUE(text.contains("photo")) << text.toStdString();
            EXPECT_FALSE(text.contains("sequence") || text.contains("clip")) << m.id.toStdString() << ": " << text.toStdString();
        }
    }
}

}  // namespace tl
