// SHA-256 (FIPS 180-4) of bytes and of files, as 64 lowercase hex digits. Ties a manifest to
// the exact samples file it describes.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX

namespace anisofit {

// SHA-256 of bytes given a part at a time (OpenSSL's, with the processor's SHA instructions
// where it has them). Throws Error when OpenSSL cannot provide it.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t n);
  std::string hex();  // the digest of everything given; once

 private:
  std::unique_ptr<evp_md_ctx_st, void (*)(evp_md_ctx_st*)> context_;
};

std::string sha256_hex(std::string_view bytes);
// Throws Error if the file cannot be read.
std::string sha256_file_hex(const std::string& path);

}  // namespace anisofit
