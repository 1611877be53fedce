// Cache entries shared between projects: an entry with the same key is the same data wherever it
// was made, so a project saved under another name takes its entries along (shareCacheEntries),
// and one project finds another's beside it (findCacheEntryBeside, adoptCacheEntry).
#include "core/cache/disk_cache.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.h"

namespace tl {
namespace {

namespace fs = std::filesystem;

Expected<fs::path> writeEntry(const fs::path& folder, const std::string& kind, const CacheKey& key,
                              const std::string& text) {
    auto w = CacheEntryWriter::begin(folder, kind, key);
    if (!w) return w.error();
    std::ofstream(w->dir() / "data.txt") << text;
    fs::create_directories(w->dir() / "frames");
    std::ofstream(w->dir() / "frames" / "000001.bin") << text << " frame 1";
    return w->commit({{"what", text}});
}

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CacheSharing, AProjectSavedUnderAnotherNameKeepsEveryCompleteEntryAsHardLinks) {
    test::ScratchDir dir;
    const fs::path from = dir.path() / "shot.cache", to = dir.path() / "elsewhere" / "copy.cache";
    const CacheKey k1 = CacheKey().add("masks"), k2 = CacheKey().add("capture");
    ASSERT_TRUE(writeEntry(from, "masks", k1, "m").ok());
    ASSERT_TRUE(writeEntry(from, "capture", k2, "c").ok());
    // A half-written entry (no manifest) and a writer's temporary folder stay behind.
    fs::create_directories(from / "half");
    std::ofstream(from / "half" / "data.txt") << "incomplete";
    fs::create_directories(from / ".capture.tmp-1-1");

    ASSERT_TRUE(shareCacheEntries(from, to).ok());
    const auto masks = findCacheEntry(to, "masks", k1), capture = findCacheEntry(to, "capture", k2);
    ASSERT_TRUE(masks && capture);
    EXPECT_EQ(readText(*capture / "frames" / "000001.bin"), "c frame 1");
    EXPECT_TRUE(fs::equivalent(*capture / "frames" / "000001.bin", from / "capture" / "frames" / "000001.bin"))
        << "a hard link, not a copy";
    EXPECT_EQ(readCacheManifest(*masks)->at("info").at("what"), "m");
    EXPECT_FALSE(fs::exists(to / "half"));
    for (const auto& e : fs::directory_iterator(to)) EXPECT_NE(e.path().filename().string()[0], '.') << e.path();

    // The entries are the new folder's own: replacing the old project's leaves them as they were.
    ASSERT_TRUE(writeEntry(from, "capture", CacheKey().add("other settings"), "new").ok());
    EXPECT_EQ(readText(*capture / "data.txt"), "c");
    // Sharing again leaves an entry with the same key alone and replaces one of another key.
    ASSERT_TRUE(shareCacheEntries(from, to).ok());
    EXPECT_FALSE(findCacheEntry(to, "capture", k2));
    EXPECT_TRUE(findCacheEntry(to, "capture", CacheKey().add("other settings")));
    EXPECT_TRUE(findCacheEntry(to, "masks", k1));
}

TEST(CacheSharing, NothingToShareIsNotAnError) {
    test::ScratchDir dir;
    EXPECT_TRUE(shareCacheEntries(dir.path() / "missing.cache", dir.path() / "copy.cache").ok());
    EXPECT_FALSE(fs::exists(dir.path() / "copy.cache"));
    const fs::path same = dir.path() / "shot.cache";
    ASSERT_TRUE(writeEntry(same, "masks", CacheKey().add("m"), "m").ok());
    EXPECT_TRUE(shareCacheEntries(same, dir.path() / "." / "shot.cache").ok());
    EXPECT_TRUE(findCacheEntry(same, "masks", CacheKey().add("m")));
}

TEST(CacheSharing, AnEntryBesideIsFoundByKindAndKeyOnly) {
    test::ScratchDir dir;
    const fs::path mine = dir.path() / "copy.cache";
    const CacheKey key = CacheKey().add("capture");
    EXPECT_FALSE(findCacheEntryBeside(mine, "capture", key));
    ASSERT_TRUE(writeEntry(dir.path() / "other.cache", "capture", CacheKey().add("other"), "x").ok());
    ASSERT_TRUE(writeEntry(dir.path() / "shot.cache", "masks", key, "x").ok());
    EXPECT_FALSE(findCacheEntryBeside(mine, "capture", key)) << "another key, another kind";
    ASSERT_TRUE(writeEntry(dir.path() / "shot.cache", "capture", key, "shot's").ok());
    auto found = findCacheEntryBeside(mine, "capture", key);
    ASSERT_TRUE(found);
    EXPECT_EQ(*found, dir.path() / "shot.cache" / "capture");
    // Its own folder is not "beside".
    ASSERT_TRUE(writeEntry(mine, "capture", key, "mine").ok());
    fs::remove_all(dir.path() / "shot.cache");
    EXPECT_FALSE(findCacheEntryBeside(mine, "capture", key));

    // Adopting makes it this folder's entry, with its key and manifest.
    ASSERT_TRUE(writeEntry(dir.path() / "shot.cache", "capture", key, "shot's").ok());
    auto adopted = adoptCacheEntry(*found, mine);
    ASSERT_TRUE(adopted.ok()) << adopted.error().message;
    EXPECT_EQ(*adopted, mine / "capture");
    EXPECT_TRUE(findCacheEntry(mine, "capture", key));
    EXPECT_EQ(readText(mine / "capture" / "data.txt"), "shot's");
    EXPECT_FALSE(adoptCacheEntry(dir.path() / "nothing", mine).ok());
}

}  // namespace
}  // namespace tl
