#include "core/cache/frame_cache.h"

#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <list>
#include <optional>
#include <string_view>
#include <unordered_map>

namespace tl {

namespace {

struct Key {
    std::string source;
    int index = 0;
    bool operator==(const Key&) const = default;
};

struct KeyHash {
    std::size_t operator()(const Key& k) const {
        std::size_t h = std::hash<std::string_view>{}(k.source);
        return h ^ (std::hash<int>{}(k.index) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2));
    }
};

// One load in progress; requests for the same key wait on it.
struct InFlight {
    std::condition_variable done;
    bool finished = false;
    std::optional<Expected<FramePtr>> result;
};

}  // namespace

struct FrameCache::Impl {
    struct Entry {
        FramePtr frame;
        std::size_t bytes = 0;
        std::list<Key>::iterator lru;  // position in m_lru (front: most recent)
    };

    mutable std::mutex mutex;
    std::size_t budget = 0;
    std::size_t used = 0;
    std::size_t hits = 0;
    std::size_t misses = 0;
    std::uint64_t generation = 0;  // bumped by clear() and erase(): older loads are not inserted
    std::list<Key> lru;
    std::unordered_map<Key, Entry, KeyHash> entries;
    std::unordered_map<Key, std::shared_ptr<InFlight>, KeyHash> inFlight;

    // Requires the lock.
    void evictTo(std::size_t limit) {
        while (used > limit && !lru.empty()) {
            auto it = entries.find(lru.back());
            used -= it->second.bytes;
            entries.erase(it);
            lru.pop_back();
        }
    }

    void touch(Entry& e) { lru.splice(lru.begin(), lru, e.lru); }

    void insert(const Key& key, FramePtr frame) {
        std::size_t bytes = frame->byteSize();
        if (bytes > budget) return;  // larger than the whole budget: returned, not kept
        evictTo(budget - bytes);
        lru.push_front(key);
        entries.emplace(key, Entry{std::move(frame), bytes, lru.begin()});
        used += bytes;
    }
};

FrameCache::FrameCache(std::size_t budgetBytes) : m_impl(std::make_unique<Impl>()) {
    m_impl->budget = budgetBytes;
}

FrameCache::~FrameCache() = default;

Expected<FramePtr> FrameCache::getOrLoad(const std::string& sourceId, int index,
                                         const std::function<Expected<Image>()>& load) {
    Key key{sourceId, index};
    std::shared_ptr<InFlight> flight;
    std::uint64_t generation = 0;
    {
        std::unique_lock lock(m_impl->mutex);
        if (auto it = m_impl->entries.find(key); it != m_impl->entries.end()) {
            ++m_impl->hits;
            m_impl->touch(it->second);
            return it->second.frame;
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

    // Runs unlocked: decoding takes milliseconds and other keys must stay available meanwhile.
    std::optional<Expected<FramePtr>> result;
    std::exception_ptr thrown;
    try {
        Expected<Image> loaded = load();
        if (loaded) result.emplace(std::make_shared<const Image>(std::move(loaded).value()));
        else result.emplace(loaded.error());
    } catch (...) {
        thrown = std::current_exception();
        result.emplace(Error::internal("loading frame " + std::to_string(index) + " of " +
                                       quoted(sourceId) + " failed with an exception."));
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

FramePtr FrameCache::find(const std::string& sourceId, int index) {
    std::lock_guard lock(m_impl->mutex);
    auto it = m_impl->entries.find(Key{sourceId, index});
    if (it == m_impl->entries.end()) {
        ++m_impl->misses;
        return nullptr;
    }
    ++m_impl->hits;
    m_impl->touch(it->second);
    return it->second.frame;
}

std::size_t FrameCache::budget() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->budget;
}

void FrameCache::setBudget(std::size_t bytes) {
    std::lock_guard lock(m_impl->mutex);
    m_impl->budget = bytes;
    m_impl->evictTo(bytes);
}

std::size_t FrameCache::bytesUsed() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->used;
}

std::size_t FrameCache::entryCount() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->entries.size();
}

std::size_t FrameCache::hits() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->hits;
}

std::size_t FrameCache::misses() const {
    std::lock_guard lock(m_impl->mutex);
    return m_impl->misses;
}

void FrameCache::resetCounters() {
    std::lock_guard lock(m_impl->mutex);
    m_impl->hits = 0;
    m_impl->misses = 0;
}

void FrameCache::clear() {
    std::lock_guard lock(m_impl->mutex);
    m_impl->entries.clear();
    m_impl->lru.clear();
    m_impl->used = 0;
    ++m_impl->generation;
}

void FrameCache::erase(const std::string& sourceId) {
    std::lock_guard lock(m_impl->mutex);
    for (auto it = m_impl->lru.begin(); it != m_impl->lru.end();) {
        if (it->source != sourceId) {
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

std::size_t FrameCache::defaultBudget() {
    constexpr std::size_t kMiB = std::size_t(1) << 20;
    constexpr std::size_t kDefault = std::size_t(1) << 30;
    const char* env = std::getenv("TL_CACHE_MB");
    if (!env || !*env) return kDefault;
    char* end = nullptr;
    unsigned long long mb = std::strtoull(env, &end, 10);
    if (*end != '\0' || mb == 0 || mb > (std::size_t(-1) / kMiB)) return kDefault;
    return static_cast<std::size_t>(mb) * kMiB;
}

FrameCache& FrameCache::global() {
    static FrameCache cache(defaultBudget());
    return cache;
}

CachedFrameSource::CachedFrameSource(std::unique_ptr<FrameSource> source, FrameCache& cache)
    : m_source(std::move(source)), m_cache(cache) {}

Expected<FramePtr> CachedFrameSource::readShared(int index) {
    return m_cache.getOrLoad(m_source->id(), index, [&]() -> Expected<Image> {
        std::lock_guard lock(m_readMutex);
        return m_source->read(index);
    });
}

Expected<Image> CachedFrameSource::read(int index) {
    Expected<FramePtr> frame = readShared(index);
    if (!frame) return frame.error();
    return (*frame)->clone();
}

}  // namespace tl
