#pragma once
// A frame cache with a memory budget, shared by every reader: least-recently-used frames are
// evicted when the total size of the cached images would exceed the budget. Thread-safe; when
// several threads ask for the same missing frame it is loaded once and the others wait for it.
// Entries are handed out as shared_ptr<const Image>, so an evicted frame stays valid for
// whoever still holds it (the budget counts only what the cache holds).
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/image/image.h"
#include "core/io/frame_source.h"

namespace tl {

using FramePtr = std::shared_ptr<const Image>;

class FrameCache {
public:
    explicit FrameCache(std::size_t budgetBytes);
    ~FrameCache();

    /// The cached frame for (sourceId, index), or load() it, insert it and return it. A failed
    /// load is returned and not cached.
    Expected<FramePtr> getOrLoad(const std::string& sourceId, int index,
                                 const std::function<Expected<Image>()>& load);

    std::size_t budget() const;
    void setBudget(std::size_t bytes);  // evicts at once if over
    std::size_t bytesUsed() const;
    std::size_t entryCount() const;
    std::size_t hits() const;
    std::size_t misses() const;
    void clear();

    /// The process-wide cache readers use by default (budget: TL_CACHE_MB or 1 GiB).
    static FrameCache& global();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// A FrameSource whose reads go through a FrameCache.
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
};

}  // namespace tl
