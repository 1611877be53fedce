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
    return w->commit({{"what", text}});
}

std::size_t entriesIn(const fs::path& dir) {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CacheKey, DependsOnEveryInputAndItsBoundaries) {
    EXPECT_EQ(CacheKey().add("ab").add("c").hex(), CacheKey().add("ab").add("c").hex());
    EXPECT_NE(CacheKey().add("ab").add("c").hex(), CacheKey().add("a").add("bc").hex());
    EXPECT_NE(CacheKey().add(std::int64_t{1}).hex(), CacheKey().add(std::int64_t{2}).hex());
    EXPECT_NE(CacheKey().add(0.5).hex(), CacheKey().add(0.25).hex());
    EXPECT_EQ(CacheKey().hex().size(), 16u);
}

TEST(CacheKey, ChangesWhenTheMediaChanges) {
    test::ScratchDir dir;
    std::ofstream(dir.file("clip.txt")) << "one";
    const std::string before = CacheKey().addMedia(dir.file("clip.txt")).hex();
    std::ofstream(dir.file("clip.txt")) << "two, longer";
    EXPECT_NE(before, CacheKey().addMedia(dir.file("clip.txt")).hex());
}

TEST(ProjectCacheFolder, SitsBesideTheProject) {
    EXPECT_EQ(projectCacheFolder("/p/shot.retime.json"), fs::path("/p/shot.retime.cache"));
    EXPECT_EQ(projectCacheFolder("/p/shot"), fs::path("/p/shot.cache"));
}

TEST(PathSafeName, KeepsPlainNamesAndEncodesEverythingElse) {
    EXPECT_EQ(pathSafeName("obj-2_b"), "obj-2_b");
    EXPECT_EQ(pathSafeName("q/../../victimdir"), "q%2F%2E%2E%2F%2E%2E%2Fvictimdir");
    EXPECT_EQ(pathSafeName(".."), "%2E%2E");
    EXPECT_EQ(pathSafeName("my car"), "my%20car");
    EXPECT_NE(pathSafeName("a/b"), pathSafeName("a%2Fb"));  // '%' is encoded too: no two names meet
    const std::string longName(500, 'x');
    EXPECT_LE(pathSafeName(longName).size(), 80u);
    EXPECT_NE(pathSafeName(longName), pathSafeName(longName + "y"));
    for (const std::string& n : {std::string("q/../../v"), std::string(".."), longName, std::string("\xff\n")})
        EXPECT_TRUE(isSafeCacheKind("retime-masks-" + pathSafeName(n))) << n;
}

TEST(DiskCache, AKindThatIsNotOneSafeNameIsRefused) {
    test::ScratchDir dir;
    const fs::path cache = dir.path() / "shot.cache";
    fs::create_directories(dir.path() / "victim");
    std::ofstream(dir.path() / "victim" / "keep.txt") << "keep";
    CacheKey key;
    key.add(std::string_view("k"));
    for (const std::string& kind : {std::string("x/../../victim"), std::string(".."), std::string(""), std::string("a b")}) {
        auto w = CacheEntryWriter::begin(cache, kind, key);
        EXPECT_FALSE(w.ok()) << kind;
        EXPECT_FALSE(findCacheEntry(cache, kind, key).has_value()) << kind;
    }
    EXPECT_TRUE(fs::exists(dir.path() / "victim" / "keep.txt"));
}

TEST(DiskCache, FindsACommittedEntryOnlyUnderItsOwnKey) {
    test::ScratchDir dir;
    const CacheKey a = CacheKey().add("inputs A"), b = CacheKey().add("inputs B");
    EXPECT_FALSE(findCacheEntry(dir.path(), "masks", a));
    auto e = writeEntry(dir.path(), "masks", a, "made from A");
    ASSERT_TRUE(e) << e.error().message;
    auto found = findCacheEntry(dir.path(), "masks", a);
    ASSERT_TRUE(found);
    EXPECT_EQ(readText(*found / "data.txt"), "made from A");
    EXPECT_EQ(readCacheManifest(*found)->at("info").at("what"), "made from A");
    EXPECT_FALSE(findCacheEntry(dir.path(), "masks", b)) << "an entry made from other inputs is never used";
    EXPECT_FALSE(findCacheEntry(dir.path(), "flow", a));
}

TEST(DiskCache, ACommitReplacesTheOldEntryOfItsKind) {
    test::ScratchDir dir;
    const CacheKey a = CacheKey().add("A"), b = CacheKey().add("B");
    ASSERT_TRUE(writeEntry(dir.path(), "masks", a, "A"));
    ASSERT_TRUE(writeEntry(dir.path(), "masks", b, "B"));
    EXPECT_FALSE(findCacheEntry(dir.path(), "masks", a));
    EXPECT_EQ(readText(*findCacheEntry(dir.path(), "masks", b) / "data.txt"), "B");
    EXPECT_EQ(entriesIn(dir.path()), 1u) << "no temporary or old folders are left";
}

TEST(DiskCache, AnUncommittedEntryLeavesNothing) {
    test::ScratchDir dir;
    const CacheKey a = CacheKey().add("A");
    {
        auto w = CacheEntryWriter::begin(dir.path(), "bundle", a);
        ASSERT_TRUE(w);
        std::ofstream(w->dir() / "half.bin") << "half";
    }  // cancelled
    EXPECT_FALSE(findCacheEntry(dir.path(), "bundle", a));
    EXPECT_EQ(entriesIn(dir.path()), 0u);
}

TEST(DiskCache, AForeignOrBrokenManifestIsNotUsed) {
    test::ScratchDir dir;
    const CacheKey a = CacheKey().add("A");
    fs::create_directories(dir.path() / "masks");
    std::ofstream(dir.path() / "masks" / "manifest.json") << "{not json";
    EXPECT_FALSE(findCacheEntry(dir.path(), "masks", a));
    std::ofstream(dir.path() / "masks" / "manifest.json") << R"({"kind":"masks","key":"0000000000000000"})";
    EXPECT_FALSE(findCacheEntry(dir.path(), "masks", a));
    ASSERT_TRUE(writeEntry(dir.path(), "masks", a, "fresh"));
    EXPECT_TRUE(findCacheEntry(dir.path(), "masks", a));
}

}  // namespace
}  // namespace tl
