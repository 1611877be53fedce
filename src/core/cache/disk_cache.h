#pragma once
// Derived data on disk (DESIGN.md "Documents"): capture bundles, propagated masks, diffused maps,
// optical flow. They live in a cache folder beside the project ("shot.retime.json" →
// "shot.retime.cache/"), one entry folder per kind of data, keyed by a hash of everything the data
// was made from. An entry is written into a temporary folder and renamed into place only when
// complete, with a manifest that repeats its key: a half-written entry, or one copied in from
// another project or made by other settings, is never found, so it is rebuilt, never used. An
// entry with the same key is the same data wherever it was made: a project saved under another
// name takes its entries along (shareCacheEntries, hard links), and data that depends on its
// media alone is found in another project's cache beside it (findCacheEntryBeside).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace tl {

struct LoadedDocument;

/// A 64-bit FNV-1a hash built from the inputs of some derived data; hex() names the entry.
class CacheKey {
public:
    CacheKey& add(std::string_view bytes);
    CacheKey& addJson(const nlohmann::json& value) { return add(std::string_view(value.dump())); }
    CacheKey& add(std::int64_t value);
    CacheKey& add(double value);
    /// The media's identity (absolute path, size, modification time): edits make a new key.
    CacheKey& addMedia(const std::string& path);
    std::uint64_t value() const { return m_hash; }
    std::string hex() const;  // 16 hex digits

private:
    std::uint64_t m_hash = 0xcbf29ce484222325ull;
};

/// Any name (an object id a user typed: "car/../../x", "my car") as one safe file name: ASCII
/// letters, digits, '-' and '_' are kept, every other byte becomes %XX (so "." and "/" cannot
/// survive, and different names stay different); a result over 80 characters keeps its first 60
/// and adds a hash of the whole name.
std::string pathSafeName(std::string_view name);

/// True when `kind` can name an entry folder: 1 to 120 characters of letters, digits, '-', '_'
/// and '%' (what pathSafeName makes). Every function below refuses other kinds, so no name from
/// a document can reach outside the cache folder.
bool isSafeCacheKind(std::string_view kind);

/// The cache folder for a project file: its path without ".json", plus ".cache".
std::filesystem::path projectCacheFolder(const std::filesystem::path& projectFile);

/// The cache folder of a loaded document: projectCacheFolder of its file inside doc.folder. A
/// document known only by a name (the studio's untitled projects: path "Untitled 1a2b3c4d",
/// folder their own folder in the user's cache) keeps its cache in that folder, never in the
/// working directory.
std::filesystem::path documentCacheFolder(const LoadedDocument& doc);

/// The complete entry `kind` with this key in `cacheFolder`, or nullopt when it is missing,
/// incomplete or was made from other inputs.
std::optional<std::filesystem::path> findCacheEntry(const std::filesystem::path& cacheFolder,
                                                    const std::string& kind, const CacheKey& key);

/// The complete entry `kind` in `cacheFolder` whatever its key, or nullopt: the data an edit
/// made stale, which a writer may take the still valid part of (retime masks before a correction).
std::optional<std::filesystem::path> findCacheEntryOfKind(const std::filesystem::path& cacheFolder,
                                                          const std::string& kind);

/// Writes one entry: fill dir() with files, then commit(); destroyed uncommitted, it removes its
/// temporary folder (cancel, error). commit() replaces any older entry of the same kind.
class CacheEntryWriter {
public:
    static Expected<CacheEntryWriter> begin(const std::filesystem::path& cacheFolder, const std::string& kind,
                                            const CacheKey& key);
    CacheEntryWriter(CacheEntryWriter&& other) noexcept;
    CacheEntryWriter& operator=(CacheEntryWriter&&) = delete;
    ~CacheEntryWriter();

    const std::filesystem::path& dir() const { return m_tmp; }
    /// Put a file of another complete entry into this one as `name`: a hard link where the file
    /// system allows (entries are never edited in place), else a copy.
    Status take(const std::filesystem::path& file, const std::string& name);
    /// Write the manifest (`info` plus the key), rename into place; returns the final folder.
    Expected<std::filesystem::path> commit(nlohmann::json info = nlohmann::json::object());

private:
    CacheEntryWriter() = default;
    std::filesystem::path m_folder, m_tmp;
    std::string m_kind;
    std::string m_key;
};

/// The manifest of a complete entry (what commit() was given), or an error naming the file.
Expected<nlohmann::json> readCacheManifest(const std::filesystem::path& entry);

/// A complete entry `kind` with this key in another cache folder beside `cacheFolder` (the other
/// "*.cache" folders of its parent, in name order), or nullopt. Only for data made from its key's
/// inputs alone, nothing of the project's own: a second project on the same media (a Save As
/// copy) finds what the first one made.
std::optional<std::filesystem::path> findCacheEntryBeside(const std::filesystem::path& cacheFolder,
                                                          const std::string& kind, const CacheKey& key);

/// Make a complete entry of another cache folder the entry of its kind in `cacheFolder`, with its
/// key and manifest: hard links to its files where the file system allows (no space, no time),
/// copies elsewhere; complete-or-absent like a commit, and it replaces an older entry of the kind.
/// Returns the new entry.
Expected<std::filesystem::path> adoptCacheEntry(const std::filesystem::path& entry,
                                                const std::filesystem::path& cacheFolder);

/// Give `to` every complete entry of `from` that `to` does not hold with the same key (each by
/// adoptCacheEntry): a project saved under another name or in another folder keeps its derived
/// data. Temporary and incomplete entries are left behind. A missing `from` is nothing to do.
Status shareCacheEntries(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace tl
