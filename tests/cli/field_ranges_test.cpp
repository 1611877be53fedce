// Every numeric field of every mode has a range, and a value outside it is refused before any
// media is opened, by the mode's own render, with the field's JSON pointer. The test walks the
// field lists the modes publish (ModeInfo::schema, made from the same visitFields that loads a
// document), so a field added later is covered without editing this file.
#include <gtest/gtest.h>

#include <cmath>

#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "support/test_support.h"

namespace tl {

namespace {

using nlohmann::json;

/// An object holding only the required fields of a field list, each at its default (a string:
/// a media path that does not exist, so a render that got past the document would fail there).
json minimalObject(const json& fields);

json minimalValue(const json& f) {
    const std::string kind = f.value("kind", "");
    if (kind == "object") return minimalObject(f["fields"]);
    if (kind == "list") return json::array();
    if (kind == "string") return "absent-input.png";
    return f.contains("default") && !f["default"].is_null() ? f["default"] : json();
}

json minimalObject(const json& fields) {
    json o = json::object();
    for (const json& f : fields)
        if (f.value("required", false)) o[f["key"].get<std::string>()] = minimalValue(f);
    return o;
}

/// One step from a container to a field: into an object field, or into item 0 of a list field.
struct Step {
    std::string key;
    bool list = false;
    json fields;  // the container's fields
};

struct Target {
    std::vector<Step> containers;
    json field;
    std::string pointer;  // of the value made bad
};

void collect(const json& fields, std::vector<Step> path, const std::string& pointer, std::vector<Target>& out) {
    for (const json& f : fields) {
        const std::string key = f["key"], kind = f.value("kind", "");
        const std::string here = pointer + "/" + key;
        if (kind == "int" || kind == "number") out.push_back({path, f, here});
        else if (kind == "numbers") out.push_back({path, f, here + "/0"});
        else if (kind == "points") out.push_back({path, f, here + "/0/0"});
        else if (kind == "object") {
            auto p = path;
            p.push_back({key, false, f["fields"]});
            collect(f["fields"], p, here, out);
        } else if (kind == "list") {
            auto p = path;
            p.push_back({key, true, f["item"]});
            collect(f["item"], p, here + "/0", out);
        }
    }
}

/// The minimal document with `bad` at the target's field.
json documentWith(const json& rootFields, const Target& t, const json& bad) {
    json root = minimalObject(rootFields);
    json* cursor = &root;
    for (const Step& s : t.containers) {
        if (s.list) {
            (*cursor)[s.key] = json::array({minimalObject(s.fields)});
            cursor = &(*cursor)[s.key][0];
        } else {
            if (!cursor->contains(s.key) || !(*cursor)[s.key].is_object()) (*cursor)[s.key] = minimalObject(s.fields);
            cursor = &(*cursor)[s.key];
        }
    }
    const std::string kind = t.field["kind"];
    const std::string key = t.field["key"];
    if (kind == "numbers") (*cursor)[key] = json::array({bad});
    else if (kind == "points") (*cursor)[key] = json::array({json::array({bad, bad})});
    else (*cursor)[key] = bad;
    return root;
}

/// A value beyond a bound: as far past it again as the bound is from 0 (at least 1).
json beyond(double bound, bool above, bool integral) {
    const double step = std::max(1.0, std::abs(bound));
    const double v = above ? bound + step : bound - step;
    if (integral) return static_cast<std::int64_t>(v);
    return v;
}

}  // namespace

TEST(FieldRanges, EveryNumericFieldOfEveryModeRefusesAValueOutsideItsRange) {
    test::ScratchDir dir;
    const std::string path = dir.file("walk.json");
    int checked = 0;
    for (const ModeInfo* mode : registeredModes()) {
        if (!mode->schema) continue;
        const json schema = mode->schema();
        std::vector<Target> targets;
        collect(schema, {}, "", targets);
        for (const Target& t : targets) {
            const json& f = t.field;
            if (!f.contains("min") || !f.contains("max")) {
                ADD_FAILURE() << mode->name << " " << t.pointer << " has no range";
                continue;
            }
            const bool integral = f["kind"] == "int";
            for (bool above : {true, false}) {
                const json bad = beyond(above ? f["max"].get<double>() : f["min"].get<double>(), above, integral);
                json fields = documentWith(schema, t, bad);
                fields["timelight"] = kFormatVersion;
                fields["mode"] = mode->name;
                auto doc = parseDocument(fields.dump(), path);
                ASSERT_TRUE(doc.ok()) << doc.error().message;
                SilentProgress progress;
                Status s = mode->render(RenderJob{*doc, dir.file("x.png"), RenderOptions{}}, progress);
                ASSERT_FALSE(s.ok()) << mode->name << " " << t.pointer << " = " << bad.dump() << " was accepted";
                EXPECT_EQ(s.error().kind, ErrorKind::BadInput) << s.error().message;
                EXPECT_NE(s.error().message.find(t.pointer + " "), std::string::npos)
                    << mode->name << " " << t.pointer << " = " << bad.dump() << ": " << s.error().message;
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 100);  // the walk reached the fields (five modes, dozens of fields each)
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

}  // namespace tl
