#pragma once
// A frame cache with a memory budget, shared by every reader: least-recently-used frames are
// evicted when the total size of the cached images would exceed the budget. Thread-safe; when
// several threads ask for the same missing frame it is loaded once and the others wait for it.
// Entries are handed out as shared_ptr<const Image>, so an evicted frame stays valid for
// whoever still holds it (the budget counts only what the cache holds).
//
// Size of an entry: Image::byteSize() (row stride × height, the memory actually held).
// Invariant: bytesUsed() <= budget() at every moment the cache's lock is free. A frame larger
// than the whole budget is returned to its caller but not kept.
//
// Why: editors scrub back and forth and renderers read overlapping windows of frames (a shutter
// of Τ frames around each output frame); decoding dominates, and nothing may assume the clip
// fits in memory (DESIGN.md, Media).
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "core/color/transfer.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/io/frame_source.h"

namespace tl {

using FramePtr = std::shared_ptr<const Image>;

class FrameCache {
public:
    explicit FrameCache(std::size_t budgetBytes);
    ~FrameCache();
    FrameCache(const FrameCache&) = delete;
    FrameCache& operator=(const FrameCache&) = delete;

    /// The cached frame for (sourceId, index), or load() it, insert it and return it. A failed
    /// load is returned and not cached. load() runs without the cache's lock held; while it runs,
    /// other requests for the same key wait and receive its result (the same error, when it
    /// fails — they asked at the same time; the next request loads again). A load() that throws
    /// gives its waiters an Internal error and the exception propagates to its own caller.
    Expected<FramePtr> getOrLoad(const std::string& sourceId, int index,
                                 const std::function<Expected<Image>()>& load);

    /// The cached frame for (sourceId, index) or null; counts as a hit or a miss, loads nothing.
    FramePtr find(const std::string& sourceId, int index);

    std::size_t budget() const;
    void setBudget(std::size_t bytes);  // evicts at once if over
    std::size_t bytesUsed() const;
    std::size_t entryCount() const;
    /// Requests served without calling load (including those that waited for another thread's
    /// load of the same frame).
    std::size_t hits() const;
    /// Requests that called load.
    std::size_t misses() const;
    void resetCounters();
    /// Drops every entry (frames in flight are not inserted if their load began before).
    void clear();
    /// Drops every entry of one source (its media changed on disk, say).
    void erase(const std::string& sourceId);

    /// The process-wide cache readers use by default (budget: TL_CACHE_MB mebibytes when it is a
    /// positive integer, otherwise 1 GiB).
    static FrameCache& global();
    /// The budget global() starts with, from the environment.
    static std::size_t defaultBudget();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// A FrameSource whose reads go through a FrameCache, keyed by the source's id().
class CachedFrameSource : public FrameSource {
public:
    CachedFrameSource(std::unique_ptr<FrameSource> source, FrameCache& cache = FrameCache::global());
    const SourceInfo& info() const override { return m_source->info(); }
    const std::string& id() const override { return m_source->id(); }
    /// A copy of the cached frame.
    Expected<Image> read(int index) override;
    /// The cached frame itself, without a copy.
    Expected<FramePtr> readShared(int index);

private:
    std::unique_ptr<FrameSource> m_source;
    FrameCache& m_cache;
    // The wrapped source is not required to be thread-safe; the cache lets only one load per
    // key run at a time, and this serializes loads of different keys.
    std::mutex m_readMutex;
};

/// Frame `index` of `src` in linear light as `type` (Half or Float), decoded and linearized once
/// through FrameCache::global() (keyed by the source, the colour space and the type).
Expected<FramePtr> linearFrame(FrameSource& src, int index, const ColorSpace& cs, PixelType type = PixelType::Half);

}  // namespace tl
