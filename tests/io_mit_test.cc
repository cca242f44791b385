// The MIT anisotropic .dat reader (io/mit.h) on small files written byte for byte.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "io/formats.h"
#include "io/mit.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::put;
using testing::write_bytes;

// 16 int32 header fields, then planar float32 channels; cell (i, j, k, l) of theta_in,
// theta_out, phi_diff, phi_in at l + n3 (k + n2 (j + n1 i)). Cell (1, 0, 2, 3) is not
// measured (negative in channel 2).
std::vector<char> mit_bytes(int param = 1, int half = 0, int channels = 3, int n0 = 2) {
  const int n[4] = {n0, 3, 4, 5};
  std::vector<char> b;
  for (int k = 0; k < 16; ++k) {
    std::int32_t v = 0;
    if (k < 4) v = n[k];
    if (k == 6) v = param;
    if (k == 9) v = half;
    if (k == 10) v = channels;
    put(&b, v);
  }
  for (int c = 0; c < channels; ++c)
    for (int i = 0; i < n[0]; ++i)
      for (int j = 0; j < n[1]; ++j)
        for (int k = 0; k < n[2]; ++k)
          for (int l = 0; l < n[3]; ++l) {
            const bool unmeasured = c == 2 && i == 1 && j == 0 && k == 2 && l == 3;
            put<float>(&b, unmeasured ? -1.0f : float(1000 * c + 100 * i + 10 * j + k + 0.1 * l));
          }
  return b;
}

// Every measured cell becomes a sample at the centre of its bins, phi_o = phi_i + phi_diff.
TEST(Mit, ReadsCellsAtBinCentres) {
  const auto dir = fresh_dir("mit");
  write_bytes(dir / "m.dat", mit_bytes());
  ReadReport rep;
  const Dataset d = read_dataset((dir / "m.dat").string(), {}, &rep);
  EXPECT_EQ(rep.records, 120u);
  EXPECT_EQ(rep.unmeasured, 1u);
  ASSERT_EQ(d.size(), 119u);
  EXPECT_FALSE(d.isotropic);
  // Sample 0 is cell (0, 0, 0, 0); sample 1 is (0, 0, 0, 1).
  EXPECT_DOUBLE_EQ(d.theta_i[0], 22.5);
  EXPECT_DOUBLE_EQ(d.theta_o[0], 15.0);
  EXPECT_DOUBLE_EQ(d.phi_i[0], 36.0);
  EXPECT_DOUBLE_EQ(d.phi_o[0], 36.0 + 45.0);
  EXPECT_DOUBLE_EQ(d.phi_i[1], 108.0);
  EXPECT_FLOAT_EQ(d.brdf[0][1], 0.1f);
  // Cell (1, 2, 3, 4): index 60 + 40 + 15 + 4 = 119 minus the one unmeasured cell before it.
  EXPECT_DOUBLE_EQ(d.theta_i[118], 67.5);
  EXPECT_DOUBLE_EQ(d.theta_o[118], 75.0);
  EXPECT_DOUBLE_EQ(d.phi_o[118], 324.0 + 315.0);
  EXPECT_FLOAT_EQ(d.brdf[1][118], float(1000 + 100 + 20 + 3 + 0.4));
  EXPECT_FLOAT_EQ(d.brdf[2][118], float(2000 + 100 + 20 + 3 + 0.4));
}

// The half-data flag halves the phi_diff range.
TEST(Mit, HalfDataCoversHalfTheAzimuthDifference) {
  const auto dir = fresh_dir("mit");
  write_bytes(dir / "h.dat", mit_bytes(1, 1));
  const Dataset d = read_dataset((dir / "h.dat").string(), {});
  EXPECT_DOUBLE_EQ(d.phi_o[0] - d.phi_i[0], 22.5);
}

// An unknown parametrisation, a bad channel count, wrong bins and truncation are refused,
// naming the header field or the sizes.
TEST(Mit, LocatedErrors) {
  const auto dir = fresh_dir("mit");
  write_bytes(dir / "p.dat", mit_bytes(2));
  std::string e = error_of([&] { read_dataset((dir / "p.dat").string(), {}); });
  EXPECT_NE(e.find("header field 6 (parametrisation, byte 24) is 2"), std::string::npos) << e;
  write_bytes(dir / "c.dat", mit_bytes(1, 0, 2));
  EXPECT_NE(error_of([&] { read_dataset((dir / "c.dat").string(), {}); }).find("field 10"),
            std::string::npos);
  write_bytes(dir / "n.dat", mit_bytes(1, 0, 3, 0));
  EXPECT_NE(error_of([&] { read_dataset((dir / "n.dat").string(), {}); }).find("field 0"),
            std::string::npos);
  std::vector<char> b = mit_bytes();
  b.resize(b.size() - 4);
  write_bytes(dir / "t.dat", b);
  e = error_of([&] { read_dataset((dir / "t.dat").string(), {}); });
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  write_bytes(dir / "s.dat", std::vector<char>(10, 0));
  EXPECT_NE(error_of([&] { read_dataset((dir / "s.dat").string(), {}); }).find("64 bytes"),
            std::string::npos);
}

// Property: bin counts whose product overflows 64 bits are refused as a size mismatch, not
// read. 65536^4 = 2^64 cells wrap to 0 bytes of table, which matched a 64-byte file (a
// header alone) and the reader then walked 2^64 cells of an empty table.
TEST(Mit, BinsWhoseProductOverflowsAreRefused) {
  const auto dir = fresh_dir("mit");
  for (const std::array<std::int32_t, 4> bins :
       {std::array<std::int32_t, 4>{65536, 65536, 65536, 65536},
        std::array<std::int32_t, 4>{16384, 65536, 65536, 65536},
        std::array<std::int32_t, 4>{100000, 100000, 100000, 100000}}) {
    std::vector<char> b;
    for (int k = 0; k < 16; ++k) {
      std::int32_t v = k < 4 ? bins[k] : 0;
      if (k == 6) v = 1;   // standard parametrisation
      if (k == 10) v = 1;  // one channel
      put(&b, v);
    }
    write_bytes(dir / "w.dat", b);
    const std::string e = error_of([&] { read_dataset((dir / "w.dat").string(), {}); });
    EXPECT_NE(e.find("the file has 64 (truncated)"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace anisofit
