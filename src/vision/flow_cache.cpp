#include "vision/flow_cache.h"

#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <list>
#include <mutex>
#include <optional>
#include <string_view>
#include <unordered_map>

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

struct InFlight {
    std::condition_variable done;
    bool finished = false;
    std::optional<Expected<FlowPtr>> result;
};

}  // namespace

struct FlowCache::Impl {
    struct Entry {
        FlowPtr flow;
        std::size_t bytes = 0;
        std::list<Key>::iterator lru;  // front: most recent
    };

    mutable std::mutex mutex;
    std::size_t budget = 0;
    std::size_t used = 0;
    std::size_t hits = 0;
    std::size_t misses = 0;
    std::uint64_t generation = 0;  // bumped by clear() and erase(): computes begun before are not inserted
    std::list<Key> lru;
    std::unordered_map<Key, Entry, KeyHash> entries;
    std::unordered_map<Key, std::shared_ptr<InFlight>, KeyHash> inFlight;

    void evictTo(std::size_t limit) {  // requires the lock
        while (used > limit && !lru.empty()) {
            auto it = entries.find(lru.back());
            used -= it->second.bytes;
            entries.erase(it);
            lru.pop_back();
        }
    }
    void touch(Entry& e) { lru.splice(lru.begin(), lru, e.lru); }
    void insert(const Key& key, FlowPtr flow) {
        const std::size_t bytes = flow->byteSize();
        if (bytes > budget) return;
        evictTo(budget - bytes);
        lru.push_front(key);
        entries.emplace(key, Entry{std::move(flow), bytes, lru.begin()});
        used += bytes;
    }
};

FlowCache::FlowCache(std::size_t budgetBytes) : m_impl(std::make_unique<Impl>()) { m_impl->budget = budgetBytes; }
FlowCache::~FlowCache() = default;

Expected<FlowPtr> FlowCache::getOrCompute(const std::string& clipId, int from, int to, const DisFlowParams& p,
                                          const ColorSpace& cs, const std::function<Expected<FlowPair>()>& compute) {
    const Key key = makeKey(clipId, from, to, p, cs);
    std::shared_ptr<InFlight> flight;
    std::uint64_t generation = 0;
    {
        std::unique_lock lock(m_impl->mutex);
        if (auto it = m_impl->entries.find(key); it != m_impl->entries.end()) {
            ++m_impl->hits;
            m_impl->touch(it->second);
            return it->second.flow;
        }
        if (auto it = m_impl->inFlight.find(key); it != m_impl->inFlight.end()) {
            std::shared_ptr<InFlight> other = it->second;
            ++m_impl->hits;
            other->done.wait(lock, [&] { return other->finished; });
            return *other->result;
        }
        ++m_impl->misses;
        flight = std::make_shared<InFlight>();
        m_impl->inFlight.emplace(key, flight);
        generation = m_impl->generation;
    }

    // Unlocked: a 1080p pair takes a fraction of a second and other pairs must stay available.
    std::optional<Expected<FlowPtr>> result;
    std::exception_ptr thrown;
    try {
        Expected<FlowPair> computed = compute();
        if (computed) result.emplace(std::make_shared<const FlowPair>(std::move(computed).value()));
        else result.emplace(computed.error());
    } catch (...) {
        thrown = std::current_exception();
        result.emplace(Error::internal("optical flow between frames " + std::to_string(from) + " and " +
                                       std::to_string(to) + " of " + quoted(clipId) + " failed with an exception."));
    }
    {
        std::lock_guard lock(m_impl->mutex);
        if (result->ok() && generation == m_impl->generation) m_impl->insert(key, result->value());
        m_impl->inFlight.erase(key);
        flight->result = result;
        flight->finished = true;
    }
    flight->done.notify_all();
    if (thrown) std::rethrow_exception(thrown);
    return std::move(*result);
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
    std::lock_guard lock(m_impl->mutex);
    auto it = m_impl->entries.find(makeKey(clipId, from, to, p, cs));
    if (it == m_impl->entries.end()) {
        ++m_impl->misses;
        return nullptr;
    }
    ++m_impl->hits;
    m_impl->touch(it->second);
    return it->second.flow;
}

std::size_t FlowCache::budget() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->budget;
}
void FlowCache::setBudget(std::size_t bytes) {
    std::lock_guard lock(m_impl->mutex);
    m_impl->budget = bytes;
    m_impl->evictTo(bytes);
}
std::size_t FlowCache::bytesUsed() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->used;
}
std::size_t FlowCache::entryCount() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->entries.size();
}
std::size_t FlowCache::hits() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->hits;
}
std::size_t FlowCache::misses() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->misses;
}
void FlowCache::clear() {
    std::lock_guard lock(m_impl->mutex);
    m_impl->entries.clear();
    m_impl->lru.clear();
    m_impl->used = 0;
    ++m_impl->generation;
}
void FlowCache::erase(const std::string& clipId) {
    std::lock_guard lock(m_impl->mutex);
    for (auto it = m_impl->lru.begin(); it != m_impl->lru.end();) {
        if (it->clip != clipId) {
            ++it;
            continue;
        }
        auto e = m_impl->entries.find(*it);
        m_impl->used -= e->second.bytes;
        m_impl->entries.erase(e);
        it = m_impl->lru.erase(it);
    }
    ++m_impl->generation;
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
