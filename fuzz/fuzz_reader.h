// libFuzzer harness for the readers (sample files, fit files): the fuzzer's bytes become a
// file (an in-memory memfd, reached by a /proc/self/fd path, so no disk is touched), the reader
// reads it, and anything but a clean return or an anisofit::Error (a refusal with a message) is a
// finding: a crash, a sanitizer report, a leak, another exception, or a message longer than
// a message should be.
//
// A reader gets its target with one line in a new fuzz/NAME_fuzz.cc (see docs/fuzzing.md):
//   ANISOFIT_FUZZ_READER([](const std::string& path) { anisofit::read_samples_csv(path); })
// and a few small seed files in fuzz/corpus/NAME/.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/error.h"

namespace anisofit::fuzz {

// Error messages quote at most ~60 characters of the input (core/format.h quoted_excerpt):
// anything much longer echoes the input.
constexpr std::size_t kMaxMessageBytes = 2048;

template <typename Reader>
int run_reader(const std::uint8_t* data, std::size_t size, Reader&& reader) {
  const int fd = ::memfd_create("anisofit-fuzz", MFD_CLOEXEC);
  if (fd < 0) std::abort();
  for (std::size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n <= 0) std::abort();
    done += static_cast<std::size_t>(n);
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    reader(path);
  } catch (const anisofit::Error& e) {
    if (std::string(e.what()).size() > kMaxMessageBytes) {
      std::fprintf(stderr, "message of %zu bytes\n", std::string(e.what()).size());
      std::abort();
    }
  }
  ::close(fd);
  return 0;
}

}  // namespace anisofit::fuzz

#define ANISOFIT_FUZZ_READER(...)                                                     \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return ::anisofit::fuzz::run_reader(data, size, __VA_ARGS__);                     \
  }
