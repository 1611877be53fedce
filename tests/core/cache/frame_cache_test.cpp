#include "core/cache/frame_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

namespace tl {
namespace {

// A 1-channel u8 frame whose first sample encodes its index; 64 × 4 pixels is one 64-byte row
// per line, so byteSize() is exactly 256 bytes.
constexpr std::size_t kFrameBytes = 256;

Image makeFrame(int index) {
    Image img(64, 4, 1, PixelType::U8);
    img.at<std::uint8_t>(0, 0) = static_cast<std::uint8_t>(index);
    return img;
}

std::function<Expected<Image>()> loader(int index, std::atomic<int>* calls = nullptr) {
    return [index, calls]() -> Expected<Image> {
        if (calls) ++*calls;
        return makeFrame(index);
    };
}

TEST(FrameCache, FrameSizeIsWhatTheTestsAssume) { EXPECT_EQ(makeFrame(0).byteSize(), kFrameBytes); }

TEST(FrameCache, SecondRequestIsAHit) {
    FrameCache cache(10 * kFrameBytes);
    std::atomic<int> calls = 0;
    auto a = cache.getOrLoad("clip", 3, loader(3, &calls));
    auto b = cache.getOrLoad("clip", 3, loader(3, &calls));
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->get(), b->get());
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(cache.misses(), 1u);
    EXPECT_EQ(cache.bytesUsed(), kFrameBytes);
    EXPECT_EQ((*a)->at<std::uint8_t>(0, 0), 3);
}

TEST(FrameCache, SourcesAreKeptApart) {
    FrameCache cache(10 * kFrameBytes);
    auto a = cache.getOrLoad("a", 1, loader(1));
    auto b = cache.getOrLoad("b", 1, loader(2));
    ASSERT_TRUE(a && b);
    EXPECT_NE(a->get(), b->get());
    EXPECT_EQ(cache.entryCount(), 2u);
}

TEST(FrameCache, LeastRecentlyUsedGoesFirst) {
    FrameCache cache(3 * kFrameBytes);
    for (int i : {0, 1, 2}) ASSERT_TRUE(cache.getOrLoad("clip", i, loader(i)));
    // Use 0 again: 1 is now the least recently used.
    ASSERT_TRUE(cache.getOrLoad("clip", 0, loader(0)));
    ASSERT_TRUE(cache.getOrLoad("clip", 3, loader(3)));
    EXPECT_EQ(cache.entryCount(), 3u);
    EXPECT_NE(cache.find("clip", 0), nullptr);
    EXPECT_EQ(cache.find("clip", 1), nullptr);
    EXPECT_NE(cache.find("clip", 2), nullptr);
    EXPECT_NE(cache.find("clip", 3), nullptr);
    // find() touched 0, 2, 3 in that order: 0 goes next.
    ASSERT_TRUE(cache.getOrLoad("clip", 4, loader(4)));
    EXPECT_EQ(cache.find("clip", 0), nullptr);
    EXPECT_NE(cache.find("clip", 2), nullptr);
}

TEST(FrameCache, EvictedFrameStaysValidForItsHolder) {
    FrameCache cache(1 * kFrameBytes);
    auto a = cache.getOrLoad("clip", 7, loader(7));
    ASSERT_TRUE(cache.getOrLoad("clip", 8, loader(8)));
    EXPECT_EQ(cache.find("clip", 7), nullptr);
    EXPECT_EQ((*a)->at<std::uint8_t>(0, 0), 7);
}

TEST(FrameCache, FailedLoadIsReturnedAndNotCached) {
    FrameCache cache(10 * kFrameBytes);
    std::atomic<int> calls = 0;
    auto failing = [&]() -> Expected<Image> {
        ++calls;
        return Error::badInput("\"clip.mp4\": FFmpeg could not decode frame 5.");
    };
    auto r = cache.getOrLoad("clip", 5, failing);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().message, "\"clip.mp4\": FFmpeg could not decode frame 5.");
    EXPECT_EQ(cache.entryCount(), 0u);
    EXPECT_EQ(cache.bytesUsed(), 0u);
    auto again = cache.getOrLoad("clip", 5, loader(5, &calls));
    ASSERT_TRUE(again);
    EXPECT_EQ(calls, 2);
}

TEST(FrameCache, ThrowingLoadPropagatesAndIsNotCached) {
    FrameCache cache(10 * kFrameBytes);
    EXPECT_THROW((void)cache.getOrLoad("clip", 1, []() -> Expected<Image> { throw std::runtime_error("x"); }),
                 std::runtime_error);
    EXPECT_EQ(cache.entryCount(), 0u);
    EXPECT_TRUE(cache.getOrLoad("clip", 1, loader(1)));
}

TEST(FrameCache, FrameLargerThanTheBudgetIsReturnedButNotKept) {
    FrameCache cache(kFrameBytes / 2);
    auto r = cache.getOrLoad("clip", 0, loader(0));
    ASSERT_TRUE(r);
    EXPECT_EQ((*r)->byteSize(), kFrameBytes);
    EXPECT_EQ(cache.entryCount(), 0u);
    EXPECT_EQ(cache.bytesUsed(), 0u);
}

TEST(FrameCache, SetBudgetEvictsAtOnce) {
    FrameCache cache(8 * kFrameBytes);
    for (int i = 0; i < 8; ++i) ASSERT_TRUE(cache.getOrLoad("clip", i, loader(i)));
    EXPECT_EQ(cache.bytesUsed(), 8 * kFrameBytes);
    cache.setBudget(3 * kFrameBytes);
    EXPECT_EQ(cache.budget(), 3 * kFrameBytes);
    EXPECT_EQ(cache.bytesUsed(), 3 * kFrameBytes);
    // The three most recent survive.
    for (int i = 5; i < 8; ++i) EXPECT_NE(cache.find("clip", i), nullptr) << i;
    cache.setBudget(0);
    EXPECT_EQ(cache.bytesUsed(), 0u);
    EXPECT_EQ(cache.entryCount(), 0u);
}

TEST(FrameCache, ClearAndEraseDropEntries) {
    FrameCache cache(8 * kFrameBytes);
    ASSERT_TRUE(cache.getOrLoad("a", 0, loader(0)));
    ASSERT_TRUE(cache.getOrLoad("b", 0, loader(0)));
    ASSERT_TRUE(cache.getOrLoad("b", 1, loader(1)));
    cache.erase("b");
    EXPECT_EQ(cache.entryCount(), 1u);
    EXPECT_EQ(cache.bytesUsed(), kFrameBytes);
    cache.clear();
    EXPECT_EQ(cache.entryCount(), 0u);
    EXPECT_EQ(cache.bytesUsed(), 0u);
}

TEST(FrameCache, ConcurrentRequestsForOneMissingFrameLoadItOnce) {
    FrameCache cache(10 * kFrameBytes);
    std::atomic<int> calls = 0;
    std::atomic<int> started = 0;
    constexpr int kThreads = 8;
    auto slow = [&]() -> Expected<Image> {
        ++calls;
        // Keep the load in flight until every thread has asked.
        auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
        while (started < kThreads && std::chrono::steady_clock::now() < until)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return makeFrame(9);
    };
    std::vector<const Image*> seen(kThreads, nullptr);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            ++started;
            auto r = cache.getOrLoad("clip", 9, slow);
            if (r) seen[t] = r->get();
        });
    for (auto& th : threads) th.join();
    EXPECT_EQ(calls, 1);
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(seen[t], seen[0]) << t;
    EXPECT_NE(seen[0], nullptr);
    EXPECT_EQ(cache.misses(), 1u);
    EXPECT_EQ(cache.hits(), static_cast<std::size_t>(kThreads - 1));
}

TEST(FrameCache, ConcurrentWaitersShareAFailure) {
    FrameCache cache(10 * kFrameBytes);
    std::atomic<int> calls = 0;
    std::atomic<int> started = 0;
    auto failing = [&]() -> Expected<Image> {
        ++calls;
        while (started < 4) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return Error::badInput("bad frame");
    };
    std::atomic<int> failures = 0;
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&] {
            ++started;
            if (!cache.getOrLoad("clip", 2, failing)) ++failures;
        });
    for (auto& th : threads) th.join();
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(failures, 4);
    EXPECT_EQ(cache.entryCount(), 0u);
}

TEST(FrameCache, BudgetHoldsUnderEightConcurrentReaders) {
    constexpr std::size_t kBudget = 5 * kFrameBytes + kFrameBytes / 2;
    FrameCache cache(kBudget);
    std::atomic<bool> overBudget = false;
    std::atomic<std::size_t> maxUsed = 0;
    std::atomic<int> wrongFrames = 0;
    std::atomic<int> loads = 0;
    constexpr int kThreads = 8;
    constexpr int kRequests = 4000;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            std::mt19937 rng(1234 + t);
            std::uniform_int_distribution<int> pick(0, 23);
            for (int i = 0; i < kRequests; ++i) {
                int index = pick(rng);
                auto r = cache.getOrLoad("clip", index, [&, index]() -> Expected<Image> {
                    ++loads;
                    if (index == 13 && (loads % 3 == 0)) return Error::badInput("flaky frame");
                    return makeFrame(index);
                });
                std::size_t used = cache.bytesUsed();
                std::size_t prev = maxUsed.load();
                while (used > prev && !maxUsed.compare_exchange_weak(prev, used)) {}
                if (used > kBudget) overBudget = true;
                if (r && (*r)->at<std::uint8_t>(0, 0) != index) ++wrongFrames;
            }
        });
    for (auto& th : threads) th.join();
    EXPECT_FALSE(overBudget) << "max bytes used " << maxUsed << " > budget " << kBudget;
    EXPECT_LE(maxUsed.load(), kBudget);
    EXPECT_EQ(wrongFrames, 0);
    EXPECT_LE(cache.entryCount(), 5u);
    EXPECT_EQ(cache.bytesUsed(), cache.entryCount() * kFrameBytes);
    EXPECT_EQ(cache.hits() + cache.misses(), static_cast<std::size_t>(kThreads * kRequests));
    EXPECT_EQ(cache.misses(), static_cast<std::size_t>(loads.load()));
}

// A source that counts its reads.
class CountingSource : public FrameSource {
public:
    CountingSource() {
        m_info.width = 64;
        m_info.height = 4;
        m_info.channels = 1;
        m_info.frameCount = 10;
    }
    const SourceInfo& info() const override { return m_info; }
    const std::string& id() const override { return m_id; }
    Expected<Image> read(int index) override {
        ++reads;
        if (index < 0 || index >= m_info.frameCount) return Error::badInput("frame out of range");
        return makeFrame(index);
    }
    int reads = 0;

private:
    SourceInfo m_info;
    std::string m_id = "counting-source";
};

TEST(CachedFrameSource, ReadsGoThroughTheCache) {
    FrameCache cache(10 * kFrameBytes);
    auto owned = std::make_unique<CountingSource>();
    CountingSource* raw = owned.get();
    CachedFrameSource src(std::move(owned), cache);
    EXPECT_EQ(src.info().frameCount, 10);
    EXPECT_EQ(src.id(), "counting-source");
    auto a = src.read(4);
    auto b = src.readShared(4);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(raw->reads, 1);
    EXPECT_TRUE(identical(a->view(), (*b)->view()));
    EXPECT_FALSE(src.read(42));
    EXPECT_FALSE(src.read(42));
    EXPECT_EQ(raw->reads, 3);  // failures are not cached
}

TEST(FrameCache, DefaultBudgetComesFromTheEnvironment) {
    const char* old = std::getenv("TL_CACHE_MB");
    std::string saved = old ? old : "";
    ::setenv("TL_CACHE_MB", "64", 1);
    EXPECT_EQ(FrameCache::defaultBudget(), std::size_t(64) << 20);
    ::setenv("TL_CACHE_MB", "lots", 1);
    EXPECT_EQ(FrameCache::defaultBudget(), std::size_t(1) << 30);
    ::unsetenv("TL_CACHE_MB");
    EXPECT_EQ(FrameCache::defaultBudget(), std::size_t(1) << 30);
    if (old) ::setenv("TL_CACHE_MB", saved.c_str(), 1);
}

}  // namespace
}  // namespace tl
