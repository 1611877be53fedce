#pragma once
// A field list described for editors: the same visitFields that loads and saves a type, walked by
// SchemaWriter, gives every field's key, kind, default, range, description and choices as JSON,
// so the studio's inspector lists every field (with its default when the file leaves it out) and
// gives each the widget its kind needs, without knowing the mode:
//
//   [{"key": "window", "kind": "int", "default": 16, "min": 1, "max": 1024,
//     "description": "Shutter window T+1 (input frames)"},
//    {"key": "camera", "kind": "choice", "default": "static", "choices": ["static", "panning"], ...},
//    {"key": "input", "kind": "object", "required": true, "fields": [...]},
//    {"key": "objects", "kind": "list", "default": [], "item": [...fields of one object...]}]
//
// Kinds: bool, int, number, string, color_space, choice, numbers (a list of numbers: a point, a
// rectangle, weights; "min"/"max" bound each value), points (a list of [x, y]), list (of objects,
// "item" their fields), object ("fields"), track (a keyframe track, core/keyframes), value
// (anything else). An optional field (std::optional) has "optional": true and a null default.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/document/fields.h"
#include "core/keyframes/track.h"

namespace tl {

template <class T>
nlohmann::json fieldSchema(const T& defaults = T{});

class SchemaWriter {
public:
    const nlohmann::json& fields() const { return m_fields; }

    template <class T>
    void field(const char* key, const T& v, const char* description = "") {
        add(key, v, description, false, static_cast<const Range<double>*>(nullptr));
    }
    template <class T, class R>
    void field(const char* key, const T& v, Range<R> range, const char* description = "") {
        add(key, v, description, false, &range);
    }
    template <class T>
    void required(const char* key, const T& v, const char* description = "") {
        add(key, v, description, true, static_cast<const Range<double>*>(nullptr));
    }
    template <class T, class R>
    void required(const char* key, const T& v, Range<R> range, const char* description = "") {
        add(key, v, description, true, &range);
    }
    template <class E>
    void choice(const char* key, const E& v, std::initializer_list<std::pair<const char*, E>> names,
                const char* description = "") {
        nlohmann::json f = {{"key", key}, {"kind", "choice"}, {"description", description}};
        nlohmann::json choices = nlohmann::json::array();
        for (auto& [n, e] : names) {
            choices.push_back(n);
            if (e == v) f["default"] = n;
        }
        f["choices"] = choices;
        m_fields.push_back(std::move(f));
    }

private:
    template <class T>
    struct IsNumberList : std::false_type {};
    template <class V, class A>
    struct IsNumberList<std::vector<V, A>> : std::is_arithmetic<V> {};
    template <class T>
    struct IsTrack : std::false_type {};
    template <class V>
    struct IsTrack<Track<V>> : std::true_type {};

    template <class T, class R>
    void add(const char* key, const T& v, const char* description, bool isRequired, const Range<R>* range) {
        nlohmann::json f = {{"key", key}, {"description", description}};
        if (isRequired) f["required"] = true;
        describe(f, v, range);
        m_fields.push_back(std::move(f));
    }

    template <class T, class R>
    static void describe(nlohmann::json& f, const T& v, const Range<R>* range) {
        if constexpr (std::is_same_v<T, bool>) {
            f["kind"] = "bool";
            f["default"] = v;
        } else if constexpr (std::is_arithmetic_v<T>) {
            f["kind"] = std::is_integral_v<T> ? "int" : "number";
            f["default"] = v;
            bound(f, range);
        } else if constexpr (std::is_same_v<T, std::string>) {
            f["kind"] = "string";
            f["default"] = v;
        } else if constexpr (std::is_same_v<T, ColorSpace>) {
            f["kind"] = "color_space";
            f["default"] = colorSpaceName(v);
        } else if constexpr (IsOptional<T>::value) {
            describe(f, v ? *v : typename T::value_type{}, range);
            f["optional"] = true;
            f["default"] = v ? f["default"] : nlohmann::json();
        } else if constexpr (IsTrack<T>::value) {
            f["kind"] = "track";
            f["default"] = nlohmann::json();
        } else if constexpr (IsVector<T>::value) {
            using E = typename T::value_type;
            if constexpr (std::is_arithmetic_v<E>) {
                f["kind"] = "numbers";
                bound(f, range);
            } else if constexpr (IsNumberList<E>::value) {
                f["kind"] = "points";
                bound(f, range);
            } else if constexpr (requires(SchemaWriter& w, const E& e) { visitFields(w, e); }) {
                f["kind"] = "list";
                f["item"] = fieldSchema<E>();
            } else {
                f["kind"] = "value";
            }
            f["default"] = defaultJson(v);
        } else if constexpr (requires(SchemaWriter& w) { visitFields(w, v); }) {
            f["kind"] = "object";
            f["fields"] = fieldSchema<T>(v);
        } else {
            f["kind"] = "value";
        }
    }

    template <class R>
    static void bound(nlohmann::json& f, const Range<R>* range) {
        if (!range) return;
        f["min"] = range->lo;
        f["max"] = range->hi;
    }

    /// The value as the document saves it (FieldWriter's own conversion).
    template <class T>
    static nlohmann::json defaultJson(const T& v) {
        FieldWriter w;
        w.field("v", v);
        return w.json()["v"];
    }

    nlohmann::json m_fields = nlohmann::json::array();
};

template <class T>
nlohmann::json fieldSchema(const T& defaults) {
    SchemaWriter w;
    visitFields(w, defaults);
    return w.fields();
}

/// The field of a schema at a document JSON pointer ("/objects/0/motion/type" walks list items
/// and objects); null when the pointer names no field.
nlohmann::json schemaFieldAt(const nlohmann::json& schema, const std::string& pointer);
/// The fields of the object at a document pointer: the root's for "", an object field's, a list
/// item's ("/objects/2"); null when the pointer names no object.
nlohmann::json schemaFieldsAt(const nlohmann::json& schema, const std::string& pointer);
/// A schema guessed from a JSON object's values, for documents whose mode declares none.
nlohmann::json schemaFromJson(const nlohmann::json& object);

}  // namespace tl
