#include "io/json_schema.h"

#include <cstdint>

#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

// "a fit file (schema anisofit-fit) or a comparison report (schema anisofit-compare-report)".
std::string accepted_words(std::initializer_list<JsonSchema> accepted) {
  std::string words;
  std::size_t i = 0;
  for (const JsonSchema& s : accepted) {
    if (i > 0) words += i + 1 == accepted.size() ? " or " : ", ";
    words += std::string(s.what) + " (schema " + std::string(s.name) + ")";
    ++i;
  }
  return words;
}

}  // namespace

std::string schema_mismatch(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted) {
  if (!doc.is_object() || !doc.contains("schema")) return "";
  const nlohmann::json& name = doc["schema"];
  if (!name.is_string()) {
    return "has a \"schema\" that is not a name: it is not a document anisofit wrote (" +
           accepted_words(accepted) + " expected)";
  }
  const std::string given = name.get<std::string>();
  const JsonSchema* match = nullptr;
  for (const JsonSchema& s : accepted) {
    if (s.name == given) match = &s;
  }
  if (match == nullptr) {
    for (const JsonSchema& s : kJsonSchemas) {
      if (s.name == given) {
        return "is " + std::string(s.what) + " (schema " + given + "), not " +
               accepted_words(accepted);
      }
    }
    return "names the schema " + quoted_excerpt(given) + ", which this anisofit does not know (" +
           accepted_words(accepted) + " expected)";
  }
  const nlohmann::json& version = doc.contains("schema_version") ? doc["schema_version"] : doc;
  // A text holds a non-negative integer as unsigned; a document built in memory, as signed.
  const bool whole = version.is_number_unsigned() ||
                     (version.is_number_integer() && version.get<std::int64_t>() >= 0);
  const std::uint64_t number = whole ? version.get<std::uint64_t>() : 0;
  if (number < 1) {
    return "names the schema " + given +
           " without a \"schema_version\" that is a whole number from 1";
  }
  if (number > static_cast<std::uint64_t>(match->version)) {
    return "is " + std::string(match->what) + " of schema_version " + std::to_string(number) +
           ", newer than this anisofit reads (" + given + " up to version " +
           std::to_string(match->version) + ")";
  }
  return "";
}

std::string schema_refusal(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted,
                           const std::string& path) {
  const std::string why = schema_mismatch(doc, accepted);
  return why.empty() ? why : "'" + path + "' " + why;
}

void check_schema(const nlohmann::json& doc, std::initializer_list<JsonSchema> accepted,
                  const std::string& path) {
  const std::string refusal = schema_refusal(doc, accepted, path);
  if (!refusal.empty()) throw Error(refusal);
}

}  // namespace anisofit
