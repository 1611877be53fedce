// The schema a field list gives editors: every field with its kind, default, range, description
// and choices, nested objects and list items included; schemaFieldAt finds a document pointer's field.
#include <gtest/gtest.h>

#include <optional>

#include "core/document/schema.h"

namespace tl {
namespace {

enum class Shape { Round, Square };

struct Inner {
    float gain = 0.5f;
    std::vector<float> at{1.f, 2.f};
    bool operator==(const Inner&) const = default;
};
template <class V, FieldsOf<Inner> Self>
void visitFields(V& v, Self& s) {
    v.field("gain", s.gain, Range{0.f, 4.f}, "Gain");
    v.field("at", s.at, Range{-10.f, 10.f}, "A point");
}

struct Outer {
    std::string id = "a";
    int count = 3;
    bool on = true;
    Shape shape = Shape::Square;
    std::optional<double> limit;
    std::vector<std::vector<float>> points;
    Inner inner;
    std::vector<Inner> items;
    FloatTrack progress;
};
template <class V, FieldsOf<Outer> Self>
void visitFields(V& v, Self& s) {
    v.required("id", s.id, "Stable id");
    v.field("count", s.count, Range{1, 9}, "How many");
    v.field("on", s.on, "Switch");
    v.choice("shape", s.shape, {{"round", Shape::Round}, {"square", Shape::Square}}, "Outline");
    v.field("limit", s.limit, Range{0.0, 1.0}, "Optional limit");
    v.field("points", s.points, "Points");
    v.field("inner", s.inner, "Nested");
    v.field("items", s.items, "A list of objects");
    v.field("progress", s.progress, "A track");
}

TEST(Schema, ListsEveryFieldWithKindDefaultRangeAndDescription) {
    const nlohmann::json s = fieldSchema(Outer{});
    ASSERT_EQ(s.size(), 9u);
    EXPECT_EQ(s[0]["key"], "id");
    EXPECT_EQ(s[0]["kind"], "string");
    EXPECT_EQ(s[0]["required"], true);
    EXPECT_EQ(s[0]["default"], "a");
    EXPECT_EQ(s[1]["kind"], "int");
    EXPECT_EQ(s[1]["default"], 3);
    EXPECT_EQ(s[1]["min"], 1);
    EXPECT_EQ(s[1]["max"], 9);
    EXPECT_EQ(s[1]["description"], "How many");
    EXPECT_EQ(s[2]["kind"], "bool");
    EXPECT_EQ(s[3]["kind"], "choice");
    EXPECT_EQ(s[3]["default"], "square");
    EXPECT_EQ(s[3]["choices"], nlohmann::json({"round", "square"}));
    EXPECT_EQ(s[4]["kind"], "number");
    EXPECT_EQ(s[4]["optional"], true);
    EXPECT_TRUE(s[4]["default"].is_null());
    EXPECT_EQ(s[4]["max"], 1.0);
    EXPECT_EQ(s[5]["kind"], "points");
    EXPECT_EQ(s[5]["default"], nlohmann::json::array());
    EXPECT_EQ(s[6]["kind"], "object");
    ASSERT_EQ(s[6]["fields"].size(), 2u);
    EXPECT_EQ(s[6]["fields"][0]["default"], 0.5);
    EXPECT_EQ(s[6]["fields"][1]["kind"], "numbers");
    EXPECT_EQ(s[6]["fields"][1]["min"], -10.0);
    EXPECT_EQ(s[7]["kind"], "list");
    EXPECT_EQ(s[7]["item"].size(), 2u);
    EXPECT_EQ(s[8]["kind"], "track");
}

TEST(Schema, FindsTheFieldOfADocumentPointer) {
    const nlohmann::json s = fieldSchema(Outer{});
    EXPECT_EQ(schemaFieldAt(s, "/count")["max"], 9);
    EXPECT_EQ(schemaFieldAt(s, "/inner/gain")["max"], 4.0);
    EXPECT_EQ(schemaFieldAt(s, "/items/3/gain")["kind"], "number");
    EXPECT_TRUE(schemaFieldAt(s, "/items/x/gain").is_null());
    EXPECT_TRUE(schemaFieldAt(s, "/nothing").is_null());
    EXPECT_TRUE(schemaFieldAt(s, "/count/deeper").is_null());
    EXPECT_TRUE(schemaFieldAt(s, "not a pointer").is_null());
}

}  // namespace
}  // namespace tl

namespace tl {
namespace {
TEST(Schema, GivesTheFieldsOfAnObjectOrAListItem) {
    const nlohmann::json s = fieldSchema(Outer{});
    EXPECT_EQ(schemaFieldsAt(s, "").size(), 9u);
    EXPECT_EQ(schemaFieldsAt(s, "/inner")[0]["key"], "gain");
    EXPECT_EQ(schemaFieldsAt(s, "/items/4")[1]["key"], "at");
    EXPECT_TRUE(schemaFieldsAt(s, "/count").is_null());
}

TEST(Schema, GuessesKindsFromAPlainObject) {
    const nlohmann::json s = schemaFromJson({{"a", 1}, {"b", 0.5}, {"c", {1, 2}}, {"d", nlohmann::json::array()}, {"e", {{"x", true}}}});
    ASSERT_EQ(s.size(), 5u);
    EXPECT_EQ(s[0]["kind"], "int");
    EXPECT_EQ(s[1]["kind"], "number");
    EXPECT_EQ(s[2]["kind"], "numbers");
    EXPECT_EQ(s[3]["kind"], "value");  // an empty list is not offered as numbers
    EXPECT_EQ(s[4]["fields"][0]["kind"], "bool");
}
}  // namespace
}  // namespace tl
