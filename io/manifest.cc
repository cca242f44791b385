#include "io/manifest.h"

#include <sys/stat.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/error.h"
#include "core/format.h"
#include "io/json_schema.h"
#include "io/sha256.h"

namespace anisofit {

bool manifest_may_lie_beside(const std::string& samples_path) {
  if (samples_path == "-") return false;
  std::filesystem::path manifest(samples_path);
  if (manifest.extension() == ".json") return false;
  manifest.replace_extension(".json");
  std::error_code ec;
  return std::filesystem::is_regular_file(manifest, ec);
}

std::string manifest_mismatch(const std::string& samples_path, const std::string& samples_sha256) {
  namespace fs = std::filesystem;
  if (samples_path == "-") return "";
  fs::path manifest(samples_path);
  if (manifest.extension() == ".json") return "";
  manifest.replace_extension(".json");
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec) || !fs::is_regular_file(samples_path, ec)) return "";
  std::ifstream in(manifest);
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object()) return "";
  // Another kind of document named like the manifest (a fit's JSON beside its samples) is no
  // manifest; a newer manifest is not read as if its keys meant what they mean here.
  if (m.contains("schema") && m["schema"] != kSynthManifestSchema.name) return "";
  const std::string newer = schema_refusal(m, {kSynthManifestSchema}, manifest.string());
  if (!newer.empty())
    return "whether the samples are the ones their manifest describes is not checked: " + newer;
  if (m.value("format", "") != kManifestFormat) return "";
  if (m.value("samples_file", "") != fs::path(samples_path).filename().string()) return "";
  if (!m.contains("samples_sha256") || !m["samples_sha256"].is_string()) return "";
  const std::string actual =
      samples_sha256.empty() ? sha256_file_hex(samples_path) : samples_sha256;
  if (m["samples_sha256"].get<std::string>() == actual) return "";
  return "the manifest '" + manifest.string() + "' does not describe this file (its SHA-256 of " +
         "the samples differs): the two were not written by the same run; regenerate them";
}

void refuse_foreign_manifest(const std::string& manifest_path, const std::string& samples_path,
                             const std::string& what) {
  namespace fs = std::filesystem;
  const std::string samples_name = fs::path(samples_path).filename().string();
  std::string reason;
  struct stat st {};
  if (::stat(manifest_path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;  // free: nothing there, or a link to nothing
    reason = "cannot be read (" + std::generic_category().message(errno) + ")";
  } else if (!S_ISREG(st.st_mode)) {
    reason = S_ISDIR(st.st_mode) ? "is a directory" : "is not a regular file";
  } else {
    std::ifstream in(manifest_path, std::ios::binary);
    const nlohmann::json m = in ? nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false)
                                : nlohmann::json(nlohmann::json::value_t::discarded);
    if (!in.is_open()) {
      reason = "cannot be read";
    } else if (m.is_discarded()) {
      reason = "is not JSON";
    } else if (const std::string why = schema_mismatch(m, {kSynthManifestSchema}); !why.empty()) {
      reason = why;
    } else if (!m.is_object() || !m.contains("format") || m["format"] != kManifestFormat) {
      reason = std::string("is not a manifest of anisofit synth (no \"format\": \"") +
               kManifestFormat + "\")";
    } else if (!m.contains("samples_file") || m["samples_file"] != samples_name) {
      const nlohmann::json& named = m.contains("samples_file") ? m["samples_file"] : m;
      reason = "is the manifest of " +
               (named.is_string() ? quoted_excerpt(named.get<std::string>())
                                  : std::string("other samples")) +
               ", not of '" + samples_name + "'";
    } else {
      return;  // a manifest synth wrote for samples of this name
    }
  }
  throw Error("the manifest of " + what + " '" + samples_path + "' would be '" + manifest_path +
              "', which " + reason +
              ": synth replaces only a manifest it wrote, so it is kept; move it away or give " +
              what + " another name");
}

}  // namespace anisofit
