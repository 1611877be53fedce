#pragma once
// A memory-budgeted cache of optical flow, keyed by clip, frame pair and DIS parameters: the
// shutter mode's full exposure, retime's slow motion and annotation propagation ask for the
// same pairs again while the user scrubs. Least-recently-used pairs are evicted when the total
// size would exceed the budget; when several threads ask for one missing pair it is computed
// once and the others wait for it (the same contract as core's FrameCache, whose frames are
// single Images where a flow entry is a FlowPair of six).
//
// Size of an entry: FlowPair::byteSize() (both flows, both error maps, both masks; at 1080p
// 2 × 16.6 MB + 2 × 8.3 MB + 2 × 2.1 MB ≈ 54 MB). Invariant: bytesUsed() <= budget() whenever
// the lock is free; a pair larger than the budget is returned but not kept.
//
// Key: (clip id, from, to, flowParamsKey(params), colour space the frames are linearized
// with); (a, b) and (b, a) are distinct entries. The key carries the clip's identity (path,
// size, modification time — FrameSource::id()), so changed media never reads a stale flow.
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "core/color/transfer.h"
#include "core/error.h"
#include "core/io/frame_source.h"
#include "core/progress.h"
#include "vision/flow.h"

namespace tl::vision {

using FlowPtr = std::shared_ptr<const FlowPair>;

class FlowCache {
public:
    explicit FlowCache(std::size_t budgetBytes);
    ~FlowCache();
    FlowCache(const FlowCache&) = delete;
    FlowCache& operator=(const FlowCache&) = delete;

    /// The cached pair for the key, or compute() it, insert it and return it. A failed compute
    /// (an error, a cancel) is returned and not cached; waiters for the same key receive it.
    Expected<FlowPtr> getOrCompute(const std::string& clipId, int from, int to, const DisFlowParams& p,
                                   const ColorSpace& cs, const std::function<Expected<FlowPair>()>& compute);

    /// Flow between frames `from` and `to` of a clip: reads both (through the source; wrap it
    /// in a CachedFrameSource to share decoded frames), linearizes them with `cs` and runs
    /// computeFlowPair, unless the pair is cached.
    Expected<FlowPtr> get(FrameSource& clip, int from, int to, const DisFlowParams& p, const ColorSpace& cs,
                          Progress& progress);

    /// The cached pair or null; counts as a hit or a miss, computes nothing.
    FlowPtr find(const std::string& clipId, int from, int to, const DisFlowParams& p, const ColorSpace& cs);

    std::size_t budget() const;
    void setBudget(std::size_t bytes);  // evicts at once if over
    std::size_t bytesUsed() const;
    std::size_t entryCount() const;
    std::size_t hits() const;
    std::size_t misses() const;
    void clear();
    /// Drops every pair of one clip.
    void erase(const std::string& clipId);

    /// The process-wide flow cache (budget: TL_FLOW_CACHE_MB mebibytes when it is a positive
    /// integer, otherwise 512 MiB).
    static FlowCache& global();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace tl::vision
