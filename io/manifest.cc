#include "io/manifest.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/sha256.h"

namespace anisofit {

std::string manifest_mismatch(const std::string& samples_path) {
  namespace fs = std::filesystem;
  if (samples_path == "-") return "";
  fs::path manifest(samples_path);
  if (manifest.extension() == ".json") return "";
  manifest.replace_extension(".json");
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec) || !fs::is_regular_file(samples_path, ec)) return "";
  std::ifstream in(manifest);
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object() || m.value("format", "") != "anisofit synthetic dataset 1") return "";
  if (m.value("samples_file", "") != fs::path(samples_path).filename().string()) return "";
  if (!m.contains("samples_sha256") || !m["samples_sha256"].is_string()) return "";
  if (m["samples_sha256"].get<std::string>() == sha256_file_hex(samples_path)) return "";
  return "the manifest '" + manifest.string() + "' does not describe this file (its SHA-256 of " +
         "the samples differs): the two were not written by the same run; regenerate them";
}

}  // namespace anisofit
