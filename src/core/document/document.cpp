#include "core/document/document.h"

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/io/frame_source.h"

namespace tl {

namespace fs = std::filesystem;

std::string jsonTypeName(const nlohmann::json& j) {
    switch (j.type()) {
        case nlohmann::json::value_t::null: return "null";
        case nlohmann::json::value_t::object: return "an object";
        case nlohmann::json::value_t::array: return "a list";
        case nlohmann::json::value_t::string: return "a string";
        case nlohmann::json::value_t::boolean: return "a boolean";
        case nlohmann::json::value_t::number_integer:
        case nlohmann::json::value_t::number_unsigned:
        case nlohmann::json::value_t::number_float: return "a number";
        default: return "an unknown value";
    }
}

namespace {
std::map<int, Migration>& migrations() {
    static std::map<int, Migration> m;
    return m;
}
std::mutex g_migrationMutex;

/// Line and column of a byte offset, for parse errors.
std::string lineColumn(const std::string& text, std::size_t offset) {
    int line = 1, col = 1;
    for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') { ++line; col = 1; } else ++col;
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(col);
}
}  // namespace

void registerMigration(int from, Migration step) {
    std::lock_guard lock(g_migrationMutex);
    migrations()[from] = std::move(step);
}

std::string LoadedDocument::resolve(const std::string& relative) const {
    fs::path p(relative);
    if (p.is_absolute()) return p.lexically_normal().string();
    return (folder / p).lexically_normal().string();
}

Expected<LoadedDocument> parseDocument(const std::string& text, const std::string& path) {
    nlohmann::json root;
    try {
        root = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        std::string what = e.what();
        auto colon = what.find("parse error");
        std::string reason = what.substr(what.find_last_of(':') + 1);
        while (!reason.empty() && reason.front() == ' ') reason.erase(0, 1);
        (void)colon;
        return Error::badInput(quoted(path) + ": is not valid JSON at " + lineColumn(text, e.byte > 0 ? e.byte - 1 : 0) +
                               " (" + reason + ").");
    }
    JsonLocation at{path, ""};
    if (!root.is_object()) return at.error("must be a JSON object; found " + jsonTypeName(root) + ".");
    if (!root.contains("timelight"))
        return Error::badInput(quoted(path) + ": is not a timelight project (it has no \"timelight\" format field).");
    const auto& v = root["timelight"];
    if (!v.is_number_integer() || v.get<long long>() < 1)
        return at.child("timelight").error("must be a format version (a whole number from 1); found " + v.dump() + ".");
    long long format = v.get<long long>();
    if (format > kFormatVersion)
        return Error::badInput(quoted(path) + " was saved by a newer timelight (format " + std::to_string(format) +
                               "); this one reads formats " + std::to_string(kOldestFormatVersion) + "–" +
                               std::to_string(kFormatVersion) + ".");
    if (format < kOldestFormatVersion)
        return Error::badInput(quoted(path) + ": format " + std::to_string(format) +
                               " is too old for this timelight (it reads formats " +
                               std::to_string(kOldestFormatVersion) + "–" + std::to_string(kFormatVersion) + ").");
    for (int f = static_cast<int>(format); f < kFormatVersion; ++f) {
        Migration step;
        {
            std::lock_guard lock(g_migrationMutex);
            auto it = migrations().find(f);
            if (it != migrations().end()) step = it->second;
        }
        if (!step) return Error::internal(quoted(path) + ": no migration from format " + std::to_string(f) + ".");
        Status s = step(root, at);
        if (!s) return s.error();
        root["timelight"] = f + 1;
    }
    if (!root.contains("mode")) return at.error("has no \"mode\" field, which is required.");
    if (!root["mode"].is_string()) return at.child("mode").error("must be a string; found " + jsonTypeName(root["mode"]) + ".");

    LoadedDocument doc;
    doc.path = path;
    std::error_code ec;
    fs::path abs = fs::absolute(fs::path(path), ec);
    doc.folder = abs.parent_path();
    doc.format = kFormatVersion;
    doc.mode = root["mode"].get<std::string>();
    doc.root = std::move(root);
    return doc;
}

Expected<LoadedDocument> loadDocument(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return Error::badInput(quoted(path) + ": no such file.");
    if (fs::is_directory(path, ec)) return Error::badInput(quoted(path) + ": is a folder, not a project file.");
    auto size = fs::file_size(path, ec);
    if (!ec && size > (std::uintmax_t(64) << 20))
        return Error::badInput(quoted(path) + ": is " + std::to_string(size >> 20) +
                               " MiB; a project file is under 64 MiB (media belong in their own files).");
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error::badInput(quoted(path) + ": could not be opened for reading.");
    std::stringstream ss;
    ss << in.rdbuf();
    return parseDocument(ss.str(), path);
}

Status saveDocument(const std::string& path, const std::string& mode, const nlohmann::json& fields) {
    // "timelight" and "mode" first, for a reader opening the file by hand.
    nlohmann::ordered_json out;
    out["timelight"] = kFormatVersion;
    out["mode"] = mode;
    for (auto it = fields.begin(); it != fields.end(); ++it)
        if (it.key() != "timelight" && it.key() != "mode") out[it.key()] = it.value();
    return writeFileAtomically(path, out.dump(2) + "\n");
}

std::string relativeToProject(const std::string& mediaPath, const std::string& projectPath) {
    std::error_code ec;
    fs::path media = fs::absolute(mediaPath, ec).lexically_normal();
    fs::path folder = fs::absolute(projectPath, ec).parent_path().lexically_normal();
    fs::path rel = media.lexically_relative(folder);
    if (rel.empty()) return media.string();
    // Inside the project folder or one level beside it stays relative; further away, absolute.
    auto it = rel.begin();
    int ups = 0;
    for (; it != rel.end() && *it == ".."; ++it) ++ups;
    return ups <= 1 ? rel.string() : media.string();
}

ColorSpace MediaRef::effectiveColorSpace() const {
    if (colorSpace) return *colorSpace;
    if (isMoviePath(path)) return ColorSpace::rec709();
    return defaultColorSpaceForPath(path);
}

}  // namespace tl
