#include "core/document/document.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "core/document/pointer_text.h"
#include "core/io/atomic_file.h"
#include "core/io/frame_source.h"
#include "core/io/regular_file.h"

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
/// The longest prefix of s of at most n bytes that ends between two UTF-8 characters: dump()
/// throws on a cut character (found by the shutter_project fuzz target: a cut "\uAAAA").
std::size_t utf8Cut(const std::string& s, std::size_t n) {
    if (n >= s.size()) return s.size();
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    return n;
}
/// Appends a short rendering of j to out (compact, as dump() writes it), never descending more than two levels and stopping
/// once out holds about kExcerptChars: a message quotes a value, never a whole (or a hostile) tree.
constexpr std::size_t kExcerptChars = 60;
void appendExcerpt(std::string& out, const nlohmann::json& j, int depth) {
    if (out.size() > kExcerptChars) return;
    if (j.is_string()) {
        const std::string& s = j.get_ref<const std::string&>();
        if (s.size() <= kExcerptChars) {
            out += nlohmann::json(s).dump();
            return;
        }
        out += nlohmann::json(s.substr(0, utf8Cut(s, kExcerptChars))).dump() + "...";
        return;
    }
    if (!j.is_structured()) {
        out += j.dump();
        return;
    }
    const bool object = j.is_object();
    if (j.empty()) {
        out += object ? "{}" : "[]";
        return;
    }
    if (depth >= 2) {
        out += object ? "{...}" : "[...]";
        return;
    }
    out += object ? "{" : "[";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (out.size() > kExcerptChars) {
            out += ",...";
            break;
        }
        if (!first) out += ",";
        first = false;
        if (object) out += nlohmann::json(it.key()).dump() + ":";
        appendExcerpt(out, *it, depth + 1);
    }
    out += object ? "}" : "]";
}
}  // namespace

std::string jsonExcerpt(const nlohmann::json& j) {
    std::string out;
    appendExcerpt(out, j, 0);
    if (out.size() > kExcerptChars + 20) out = out.substr(0, utf8Cut(out, kExcerptChars + 17)) + "...";
    return out;
}

std::string quotedValue(const std::string& s) { return jsonExcerpt(nlohmann::json(s)); }

std::string pointerInMessage(const std::string& pointer) {
    std::string out;
    std::size_t tokenChars = 0;
    for (unsigned char c : pointer) {
        // Characters are counted, not bytes: a cut never splits one.
        if (c == '/') tokenChars = 0;
        else if ((c & 0xC0) != 0x80 && ++tokenChars == kExcerptChars + 1) out += "...";
        if (tokenChars > kExcerptChars) continue;
        if (c == '\n') out += "\\n";
        else if (c == '\r') out += "\\r";
        else if (c == '\t') out += "\\t";
        else if (c < 0x20 || c == 0x7f) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
            out += escaped;
        } else out += static_cast<char>(c);
    }
    return out;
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

namespace {

/// A JSON pointer token: "~" and "/" escaped (RFC 6901).
std::string pointerToken(const std::string& key) {
    std::string t;
    for (char c : key) {
        if (c == '~') t += "~0";
        else if (c == '/') t += "~1";
        else t += c;
    }
    return t;
}

/// Builds the DOM as nlohmann's own parser does, and refuses what it would accept silently or
/// could not survive: a key given twice in one object (the parser keeps the last), nesting deeper
/// than kMaxJsonDepth (later recursive walks, the serializer among them, would overflow the
/// stack), and numbers beyond a double (nlohmann reports those as out_of_range, not as a parse
/// error). It knows the JSON pointer of every value it sees, so each error names where.
class StrictSax {
public:
    using Json = nlohmann::json;
    explicit StrictSax(Json& root) : m_dom(root, false) {}

    std::optional<Error> error;
    std::size_t errorByte = 0;
    const std::string* text = nullptr;
    const std::string* path = nullptr;

    bool null() { return value() && m_dom.null(); }
    bool boolean(bool b) { return value() && m_dom.boolean(b); }
    bool number_integer(Json::number_integer_t v) { return value() && m_dom.number_integer(v); }
    bool number_unsigned(Json::number_unsigned_t v) { return value() && m_dom.number_unsigned(v); }
    bool number_float(Json::number_float_t v, const Json::string_t& s) { return value() && m_dom.number_float(v, s); }
    bool string(Json::string_t& v) { return value() && m_dom.string(v); }
    bool binary(Json::binary_t& v) { return value() && m_dom.binary(v); }
    bool start_object(std::size_t n) { return open(true) && m_dom.start_object(n); }
    bool start_array(std::size_t n) { return open(false) && m_dom.start_array(n); }
    bool end_object() { m_stack.pop_back(); return m_dom.end_object(); }
    bool end_array() { m_stack.pop_back(); return m_dom.end_array(); }
    bool key(Json::string_t& k) {
        Frame& f = m_stack.back();
        f.key = k;
        if (!f.keys.insert(k).second) {
            error = JsonLocation{*path, pointer()}.error("is given twice; a key may appear once in an object.");
            return false;
        }
        return m_dom.key(k);
    }
    bool parse_error(std::size_t byte, const std::string& token, const nlohmann::detail::exception& e) {
        if (error) return false;
        errorByte = byte;
        if (e.id == 406) {  // out_of_range.406: a number overflowing a double
            std::string shown = token.size() > 40 ? token.substr(0, 37) + "..." : token;
            error = JsonLocation{*path, pointerOfNext()}.error(
                "is " + shown + ", beyond the range of numbers a project may hold (about ±1.8e308).");
            return false;
        }
        std::string what = e.what();
        std::string reason = what.substr(what.find_last_of(':') + 1);
        while (!reason.empty() && reason.front() == ' ') reason.erase(0, 1);
        error = Error::badInput(quoted(*path) + ": is not valid JSON at " + lineColumn(*text, byte > 0 ? byte - 1 : 0) +
                                " (" + reason + ").");
        return false;
    }

private:
    struct Frame {
        bool object = false;
        std::size_t count = 0;  // arrays: elements begun
        std::string key;        // objects: the key of the value being read
        std::set<std::string> keys;
    };

    /// A value begins: arrays count it, so the pointer names it.
    bool value() {
        if (!m_stack.empty() && !m_stack.back().object) ++m_stack.back().count;
        return true;
    }
    bool open(bool object) {
        value();
        if (m_stack.size() >= kMaxJsonDepth) {
            error = JsonLocation{*path, pointer()}.error("nests lists and objects deeper than " +
                                                         std::to_string(kMaxJsonDepth) + " levels.");
            return false;
        }
        m_stack.push_back(Frame{object, 0, {}, {}});
        return true;
    }
    /// The pointer of the value being read, as a message shows it.
    std::string pointer() const {
        std::string p;
        for (const Frame& f : m_stack) {
            p += '/';
            p += f.object ? pointerToken(f.key) : std::to_string(f.count - 1);
        }
        return pointerInMessage(p);
    }
    /// The pointer of the value the lexer stopped in (not yet counted), as a message shows it.
    std::string pointerOfNext() const {
        std::string p;
        for (std::size_t i = 0; i < m_stack.size(); ++i) {
            const Frame& f = m_stack[i];
            const bool last = i + 1 == m_stack.size();
            p += '/';
            p += f.object ? pointerToken(f.key) : std::to_string(last ? f.count : f.count - 1);
        }
        return pointerInMessage(p);
    }

    nlohmann::detail::json_sax_dom_parser<Json> m_dom;
    std::vector<Frame> m_stack;
};

}  // namespace

Expected<nlohmann::json> parseJsonStrictly(const std::string& text, const std::string& path) {
    nlohmann::json root;
    StrictSax sax(root);
    sax.text = &text;
    sax.path = &path;
    bool ok = false;
    try {
        ok = nlohmann::json::sax_parse(text, &sax, nlohmann::json::input_format_t::json, true);
    } catch (const nlohmann::json::exception& e) {
        return Error::badInput(quoted(path) + ": is not valid JSON (" + e.what() + ").");
    }
    if (sax.error) return *sax.error;
    if (!ok) return Error::badInput(quoted(path) + ": is not valid JSON.");
    return root;
}

Expected<LoadedDocument> parseDocument(const std::string& text, const std::string& path) {
    auto parsed = parseJsonStrictly(text, path);
    if (!parsed) return parsed.error();
    nlohmann::json root = std::move(*parsed);
    JsonLocation at{path, ""};
    if (!root.is_object()) return at.error("must be a JSON object; found " + jsonTypeName(root) + ".");
    if (!root.contains("timelight"))
        return Error::badInput(quoted(path) + ": is not a timelight project (it has no \"timelight\" format field).");
    const auto& v = root["timelight"];
    if (!v.is_number_integer() || v.get<long long>() < 1)
        return at.child("timelight").error("must be a format version (a whole number from 1); found " + jsonExcerpt(v) + ".");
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
    // A regular file only, read through one descriptor with the size limit applied to what is
    // read: a device or FIFO named as a project has no size to check beforehand.
    auto text = readRegularFile(path, kMaxProjectBytes, "a project file is under 64 MiB (media belong in their own files)");
    if (!text) {
        std::error_code ec;
        if (fs::is_directory(path, ec)) return Error::badInput(quoted(path) + ": is a folder, not a project file.");
        return text.error();
    }
    return parseDocument(*text, path);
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
