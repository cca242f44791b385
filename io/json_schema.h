// The kind and the layout version that every JSON document anisofit writes names in its first
// two keys, "schema": "anisofit-fit" and "schema_version": 1. Each kind is described by a JSON
// Schema, docs/schemas/<kind>.schema.json (the name without "anisofit-"); the version goes up
// when a key of the document changes its meaning or goes away, and a new one is described by
// the schema file before a writer emits it.
//
// A reader accepts a document without the two keys (written before they were) and refuses,
// in a sentence naming the file, one that names another kind or a newer version than it
// knows: such a file is not read as if it were one it knows.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/check.h"

namespace anisofit {

struct JsonSchema {
  std::string_view name;  // the value of "schema"
  int version = 1;        // the value of "schema_version" this anisofit writes and reads
  std::string_view what;  // the document in words, for refusals
};

inline constexpr JsonSchema kFitSchema{"anisofit-fit", 1, "a fit file"};
inline constexpr JsonSchema kEvalSchema{"anisofit-eval", 1, "an eval result"};
inline constexpr JsonSchema kEvalSamplesSchema{"anisofit-eval-samples", 1,
                                               "an eval --samples summary"};
inline constexpr JsonSchema kSynthManifestSchema{"anisofit-synth-manifest", 1, "a synth manifest"};
inline constexpr JsonSchema kSynthSummarySchema{"anisofit-synth-summary", 1, "a synth summary"};
inline constexpr JsonSchema kCompareReportSchema{"anisofit-compare-report", 1,
                                                 "a comparison report"};
inline constexpr JsonSchema kRenderSchema{"anisofit-render", 1, "a render summary"};
inline constexpr JsonSchema kStabilitySchema{"anisofit-stability", 1, "a stability map"};
inline constexpr JsonSchema kBatchSummarySchema{"anisofit-batch-summary", 1, "a batch summary"};

inline constexpr JsonSchema kJsonSchemas[] = {
    kFitSchema,           kEvalSchema,         kEvalSamplesSchema,
    kSynthManifestSchema, kSynthSummarySchema, kCompareReportSchema,
    kRenderSchema,        kStabilitySchema,    kBatchSummarySchema};

// `body` (an object) with "schema" and "schema_version" first, then its own keys in their
// order (a nlohmann::json's are sorted).
template <class Body>
nlohmann::ordered_json with_schema(const JsonSchema& schema, const Body& body) {
  ANISOFIT_DCHECK(body.is_object());
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  out["schema"] = std::string(schema.name);
  out["schema_version"] = schema.version;
  for (auto it = body.begin(); it != body.end(); ++it) {
    ANISOFIT_DCHECK(it.key() != "schema" && it.key() != "schema_version");
    out[it.key()] = nlohmann::ordered_json(*it);
  }
  return out;
}

// Empty when `doc` may be read as one of `accepted`: it names one of them at a version up to
// the one this anisofit knows, or it names no schema (an earlier anisofit's file, or not an
// object: the reader's own checks say what is wrong with it). Otherwise why not, as the rest
// of a sentence whose subject is the file: "is a synth manifest (schema
// anisofit-synth-manifest), not a fit file (schema anisofit-fit)".
std::string schema_mismatch(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted);

// The same as a sentence naming the file ("'s.json' is a synth manifest ..."); empty when
// there is no mismatch.
std::string schema_refusal(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted,
                           const std::string& path);

// Throws Error with schema_refusal's sentence when there is one.
void check_schema(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted,
                  const std::string& path);

}  // namespace anisofit
