#include "vision/flow_cache.h"

#include <cstdlib>
#include <string_view>

#include "core/cache/budgeted_cache.h"

namespace tl::vision {

namespace {

struct Key {
    std::string clip;
    int from = 0;
    int to = 0;
    std::string settings;  // flowParamsKey + colour space
    bool operator==(const Key&) const = default;
};

struct KeyHash {
    std::size_t operator()(const Key& k) const {
        auto mix = [](std::size_t h, std::size_t v) { return h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2)); };
        std::size_t h = std::hash<std::string_view>{}(k.clip);
        h = mix(h, std::hash<int>{}(k.from));
        h = mix(h, std::hash<int>{}(k.to));
        return mix(h, std::hash<std::string_view>{}(k.settings));
    }
};

Key makeKey(const std::string& clipId, int from, int to, const DisFlowParams& p, const ColorSpace& cs) {
    return {clipId, from, to, flowParamsKey(p) + "|" + colorSpaceName(cs)};
}

}  // namespace

struct FlowCache::Impl {
    explicit Impl(std::size_t budget) : cache(budget) {}
    BudgetedCache<Key, FlowPair, KeyHash> cache;
};

FlowCache::FlowCache(std::size_t budgetBytes) : m_impl(std::make_unique<Impl>(budgetBytes)) {}
FlowCache::~FlowCache() = default;

Expected<FlowPtr> FlowCache::getOrCompute(const std::string& clipId, int from, int to, const DisFlowParams& p,
                                          const ColorSpace& cs, const std::function<Expected<FlowPair>()>& compute) {
    return m_impl->cache.getOrLoad(makeKey(clipId, from, to, p, cs), compute, [&] {
        return "optical flow between frames " + std::to_string(from) + " and " + std::to_string(to) + " of " +
               quoted(clipId);
    });
}

Expected<FlowPtr> FlowCache::get(FrameSource& clip, int from, int to, const DisFlowParams& p, const ColorSpace& cs,
                                 Progress& progress) {
    return getOrCompute(clip.id(), from, to, p, cs, [&]() -> Expected<FlowPair> {
        auto a = clip.read(from);
        if (!a) return a.error();
        auto b = clip.read(to);
        if (!b) return b.error();
        return computeFlowPair(toLinearFloat(*a, cs), toLinearFloat(*b, cs), p, progress);
    });
}

FlowPtr FlowCache::find(const std::string& clipId, int from, int to, const DisFlowParams& p, const ColorSpace& cs) {
    return m_impl->cache.find(makeKey(clipId, from, to, p, cs));
}
std::size_t FlowCache::budget() const { return m_impl->cache.budget(); }
void FlowCache::setBudget(std::size_t bytes) { m_impl->cache.setBudget(bytes); }
std::size_t FlowCache::bytesUsed() const { return m_impl->cache.bytesUsed(); }
std::size_t FlowCache::entryCount() const { return m_impl->cache.entryCount(); }
std::size_t FlowCache::hits() const { return m_impl->cache.hits(); }
std::size_t FlowCache::misses() const { return m_impl->cache.misses(); }
void FlowCache::clear() { m_impl->cache.clear(); }
void FlowCache::erase(const std::string& clipId) {
    m_impl->cache.eraseIf([&](const Key& k) { return k.clip == clipId; });
}

FlowCache& FlowCache::global() {
    static FlowCache cache([] {
        std::size_t mb = 512;
        if (const char* env = std::getenv("TL_FLOW_CACHE_MB")) {
            char* end = nullptr;
            const long long v = std::strtoll(env, &end, 10);
            if (end && *end == '\0' && v > 0) mb = std::size_t(v);
        }
        return mb << 20;
    }());
    return cache;
}

}  // namespace tl::vision
