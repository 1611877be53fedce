#pragma once
// The JSON base every mode's document shares:
//
//   { "timelight": 1, "mode": "shutter", ...mode fields... }
//
// "timelight" is the format version. Loading checks it (a newer file is refused with a message
// saying so; an older one is migrated one version at a time by the registered migrations), parses
// with line and column in errors, and remembers the project's folder: media paths in a document
// are relative to the project file. Saving is atomic (temporary file, fsync, rename).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "core/color/transfer.h"
#include "core/document/fields.h"
#include "core/error.h"

namespace tl {

/// The format version this build writes, and the oldest it reads.
constexpr int kFormatVersion = 1;
constexpr int kOldestFormatVersion = 1;

struct LoadedDocument {
    std::string path;                 // as given
    std::filesystem::path folder;     // absolute folder of the project file
    int format = kFormatVersion;      // after migration
    std::string mode;
    nlohmann::json root;

    JsonLocation at(const std::string& pointer = "") const { return {path, pointer}; }
    /// A path from the document, made absolute against the project folder.
    std::string resolve(const std::string& relative) const;
};

/// The largest project file read (media belong in their own files).
constexpr std::uint64_t kMaxProjectBytes = std::uint64_t(64) << 20;
/// The deepest nesting of lists and objects a project may have (real ones need under 10).
constexpr std::size_t kMaxJsonDepth = 256;

/// Parse JSON text, refusing a key repeated in one object, nesting deeper than kMaxJsonDepth and
/// numbers beyond a double, each with the JSON pointer where it happens; `path` names the text.
Expected<nlohmann::json> parseJsonStrictly(const std::string& text, const std::string& path);

/// Read and check a project file. Errors: missing or unreadable file, not a regular file, over
/// 64 MiB, invalid JSON (line and column), a duplicate key, nesting too deep, a number beyond a
/// double, not an object, no "timelight" or "mode", a format newer than this build reads.
Expected<LoadedDocument> loadDocument(const std::string& path);

/// Parse already-read text as a project (the same checks); `path` names it in messages.
Expected<LoadedDocument> parseDocument(const std::string& text, const std::string& path);

/// Write a document (pretty-printed, with "timelight" and "mode" first) atomically.
Status saveDocument(const std::string& path, const std::string& mode, const nlohmann::json& fields);

/// A path as it should be stored in a project saved at projectPath: relative to its folder
/// when the media lies inside it or beside it, otherwise absolute.
std::string relativeToProject(const std::string& mediaPath, const std::string& projectPath);

/// One migration step: rewrites a document of format `from` into format from + 1.
using Migration = std::function<Status(nlohmann::json& root, const JsonLocation& at)>;
void registerMigration(int from, Migration step);

/// A media input of a document: a file (still, movie or sequence pattern) and its colour-space
/// tag; the tag defaults by extension (EXR/HDR linear, movies Rec.709, others sRGB).
struct MediaRef {
    std::string path;
    std::optional<ColorSpace> colorSpace;

    ColorSpace effectiveColorSpace() const;
    bool operator==(const MediaRef&) const = default;
};

template <class V, FieldsOf<MediaRef> Self>
void visitFields(V& v, Self& m) {
    v.required("path", m.path, "Media file, movie or sequence pattern, relative to the project");
    v.field("color_space", m.colorSpace, "Transfer of the stored values (srgb, rec709, linear, gammaN)");
}

}  // namespace tl
