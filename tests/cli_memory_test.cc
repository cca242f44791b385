// Memory exhaustion as a sentence: the binary is run with its virtual memory limited (ulimit
// -v) on inputs that ask for more, and must end with exit status 1 and "out of memory: could
// not allocate SIZE for WHAT", never a crash or "internal error: std::bad_alloc"; and a short
// file whose header claims a huge count must not ask for memory beyond its own size.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli_test_util.h"

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
namespace fs = std::filesystem;

// 1 GiB of address space: enough for the binary, its libraries and threads, less than the
// 2.4 GB table below.
constexpr long kLimitKb = 1L << 20;

bool under_sanitizers() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#endif
#endif
  return false;
}

// A sparse file of `bytes` whose first bytes are `header`: the size a reader checks, without
// the disk space.
void sparse_file(const fs::path& path, const std::string& header, std::uint64_t bytes) {
  {
    std::ofstream out(path, std::ios::binary);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
  }
  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(bytes)), 0);
}

// Property: a MERL binary of 1000 x 1000 x 100 cells (its 2.4 GB table is the file's size, so
// the reader must allocate it) under a 1 GiB limit ends with exit status 1 and one sentence
// saying how much was asked for and what for (before: a sentence without either, from the
// top-level catch), and never "internal error: std::bad_alloc" (status 3).
TEST_F(Cli, OutOfMemoryIsASentenceWithTheSize) {
  if (under_sanitizers()) GTEST_SKIP() << "AddressSanitizer reserves more than the limit";
  const std::int32_t dims[3] = {1000, 1000, 100};
  const std::string header(reinterpret_cast<const char*>(dims), sizeof dims);
  sparse_file(work() / "big.binary", header, 12 + 3ull * 1000 * 1000 * 100 * sizeof(double));
  const CommandResult r = run_limited({"fit", "big.binary", "--model", "lambert"}, kLimitKb);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("anisofit: error: out of memory: could not allocate 2.4 GB for the table "
                       "of 'big.binary'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// Property: an ASTM file of a hundred bytes whose NUM_POINTS claims 10^12 rows is refused for
// its row count under the same 1 GiB limit: the reader reserves room for the rows the file
// can hold, not for the count (it reserved 2^24 rows, 1.9 GB, before).
TEST_F(Cli, AHeaderCountDoesNotAskForMoreThanTheFileHolds) {
  if (under_sanitizers()) GTEST_SKIP() << "AddressSanitizer reserves more than the limit";
  {
    std::ofstream out(work() / "short.astm");
    out << "NUM_POINTS 999999999999\nVARS theta_i phi_i theta_s phi_s R G B\n0.1 0 0.2 3.1 1 1 1\n";
  }
  const CommandResult r = run_limited({"fit", "short.astm", "--model", "lambert"}, kLimitKb);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("NUM_POINTS says 999999999999 rows, the file has 1"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("out of memory"), std::string::npos) << r.err;
}

}  // namespace
