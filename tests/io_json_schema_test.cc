// io/json_schema.h: the stamp every document starts with, and what a reader accepts.
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/json_schema.h"

namespace anisofit {
namespace {

TEST(JsonSchema, StampComesFirstAndKeepsTheBody) {
  const nlohmann::json sorted = {{"b", 1}, {"a", {{"z", 2}}}};
  const nlohmann::ordered_json doc = with_schema(kFitSchema, sorted);
  std::vector<std::string> keys;
  for (auto it = doc.begin(); it != doc.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"schema", "schema_version", "a", "b"}));
  EXPECT_EQ(doc["schema"], "anisofit-fit");
  EXPECT_EQ(doc["schema_version"], kFitSchema.version);
  EXPECT_EQ(doc["a"]["z"], 2);
}

TEST(JsonSchema, NamesAreDistinct) {
  for (const JsonSchema& a : kJsonSchemas) {
    EXPECT_TRUE(a.name.starts_with("anisofit-")) << a.name;
    int same = 0;
    for (const JsonSchema& b : kJsonSchemas) same += a.name == b.name;
    EXPECT_EQ(same, 1) << a.name;
  }
}

TEST(JsonSchema, ReadersAcceptOldAndCurrentDocuments) {
  EXPECT_EQ(schema_mismatch(nlohmann::json{{"model", "takagi"}}, {kFitSchema}), "");
  EXPECT_EQ(schema_mismatch(nlohmann::json::array(), {kFitSchema}), "");
  const nlohmann::json current =
      nlohmann::json::parse(R"({"schema": "anisofit-compare-report", "schema_version": 1})");
  EXPECT_EQ(schema_mismatch(current, {kFitSchema, kCompareReportSchema}), "");
  EXPECT_NO_THROW(check_schema(current, {kCompareReportSchema}, "r.json"));
}

TEST(JsonSchema, ReadersRefuseAnotherKindOrANewerVersionNamingTheFile) {
  const nlohmann::json manifest = {{"schema", "anisofit-synth-manifest"}, {"schema_version", 1}};
  EXPECT_EQ(schema_refusal(manifest, {kFitSchema, kCompareReportSchema}, "s.json"),
            "'s.json' is a synth manifest (schema anisofit-synth-manifest), not a fit file "
            "(schema anisofit-fit) or a comparison report (schema anisofit-compare-report)");
  const nlohmann::json newer = {{"schema", "anisofit-fit"}, {"schema_version", 2}};
  EXPECT_EQ(schema_refusal(newer, {kFitSchema}, "f.json"),
            "'f.json' is a fit file of schema_version 2, newer than this anisofit reads "
            "(anisofit-fit up to version 1)");
  try {
    check_schema(newer, {kFitSchema}, "f.json");
    ADD_FAILURE() << "no refusal";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'f.json'"), std::string::npos);
  }
  const nlohmann::json unknown = {{"schema", "someone-else"}, {"schema_version", 1}};
  EXPECT_NE(schema_mismatch(unknown, {kFitSchema}).find("does not know"), std::string::npos);
  for (const nlohmann::json& version : {nlohmann::json(), nlohmann::json(0), nlohmann::json(-1),
                                        nlohmann::json(1.5), nlohmann::json("1")}) {
    nlohmann::json doc = {{"schema", "anisofit-fit"}};
    if (!version.is_null()) doc["schema_version"] = version;
    EXPECT_NE(schema_mismatch(doc, {kFitSchema}).find("without a \"schema_version\""),
              std::string::npos)
        << version.dump();
  }
  EXPECT_NE(schema_mismatch(nlohmann::json{{"schema", 3}}, {kFitSchema}), "");
}

}  // namespace
}  // namespace anisofit
