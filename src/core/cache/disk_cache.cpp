// Cache entries on disk: see disk_cache.h. An entry folder is "<kind>/" holding the files and
// "manifest.json" ({"kind", "key", "info"}), which is written last.
#include "core/cache/disk_cache.h"

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "core/io/atomic_file.h"
#include "core/io/frame_source.h"

namespace tl {

namespace fs = std::filesystem;

namespace {
constexpr const char* kManifest = "manifest.json";
std::atomic<int> g_serial{0};
}  // namespace

CacheKey& CacheKey::add(std::string_view bytes) {
    // Length first, so ("ab","c") and ("a","bc") differ.
    std::uint64_t n = bytes.size();
    for (int i = 0; i < 8; ++i) {
        m_hash ^= (n >> (8 * i)) & 0xffu;
        m_hash *= 0x100000001b3ull;
    }
    for (unsigned char c : bytes) {
        m_hash ^= c;
        m_hash *= 0x100000001b3ull;
    }
    return *this;
}

CacheKey& CacheKey::add(std::int64_t value) { return add(std::string_view(std::to_string(value))); }

CacheKey& CacheKey::add(double value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", value);
    return add(std::string_view(buf));
}

CacheKey& CacheKey::addMedia(const std::string& path) { return add(std::string_view(mediaIdentity(path))); }

std::string CacheKey::hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(m_hash));
    return buf;
}

fs::path projectCacheFolder(const fs::path& projectFile) {
    fs::path p = projectFile;
    if (p.extension() == ".json") p.replace_extension();
    p += ".cache";
    return p;
}

Expected<nlohmann::json> readCacheManifest(const fs::path& entry) {
    const fs::path file = entry / kManifest;
    std::ifstream in(file);
    if (!in) return Error::badInput(quoted(file.string()) + ": the cache entry has no manifest.");
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object())
        return Error::badInput(quoted(file.string()) + ": the cache manifest is not valid JSON.");
    return j;
}

std::optional<fs::path> findCacheEntry(const fs::path& cacheFolder, const std::string& kind, const CacheKey& key) {
    const fs::path entry = cacheFolder / kind;
    std::error_code ec;
    if (!fs::is_directory(entry, ec)) return std::nullopt;
    Expected<nlohmann::json> manifest = readCacheManifest(entry);
    if (!manifest) return std::nullopt;
    const nlohmann::json& m = *manifest;
    if (m.value("kind", "") != kind || m.value("key", "") != key.hex()) return std::nullopt;
    return entry;
}

Expected<CacheEntryWriter> CacheEntryWriter::begin(const fs::path& cacheFolder, const std::string& kind,
                                                   const CacheKey& key) {
    std::error_code ec;
    fs::create_directories(cacheFolder, ec);
    if (ec)
        return Error::badInput(quoted(cacheFolder.string()) + ": cannot create the cache folder (" + ec.message() + ").");
    CacheEntryWriter w;
    w.m_folder = cacheFolder;
    w.m_kind = kind;
    w.m_key = key.hex();
    w.m_tmp = cacheFolder / ("." + kind + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_serial++));
    fs::remove_all(w.m_tmp, ec);
    fs::create_directories(w.m_tmp, ec);
    if (ec) return Error::badInput(quoted(w.m_tmp.string()) + ": cannot create a cache entry (" + ec.message() + ").");
    return w;
}

CacheEntryWriter::CacheEntryWriter(CacheEntryWriter&& o) noexcept
    : m_folder(std::move(o.m_folder)), m_tmp(std::move(o.m_tmp)), m_kind(std::move(o.m_kind)), m_key(std::move(o.m_key)) {
    o.m_tmp.clear();
}

CacheEntryWriter::~CacheEntryWriter() {
    if (m_tmp.empty()) return;
    std::error_code ec;
    fs::remove_all(m_tmp, ec);
}

Expected<fs::path> CacheEntryWriter::commit(nlohmann::json info) {
    if (m_tmp.empty()) return Error::internal("cache entry committed twice");
    nlohmann::json manifest = {{"kind", m_kind}, {"key", m_key}, {"info", std::move(info)}};
    if (Status s = writeFileAtomically((m_tmp / kManifest).string(), manifest.dump(2) + "\n"); !s) return s.error();
    const fs::path final = m_folder / m_kind;
    std::error_code ec;
    // Move the old entry aside first so the rename below never meets a non-empty folder.
    const fs::path old = m_folder / ("." + m_kind + ".old-" + std::to_string(::getpid()) + "-" + std::to_string(g_serial++));
    if (fs::exists(final, ec)) fs::rename(final, old, ec);
    if (ec) return Error::badInput(quoted(final.string()) + ": cannot replace the old cache entry (" + ec.message() + ").");
    fs::rename(m_tmp, final, ec);
    if (ec) return Error::badInput(quoted(final.string()) + ": cannot store the cache entry (" + ec.message() + ").");
    m_tmp.clear();
    fs::remove_all(old, ec);
    return final;
}

}  // namespace tl
