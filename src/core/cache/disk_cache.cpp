// Cache entries on disk: see disk_cache.h. An entry folder is "<kind>/" holding the files and
// "manifest.json" ({"kind", "key", "info"}), which is written last.
#include "core/cache/disk_cache.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include <unistd.h>

#include "core/document/document.h"
#include "core/io/atomic_file.h"
#include "core/io/frame_source.h"

namespace tl {

namespace fs = std::filesystem;

namespace {
constexpr const char* kManifest = "manifest.json";
std::atomic<int> g_serial{0};

fs::path temporaryEntryFolder(const fs::path& cacheFolder, const std::string& kind) {
    return cacheFolder / ("." + kind + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_serial++));
}

/// Rename a complete temporary entry folder (manifest written) into place as `kind`.
Expected<fs::path> placeEntry(const fs::path& cacheFolder, const std::string& kind, const fs::path& tmp) {
    const fs::path final = cacheFolder / kind;
    std::error_code ec;
    // Move the old entry aside first so the rename below never meets a non-empty folder.
    const fs::path old = cacheFolder / ("." + kind + ".old-" + std::to_string(::getpid()) + "-" + std::to_string(g_serial++));
    if (fs::exists(final, ec)) fs::rename(final, old, ec);
    if (ec) return Error::badInput(quoted(final.string()) + ": cannot replace the old cache entry (" + ec.message() + ").");
    fs::rename(tmp, final, ec);
    if (ec) return Error::badInput(quoted(final.string()) + ": cannot store the cache entry (" + ec.message() + ").");
    fs::remove_all(old, ec);
    return final;
}

/// The same folder, however it is written (relative, "..", symbolic links).
bool sameFolder(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

/// `from` as `to`: a hard link where the file system allows, else a copy.
std::error_code linkOrCopy(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::create_hard_link(from, to, ec);
    if (ec) {
        ec.clear();
        fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    }
    return ec;
}

/// The manifest's kind and key when `entry` is a complete entry named after its kind.
std::optional<std::pair<std::string, std::string>> entryIdentity(const fs::path& entry) {
    std::error_code ec;
    if (!fs::is_directory(entry, ec)) return std::nullopt;
    Expected<nlohmann::json> m = readCacheManifest(entry);
    if (!m || !m->is_object()) return std::nullopt;
    std::string kind = m->value("kind", ""), key = m->value("key", "");
    if (!isSafeCacheKind(kind) || key.empty() || entry.filename() != kind) return std::nullopt;
    return std::make_pair(kind, key);
}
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

std::string pathSafeName(std::string_view name) {
    static const char* kHex = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : name) {
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_') {
            out += static_cast<char>(c);
        } else {
            out += '%';
            out += kHex[c >> 4];
            out += kHex[c & 15];
        }
    }
    if (out.size() > 80) out = out.substr(0, 60) + "%" + CacheKey().add(name).hex();
    return out;
}

bool isSafeCacheKind(std::string_view kind) {
    if (kind.empty() || kind.size() > 120) return false;
    for (unsigned char c : kind)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '%'))
            return false;
    return true;
}

fs::path projectCacheFolder(const fs::path& projectFile) {
    fs::path p = projectFile;
    if (p.extension() == ".json") p.replace_extension();
    p += ".cache";
    return p;
}

fs::path documentCacheFolder(const LoadedDocument& doc) {
    const fs::path file(doc.path);
    if (doc.folder.empty() || file.is_absolute()) return projectCacheFolder(file);
    return projectCacheFolder(doc.folder / file.filename());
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
    if (!isSafeCacheKind(kind)) return std::nullopt;
    const fs::path entry = cacheFolder / kind;
    std::error_code ec;
    if (!fs::is_directory(entry, ec)) return std::nullopt;
    Expected<nlohmann::json> manifest = readCacheManifest(entry);
    if (!manifest) return std::nullopt;
    const nlohmann::json& m = *manifest;
    if (m.value("kind", "") != kind || m.value("key", "") != key.hex()) return std::nullopt;
    return entry;
}

std::optional<fs::path> findCacheEntryOfKind(const fs::path& cacheFolder, const std::string& kind) {
    if (!isSafeCacheKind(kind)) return std::nullopt;
    const fs::path entry = cacheFolder / kind;
    const auto id = entryIdentity(entry);
    if (!id || id->first != kind) return std::nullopt;
    return entry;
}

Expected<CacheEntryWriter> CacheEntryWriter::begin(const fs::path& cacheFolder, const std::string& kind,
                                                   const CacheKey& key) {
    if (!isSafeCacheKind(kind))
        return Error::internal(quoted(cacheFolder.string()) + ": \"" + kind + "\" cannot name a cache entry.");
    std::error_code ec;
    fs::create_directories(cacheFolder, ec);
    if (ec)
        return Error::badInput(quoted(cacheFolder.string()) + ": cannot create the cache folder (" + ec.message() + ").");
    CacheEntryWriter w;
    w.m_folder = cacheFolder;
    w.m_kind = kind;
    w.m_key = key.hex();
    w.m_tmp = temporaryEntryFolder(cacheFolder, kind);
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

Status CacheEntryWriter::take(const fs::path& file, const std::string& name) {
    if (m_tmp.empty()) return Error::internal("cache entry already committed");
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." || name == kManifest)
        return Error::internal("\"" + name + "\" cannot name a file of a cache entry.");
    if (std::error_code ec = linkOrCopy(file, m_tmp / name))
        return Error::badInput(quoted((m_tmp / name).string()) + ": cannot store the cache entry (" + ec.message() + ").");
    return {};
}

Expected<fs::path> CacheEntryWriter::commit(nlohmann::json info) {
    if (m_tmp.empty()) return Error::internal("cache entry committed twice");
    nlohmann::json manifest = {{"kind", m_kind}, {"key", m_key}, {"info", std::move(info)}};
    if (Status s = writeFileAtomically((m_tmp / kManifest).string(), manifest.dump(2) + "\n"); !s) return s.error();
    auto final = placeEntry(m_folder, m_kind, m_tmp);
    if (final) m_tmp.clear();
    return final;
}

std::optional<fs::path> findCacheEntryBeside(const fs::path& cacheFolder, const std::string& kind, const CacheKey& key) {
    if (!isSafeCacheKind(kind)) return std::nullopt;
    const fs::path parent = cacheFolder.parent_path().empty() ? fs::path(".") : cacheFolder.parent_path();
    std::vector<fs::path> others;
    std::error_code ec;
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path& p = it->path();
        std::error_code dirEc;
        if (p.extension() == ".cache" && p.filename() != cacheFolder.filename() && it->is_directory(dirEc))
            others.push_back(p);
    }
    std::sort(others.begin(), others.end());
    for (const fs::path& other : others)
        if (auto found = findCacheEntry(other, kind, key)) return found;
    return std::nullopt;
}

Expected<fs::path> adoptCacheEntry(const fs::path& entry, const fs::path& cacheFolder) {
    auto manifest = readCacheManifest(entry);
    if (!manifest) return manifest.error();
    const auto id = entryIdentity(entry);
    if (!id) return Error::badInput(quoted(entry.string()) + ": is not a complete cache entry.");
    const std::string& kind = id->first;
    std::error_code ec;
    fs::create_directories(cacheFolder, ec);
    if (ec)
        return Error::badInput(quoted(cacheFolder.string()) + ": cannot create the cache folder (" + ec.message() + ").");
    const fs::path tmp = temporaryEntryFolder(cacheFolder, kind);
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    if (ec) return Error::badInput(quoted(tmp.string()) + ": cannot create a cache entry (" + ec.message() + ").");
    struct RemoveUnlessPlaced {
        fs::path dir;
        ~RemoveUnlessPlaced() {
            std::error_code e;
            if (!dir.empty()) fs::remove_all(dir, e);
        }
    } guard{tmp};
    // Entries are written once and replaced by renaming, never edited in place: a hard link is
    // as good as a copy.
    for (fs::recursive_directory_iterator it(entry, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path rel = it->path().lexically_relative(entry);
        const fs::path target = tmp / rel;
        std::error_code fileEc;
        if (it->is_directory(fileEc)) {
            fs::create_directories(target, fileEc);
        } else if (rel != kManifest) {
            fileEc = linkOrCopy(it->path(), target);
        }
        if (fileEc)
            return Error::badInput(quoted(target.string()) + ": cannot store the cache entry (" + fileEc.message() + ").");
    }
    if (ec) return Error::badInput(quoted(entry.string()) + ": cannot read the cache entry (" + ec.message() + ").");
    // The manifest last, as a commit writes it: until it is there the entry is incomplete.
    if (Status s = writeFileAtomically((tmp / kManifest).string(), manifest->dump(2) + "\n"); !s) return s.error();
    auto final = placeEntry(cacheFolder, kind, tmp);
    if (final) guard.dir.clear();
    return final;
}

Status shareCacheEntries(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    if (!fs::is_directory(from, ec) || sameFolder(from, to)) return {};
    std::vector<fs::path> entries;
    for (fs::directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename().string().rfind(".", 0) != 0) entries.push_back(it->path());  // not a temporary
    std::sort(entries.begin(), entries.end());
    for (const fs::path& e : entries) {
        const auto id = entryIdentity(e);
        if (!id) continue;
        const auto there = entryIdentity(to / id->first);
        if (there && there->second == id->second) continue;
        if (auto adopted = adoptCacheEntry(e, to); !adopted) return adopted.error();
    }
    return {};
}

}  // namespace tl
