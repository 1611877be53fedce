#include "core/cache/frame_cache.h"

#include <cstdlib>
#include <string_view>

#include "core/cache/budgeted_cache.h"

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

}  // namespace

struct FrameCache::Impl {
    explicit Impl(std::size_t budget) : cache(budget) {}
    BudgetedCache<Key, Image, KeyHash> cache;
};

FrameCache::FrameCache(std::size_t budgetBytes) : m_impl(std::make_unique<Impl>(budgetBytes)) {}

FrameCache::~FrameCache() = default;

Expected<FramePtr> FrameCache::getOrLoad(const std::string& sourceId, int index,
                                         const std::function<Expected<Image>()>& load) {
    return m_impl->cache.getOrLoad(Key{sourceId, index}, load, [&] {
        return "loading frame " + std::to_string(index) + " of " + quoted(sourceId);
    });
}

FramePtr FrameCache::find(const std::string& sourceId, int index) { return m_impl->cache.find(Key{sourceId, index}); }
std::size_t FrameCache::budget() const { return m_impl->cache.budget(); }
void FrameCache::setBudget(std::size_t bytes) { m_impl->cache.setBudget(bytes); }
std::size_t FrameCache::bytesUsed() const { return m_impl->cache.bytesUsed(); }
std::size_t FrameCache::entryCount() const { return m_impl->cache.entryCount(); }
std::size_t FrameCache::hits() const { return m_impl->cache.hits(); }
std::size_t FrameCache::misses() const { return m_impl->cache.misses(); }
void FrameCache::resetCounters() { m_impl->cache.resetCounters(); }
void FrameCache::clear() { m_impl->cache.clear(); }
void FrameCache::erase(const std::string& sourceId) {
    m_impl->cache.eraseIf([&](const Key& k) { return k.source == sourceId; });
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

Expected<FramePtr> linearFrame(FrameSource& src, int index, const ColorSpace& cs, PixelType type) {
    const std::string key =
        src.id() + (type == PixelType::Half ? "|linear-half|" : "|linear-float|") + colorSpaceName(cs);
    return FrameCache::global().getOrLoad(key, index, [&]() -> Expected<Image> {
        auto raw = src.read(index);
        if (!raw) return raw.error();
        Image lin = toLinearFloat(raw->view(), cs);
        if (type == PixelType::Float) return lin;
        return convert(lin.view(), type);
    });
}

}  // namespace tl
