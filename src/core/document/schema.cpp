#include "core/document/schema.h"

#include <algorithm>

namespace tl {

nlohmann::json schemaFieldAt(const nlohmann::json& schema, const std::string& pointer) {
    nlohmann::json::json_pointer ptr;
    try {
        ptr = nlohmann::json::json_pointer(pointer);
    } catch (const nlohmann::json::exception&) {
        return nullptr;
    }
    // Walk the pointer's tokens: a key picks a field of the current list of fields, an index
    // enters a list field's item (every item has the same fields).
    std::vector<std::string> tokens;
    for (auto p = ptr; !p.empty(); p = p.parent_pointer()) tokens.insert(tokens.begin(), p.back());
    const nlohmann::json* fields = &schema;
    const nlohmann::json* field = nullptr;
    for (const std::string& t : tokens) {
        if (field && (*field)["kind"] == "list" && !t.empty() && t.find_first_not_of("0123456789") == std::string::npos) {
            fields = &(*field)["item"];
            field = nullptr;
            continue;
        }
        if (field) {
            if ((*field)["kind"] != "object") return nullptr;
            fields = &(*field)["fields"];
        }
        if (!fields->is_array()) return nullptr;
        field = nullptr;
        for (const auto& f : *fields)
            if (f.value("key", "") == t) field = &f;
        if (!field) return nullptr;
    }
    return field ? *field : nlohmann::json();
}

nlohmann::json schemaFieldsAt(const nlohmann::json& schema, const std::string& pointer) {
    if (pointer.empty()) return schema;
    const std::size_t slash = pointer.rfind('/');
    const std::string last = pointer.substr(slash + 1);
    if (!last.empty() && last.find_first_not_of("0123456789") == std::string::npos) {
        const nlohmann::json list = schemaFieldAt(schema, pointer.substr(0, slash));
        return list.is_object() && list.value("kind", "") == "list" ? list["item"] : nlohmann::json();
    }
    const nlohmann::json f = schemaFieldAt(schema, pointer);
    return f.is_object() && f.value("kind", "") == "object" ? f["fields"] : nlohmann::json();
}

nlohmann::json schemaFromJson(const nlohmann::json& object) {
    nlohmann::json fields = nlohmann::json::array();
    if (!object.is_object()) return fields;
    for (auto it = object.begin(); it != object.end(); ++it) {
        nlohmann::json f = {{"key", it.key()}, {"description", ""}, {"default", *it}};
        const nlohmann::json& v = *it;
        if (v.is_boolean()) f["kind"] = "bool";
        else if (v.is_number_integer()) f["kind"] = "int";
        else if (v.is_number()) f["kind"] = "number";
        else if (v.is_string()) f["kind"] = "string";
        else if (v.is_object()) f["kind"] = "object", f["fields"] = schemaFromJson(v);
        else if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_number(); }))
            f["kind"] = "numbers";
        else if (v.is_array() && !v.empty() && v[0].is_object()) f["kind"] = "list", f["item"] = schemaFromJson(v[0]);
        else f["kind"] = "value";
        fields.push_back(std::move(f));
    }
    return fields;
}

}  // namespace tl
