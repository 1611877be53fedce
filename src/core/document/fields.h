#pragma once
// One field list drives JSON load/save and validation (and, in the studio, sliders and presets):
// a type declares its fields once,
//
//   template <class V, FieldsOf<PsfParams> Self> void visitFields(V& v, Self& p) {
//       v.field("grow_px", p.growPx, Range{0.f, 8.f}, "Kernel margin (px)");
//       v.required("path", p.path, "Input media");
//   }
//
// and readFields()/writeFields() walk it. Optional fields keep their default when absent; a
// present field of the wrong type or out of range is an error naming the file, the JSON pointer
// and what was expected:  "shot.json": /effects/grow_px is 9; expected 0 to 8.
#include <nlohmann/json.hpp>

#include <concepts>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/color/transfer.h"
#include "core/error.h"

namespace tl {

/// Constrains a visitFields overload to one type, const or not (the writer visits const objects).
template <class Self, class T>
concept FieldsOf = std::same_as<std::remove_const_t<Self>, T>;

template <class T>
struct Range {
    T lo, hi;
};
template <class T>
Range(T, T) -> Range<T>;

/// Where a value sits: the file and its JSON pointer, for messages.
struct JsonLocation {
    std::string file;
    std::string pointer;  // "" for the root, else "/a/0/b"
    JsonLocation child(const std::string& key) const { return {file, pointer + "/" + key}; }
    JsonLocation child(std::size_t index) const { return {file, pointer + "/" + std::to_string(index)}; }
    std::string where() const { return pointer.empty() ? "the document" : pointer; }
    Error error(const std::string& problem) const { return Error::badInput(quoted(file) + ": " + where() + " " + problem); }
};

/// JSON's own name for a value's type, for "expected a number, found a string".
std::string jsonTypeName(const nlohmann::json& j);
/// A value as a message quotes it: at most about 60 characters and two levels deep, so a huge or
/// deeply nested value never makes a huge message (nor overflows the stack formatting one).
std::string jsonExcerpt(const nlohmann::json& j);
/// A string of a document (an id, a name) as a message quotes it: in JSON's quotes and escapes,
/// so a newline in it cannot split the message's one line, and cut as jsonExcerpt cuts.
std::string quotedValue(const std::string& s);

class FieldReader;
class FieldWriter;

template <class T>
Status readFields(const nlohmann::json& j, T& out, const JsonLocation& at);
template <class T>
nlohmann::json writeFields(const T& in);

/// Reads fields out of a JSON object; stops at the first error.
class FieldReader {
public:
    FieldReader(const nlohmann::json& j, JsonLocation at) : m_j(j), m_at(std::move(at)) {}
    const Status& status() const { return m_status; }

    template <class T>
    void field(const char* key, T& v, const char* /*description*/ = "") { read(key, v, false, static_cast<const Range<double>*>(nullptr)); }
    template <class T, class R>
    void field(const char* key, T& v, Range<R> range, const char* /*description*/ = "") {
        read(key, v, false, &range);
    }
    template <class T>
    void required(const char* key, T& v, const char* /*description*/ = "") { read(key, v, true, static_cast<const Range<double>*>(nullptr)); }
    template <class T, class R>
    void required(const char* key, T& v, Range<R> range, const char* /*description*/ = "") { read(key, v, true, &range); }
    /// An enum stored as one of a few strings.
    template <class E>
    void choice(const char* key, E& v, std::initializer_list<std::pair<const char*, E>> names, const char* = "") {
        if (!m_status.ok() || !m_j.contains(key)) return;
        const auto& x = m_j[key];
        JsonLocation at = m_at.child(key);
        std::string list;
        for (auto& [n, e] : names) list += (list.empty() ? "" : ", ") + std::string("\"") + n + "\"";
        if (!x.is_string()) return fail(at.error("must be one of " + list + "; found " + jsonTypeName(x) + "."));
        for (auto& [n, e] : names)
            if (x.get<std::string>() == n) { v = e; return; }
        fail(at.error("is " + quotedValue(x.get<std::string>()) + "; expected one of " + list + "."));
    }

private:
    template <class T, class R = T>
    void read(const char* key, T& v, bool isRequired, const Range<R>* range);
    template <class T, class R>
    Status readValue(const nlohmann::json& x, T& v, const JsonLocation& at, const Range<R>* range);
    void fail(Error e) { if (m_status.ok()) m_status = std::move(e); }

    const nlohmann::json& m_j;
    JsonLocation m_at;
    Status m_status;
};

/// Writes every field (defaults too, so a saved file says what it used).
class FieldWriter {
public:
    nlohmann::json& json() { return m_j; }
    template <class T>
    void field(const char* key, const T& v, const char* = "") { m_j[key] = toJson(v); }
    template <class T, class R>
    void field(const char* key, const T& v, Range<R>, const char* = "") { m_j[key] = toJson(v); }
    template <class T>
    void required(const char* key, const T& v, const char* = "") { m_j[key] = toJson(v); }
    template <class T, class R>
    void required(const char* key, const T& v, Range<R>, const char* = "") { m_j[key] = toJson(v); }
    template <class E>
    void choice(const char* key, const E& v, std::initializer_list<std::pair<const char*, E>> names, const char* = "") {
        for (auto& [n, e] : names)
            if (e == v) m_j[key] = n;
    }

private:
    template <class T>
    static nlohmann::json toJson(const T& v) {
        if constexpr (std::is_same_v<T, ColorSpace>) return colorSpaceName(v);
        else if constexpr (requires { visitFields(std::declval<FieldWriter&>(), v); }) return writeFields(v);
        else if constexpr (requires { v.begin(); v.end(); } && !std::is_same_v<T, std::string>) {
            nlohmann::json a = nlohmann::json::array();
            for (const auto& e : v) a.push_back(toJson(e));
            return a;
        } else if constexpr (requires { v.has_value(); *v; }) {
            return v ? toJson(*v) : nlohmann::json();
        } else return nlohmann::json(v);
    }
    nlohmann::json m_j = nlohmann::json::object();
};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};

template <class T, class R>
void FieldReader::read(const char* key, T& v, bool isRequired, const Range<R>* range) {
    if (!m_status.ok()) return;
    if (!m_j.is_object()) return fail(m_at.error("must be an object; found " + jsonTypeName(m_j) + "."));
    if (!m_j.contains(key)) {
        if (isRequired) fail(m_at.error("has no \"" + std::string(key) + "\" field, which is required."));
        return;
    }
    Status s = readValue(m_j[key], v, m_at.child(key), range);
    if (!s) fail(s.error());
}

template <class T, class R>
Status FieldReader::readValue(const nlohmann::json& x, T& v, const JsonLocation& at, const Range<R>* range) {
    if constexpr (std::is_same_v<T, bool>) {
        if (!x.is_boolean()) return at.error("must be true or false; found " + jsonTypeName(x) + ".");
        v = x.get<bool>();
    } else if constexpr (std::is_arithmetic_v<T>) {
        if (!x.is_number()) return at.error("must be a number; found " + jsonTypeName(x) + ".");
        if constexpr (std::is_integral_v<T>) {
            if (!x.is_number_integer()) return at.error("must be a whole number; found " + jsonExcerpt(x) + ".");
        }
        double d = x.get<double>();
        if (range && (d < double(range->lo) || d > double(range->hi))) {
            std::ostringstream os;
            os << "is " << jsonExcerpt(x) << "; expected " << range->lo << " to " << range->hi << ".";
            return at.error(os.str());
        }
        // Without a range of its own a value must still fit its type (no wrapped integer, no
        // float overflowing to infinity).
        if (d < double(std::numeric_limits<T>::lowest()) || d > double(std::numeric_limits<T>::max())) {
            std::ostringstream os;
            os << "is " << jsonExcerpt(x) << "; expected " << +std::numeric_limits<T>::lowest() << " to "
               << +std::numeric_limits<T>::max() << ".";
            return at.error(os.str());
        }
        v = x.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
        if (!x.is_string()) return at.error("must be a string; found " + jsonTypeName(x) + ".");
        v = x.get<std::string>();
    } else if constexpr (std::is_same_v<T, ColorSpace>) {
        auto cs = x.is_string() ? parseColorSpace(x.get<std::string>()) : std::nullopt;
        if (!cs) return at.error("must be a colour space (\"srgb\", \"rec709\", \"linear\", \"gamma2.2\"); found " + jsonExcerpt(x) + ".");
        v = *cs;
    } else if constexpr (IsOptional<T>::value) {
        if (x.is_null()) { v.reset(); return {}; }
        typename T::value_type inner{};
        Status s = readValue(x, inner, at, range);  // an optional value keeps its field's range
        if (!s) return s;
        v = std::move(inner);
    } else if constexpr (IsVector<T>::value) {
        if (!x.is_array()) return at.error("must be a list; found " + jsonTypeName(x) + ".");
        T out;
        out.reserve(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) {
            typename T::value_type e{};
            Status s = readValue(x[i], e, at.child(i), range);
            if (!s) return s;
            out.push_back(std::move(e));
        }
        v = std::move(out);
    } else {
        static_assert(requires { visitFields(std::declval<FieldReader&>(), v); }, "no visitFields for this type");
        return readFields(x, v, at);
    }
    return {};
}

template <class T>
Status readFields(const nlohmann::json& j, T& out, const JsonLocation& at) {
    if (!j.is_object()) return at.error("must be an object; found " + jsonTypeName(j) + ".");
    FieldReader r(j, at);
    visitFields(r, out);
    return r.status();
}

template <class T>
nlohmann::json writeFields(const T& in) {
    FieldWriter w;
    visitFields(w, in);
    return std::move(w.json());
}

}  // namespace tl
