#pragma once
// The mechanism under every in-memory cache of derived data (decoded frames, optical flow):
// values under a byte budget, least-recently-used evicted first, thread-safe, and one load per
// missing key — while load() runs (without the lock), other requests for the same key wait and
// receive its result. A failed load is returned to its waiters and not kept; a load that throws
// gives its waiters an Internal error and the exception reaches its own caller. A value larger
// than the whole budget is returned but not kept. clear() and eraseIf() bump a generation, so
// loads begun before them are not inserted. Entries are shared_ptr<const Value>: an evicted
// value stays valid for whoever holds it; the budget counts only what the cache holds.
//
// Value::byteSize() gives an entry's size. Invariant: bytesUsed() <= budget() whenever the lock
// is free.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "core/error.h"

namespace tl {

template <class Key, class Value, class Hash>
class BudgetedCache {
public:
    using Ptr = std::shared_ptr<const Value>;

    explicit BudgetedCache(std::size_t budgetBytes) : m_budget(budgetBytes) {}
    BudgetedCache(const BudgetedCache&) = delete;
    BudgetedCache& operator=(const BudgetedCache&) = delete;

    /// The cached value for key, or load() it, insert it and return it. `what` names the work
    /// in the error given to waiters when load() throws ("loading frame 3 of "a.mp4"").
    Expected<Ptr> getOrLoad(const Key& key, const std::function<Expected<Value>()>& load,
                            const std::function<std::string()>& what) {
        std::shared_ptr<InFlight> flight;
        std::uint64_t generation = 0;
        {
            std::unique_lock lock(m_mutex);
            if (auto it = m_entries.find(key); it != m_entries.end()) {
                ++m_hits;
                touch(it->second);
                return it->second.value;
            }
            if (auto it = m_inFlight.find(key); it != m_inFlight.end()) {
                std::shared_ptr<InFlight> other = it->second;
                ++m_hits;
                other->done.wait(lock, [&] { return other->finished; });
                return *other->result;
            }
            ++m_misses;
            flight = std::make_shared<InFlight>();
            m_inFlight.emplace(key, flight);
            generation = m_generation;
        }

        // Unlocked: a load takes milliseconds or more and other keys must stay available.
        std::optional<Expected<Ptr>> result;
        std::exception_ptr thrown;
        try {
            Expected<Value> loaded = load();
            if (loaded) result.emplace(std::make_shared<const Value>(std::move(loaded).value()));
            else result.emplace(loaded.error());
        } catch (...) {
            thrown = std::current_exception();
            result.emplace(Error::internal(what() + " failed with an exception."));
        }
        {
            std::lock_guard lock(m_mutex);
            if (result->ok() && generation == m_generation) insert(key, result->value());
            m_inFlight.erase(key);
            flight->result = result;
            flight->finished = true;
        }
        flight->done.notify_all();
        if (thrown) std::rethrow_exception(thrown);
        return std::move(*result);
    }

    /// The cached value or null; counts as a hit or a miss, loads nothing.
    Ptr find(const Key& key) {
        std::lock_guard lock(m_mutex);
        auto it = m_entries.find(key);
        if (it == m_entries.end()) {
            ++m_misses;
            return nullptr;
        }
        ++m_hits;
        touch(it->second);
        return it->second.value;
    }

    std::size_t budget() const { std::lock_guard lock(m_mutex); return m_budget; }
    void setBudget(std::size_t bytes) {  // evicts at once if over
        std::lock_guard lock(m_mutex);
        m_budget = bytes;
        evictTo(bytes);
    }
    std::size_t bytesUsed() const { std::lock_guard lock(m_mutex); return m_used; }
    std::size_t entryCount() const { std::lock_guard lock(m_mutex); return m_entries.size(); }
    std::size_t hits() const { std::lock_guard lock(m_mutex); return m_hits; }
    std::size_t misses() const { std::lock_guard lock(m_mutex); return m_misses; }
    void resetCounters() {
        std::lock_guard lock(m_mutex);
        m_hits = 0;
        m_misses = 0;
    }

    void clear() {
        std::lock_guard lock(m_mutex);
        m_entries.clear();
        m_lru.clear();
        m_used = 0;
        ++m_generation;
    }

    /// Drops every entry whose key satisfies pred.
    template <class Pred>
    void eraseIf(Pred pred) {
        std::lock_guard lock(m_mutex);
        for (auto it = m_lru.begin(); it != m_lru.end();) {
            if (!pred(*it)) {
                ++it;
                continue;
            }
            auto e = m_entries.find(*it);
            m_used -= e->second.bytes;
            m_entries.erase(e);
            it = m_lru.erase(it);
        }
        ++m_generation;
    }

private:
    struct Entry {
        Ptr value;
        std::size_t bytes = 0;
        typename std::list<Key>::iterator lru;  // position in m_lru (front: most recent)
    };
    struct InFlight {
        std::condition_variable done;
        bool finished = false;
        std::optional<Expected<Ptr>> result;
    };

    // These require the lock.
    void evictTo(std::size_t limit) {
        while (m_used > limit && !m_lru.empty()) {
            auto it = m_entries.find(m_lru.back());
            m_used -= it->second.bytes;
            m_entries.erase(it);
            m_lru.pop_back();
        }
    }
    void touch(Entry& e) { m_lru.splice(m_lru.begin(), m_lru, e.lru); }
    void insert(const Key& key, Ptr value) {
        const std::size_t bytes = value->byteSize();
        if (bytes > m_budget) return;  // larger than the whole budget: returned, not kept
        evictTo(m_budget - bytes);
        m_lru.push_front(key);
        m_entries.emplace(key, Entry{std::move(value), bytes, m_lru.begin()});
        m_used += bytes;
    }

    mutable std::mutex m_mutex;
    std::size_t m_budget = 0;
    std::size_t m_used = 0;
    std::size_t m_hits = 0;
    std::size_t m_misses = 0;
    std::uint64_t m_generation = 0;
    std::list<Key> m_lru;
    std::unordered_map<Key, Entry, Hash> m_entries;
    std::unordered_map<Key, std::shared_ptr<InFlight>, Hash> m_inFlight;
};

}  // namespace tl
