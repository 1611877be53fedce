// The capture's cache key and where a preparation is found: the key is made of the videos (the
// resolved files, their size and modification time) and the preparation parameters, nothing of
// the project file; a second project beside the first (a Save As copy) adopts the first one's
// preparation instead of preparing again.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "core/cache/disk_cache.h"
#include "core/document/document.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "support/test_support.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

namespace {

/// Counts the progress steps: a preparation reports many, a cache hit none.
class CountingProgress : public Progress {
public:
    int steps = 0;
    std::set<std::string> stages;

protected:
    void show(const std::string& stage, double) override {
        ++steps;
        stages.insert(stage);
    }
};

nlohmann::json captureFields(const std::string& videoPath, int ambientFrames = -1) {
    nlohmann::json capture = {{"videos", {{{"path", videoPath}, {"color_space", "gamma2.2"}}}}};
    if (ambientFrames >= 0) capture["prepare"] = {{"ambient_frames", ambientFrames}};
    return {{"capture", capture}};
}

struct Opened {
    LoadedDocument doc;
    LightpaintDocument d;
};

Opened openProject(const std::string& path) {
    auto doc = loadDocument(path);
    EXPECT_TRUE(doc.ok()) << (doc ? "" : doc.error().message);
    auto d = readLightpaintDocument(*doc);
    EXPECT_TRUE(d.ok()) << (d ? "" : d.error().message);
    return {*doc, *d};
}

std::string keyOf(const std::string& project) {
    Opened p = openProject(project);
    return captureCacheKey(p.doc, p.d).hex();
}

/// A small capture video (160x90), written once per test program.
const std::string& smallCapture() {
    static tl::test::ScratchDir* dir = new tl::test::ScratchDir();
    static const std::string video = [] {
        SampleCaptureParams p;
        p.width = 160;
        p.height = 90;
        p.passFrames = 30;
        p.heightPx = 60.0f;
        const std::string v = dir->file("capture.mkv");
        EXPECT_TRUE(writeSampleCapture(p, v).ok());
        return v;
    }();
    return video;
}

}  // namespace

TEST(CaptureCacheKey, IsTheSameForEveryProjectOnTheSameVideoWhereverItIs) {
    tl::test::ScratchDir dir;
    fs::create_directories(dir.path() / "media");
    fs::create_directories(dir.path() / "a" / "deep");
    fs::create_directories(dir.path() / "b");
    std::ofstream(dir.path() / "media" / "capture.mkv") << "stands in for a video: the key reads only its identity";
    const std::string video = (dir.path() / "media" / "capture.mkv").string();
    fs::create_symlink(video, dir.path() / "b" / "link.mkv");

    ASSERT_TRUE(saveDocument(dir.file("shot.json"), "lightpaint", captureFields("media/capture.mkv")).ok());
    ASSERT_TRUE(saveDocument(dir.file("a/deep/copy.json"), "lightpaint", captureFields("../../media/capture.mkv")).ok());
    ASSERT_TRUE(saveDocument(dir.file("b/absolute.json"), "lightpaint", captureFields(video)).ok());
    ASSERT_TRUE(saveDocument(dir.file("b/through-a-link.json"), "lightpaint", captureFields("link.mkv")).ok());
    ASSERT_TRUE(saveDocument(dir.file("a/dotted.json"), "lightpaint", captureFields("deep/../../media/./capture.mkv")).ok());
    const std::string key = keyOf(dir.file("shot.json"));
    EXPECT_EQ(keyOf(dir.file("a/deep/copy.json")), key) << "another folder, a relative path";
    EXPECT_EQ(keyOf(dir.file("b/absolute.json")), key) << "an absolute path";
    EXPECT_EQ(keyOf(dir.file("b/through-a-link.json")), key) << "a symbolic link to the same file";
    EXPECT_EQ(keyOf(dir.file("a/dotted.json")), key) << "a path with .. and .";
    // The same file name in a project of another name: the project file is no input.
    ASSERT_TRUE(saveDocument(dir.file("renamed.json"), "lightpaint", captureFields("media/capture.mkv")).ok());
    EXPECT_EQ(keyOf(dir.file("renamed.json")), key);
}

TEST(CaptureCacheKey, ChangesWithThePreparationParametersAndTheVideosContent) {
    tl::test::ScratchDir dir;
    std::ofstream(dir.file("capture.mkv")) << "version one";
    ASSERT_TRUE(saveDocument(dir.file("shot.json"), "lightpaint", captureFields("capture.mkv")).ok());
    ASSERT_TRUE(saveDocument(dir.file("other.json"), "lightpaint", captureFields("capture.mkv", 3)).ok());
    const std::string key = keyOf(dir.file("shot.json"));
    EXPECT_NE(keyOf(dir.file("other.json")), key) << "another preparation parameter";
    std::ofstream(dir.file("capture.mkv")) << "version two, longer";
    EXPECT_NE(keyOf(dir.file("shot.json")), key) << "the video was replaced";
}

TEST(CaptureCache, ASaveAsCopyInTheSameFolderReusesThePreparation) {
    tl::test::ScratchDir dir;
    fs::copy_file(smallCapture(), dir.file("capture.mkv"));
    const nlohmann::json fields = captureFields("capture.mkv");
    ASSERT_TRUE(saveDocument(dir.file("shot.json"), "lightpaint", fields).ok());
    {
        Opened p = openProject(dir.file("shot.json"));
        CountingProgress progress;
        auto b = captureFor(p.doc, p.d, false, progress);
        ASSERT_TRUE(b.ok()) << b.error().message;
        EXPECT_GT(progress.steps, 0) << "the first project prepares its capture";
    }
    const fs::path original = projectCacheFolder(dir.file("shot.json")) / "lightpaint-capture";
    ASSERT_TRUE(fs::exists(original / "manifest.json"));

    // Save As in the same folder: the same document under another name.
    ASSERT_TRUE(saveDocument(dir.file("shot copy.json"), "lightpaint", fields).ok());
    Opened copy = openProject(dir.file("shot copy.json"));
    CountingProgress progress;
    auto b = captureFor(copy.doc, copy.d, /*noPrepare=*/true, progress);
    ASSERT_TRUE(b.ok()) << "the copy must find the preparation, not need it again: " << b.error().message;
    EXPECT_EQ(progress.steps, 0) << "nothing was prepared";
    // It is the copy's own entry now, made of hard links (no second 84 MB), and survives the
    // original's cache being deleted.
    const fs::path adopted = projectCacheFolder(dir.file("shot copy.json")) / "lightpaint-capture";
    ASSERT_TRUE(fs::exists(adopted / "manifest.json"));
    EXPECT_TRUE(fs::equivalent(adopted / "bundle.json", original / "bundle.json")) << "a hard link, not a copy";
    fs::remove_all(projectCacheFolder(dir.file("shot.json")));
    auto again = captureFor(copy.doc, copy.d, true, progress);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_EQ(progress.steps, 0);
    EXPECT_EQ((*again)->width(), 160);
}

TEST(CaptureCache, AnotherPreparationBesideIsNotTaken) {
    tl::test::ScratchDir dir;
    fs::copy_file(smallCapture(), dir.file("capture.mkv"));
    ASSERT_TRUE(saveDocument(dir.file("shot.json"), "lightpaint", captureFields("capture.mkv")).ok());
    {
        Opened p = openProject(dir.file("shot.json"));
        SilentProgress progress;
        ASSERT_TRUE(captureFor(p.doc, p.d, false, progress).ok());
    }
    // Other preparation parameters: the neighbour's entry has another key.
    ASSERT_TRUE(saveDocument(dir.file("other.json"), "lightpaint", captureFields("capture.mkv", 4)).ok());
    Opened other = openProject(dir.file("other.json"));
    SilentProgress progress;
    auto b = captureFor(other.doc, other.d, true, progress);
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.error().message.find("not prepared"), std::string::npos) << b.error().message;
    EXPECT_FALSE(fs::exists(projectCacheFolder(dir.file("other.json")) / "lightpaint-capture"));
}

TEST(CaptureCache, ADocumentKnownByANameKeepsItsCacheInItsFolder) {
    // The studio's untitled projects: a name for a path, a folder of their own.
    tl::test::ScratchDir dir;
    LoadedDocument doc;
    doc.path = "Untitled 1a2b3c4d";
    doc.folder = dir.path() / "untitled" / "1a2b3c4d";
    EXPECT_EQ(documentCacheFolder(doc), doc.folder / "Untitled 1a2b3c4d.cache");
    // A document read from a file: beside it, however its path was given.
    auto loaded = parseDocument(R"({"timelight": 1, "mode": "lightpaint"})", dir.file("shot.json"));
    ASSERT_TRUE(loaded.ok());
    EXPECT_EQ(documentCacheFolder(*loaded), projectCacheFolder(dir.file("shot.json")));
}

}  // namespace tl::lightpaint
