// SHA-256 (FIPS 180-4) of bytes and of files, as 64 lowercase hex digits. Ties a manifest to
// the exact samples file it describes.
#pragma once

#include <string>
#include <string_view>

namespace anisofit {

std::string sha256_hex(std::string_view bytes);
// Throws Error if the file cannot be read.
std::string sha256_file_hex(const std::string& path);

}  // namespace anisofit
