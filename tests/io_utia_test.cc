// The UTIA .bin reader and writer (io/utia.h) and the format dispatch and fit domain
// (io/formats.h) on UTIA tables written byte for byte by the tests.
#include <gtest/gtest.h>

#include <cmath>

#include "io/formats.h"
#include "io/utia.h"
#include "samples/regions.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::put;
using testing::write_bytes;

// A distinct value for every cell, so a wrong index or channel shows: c, iti, ipi, itv, ipv
// as decimal digits.
double cell_value(int c, int iti, int ipi, int itv, int ipv) {
  return c * 1e7 + iti * 1e6 + ipi * 1e4 + itv * 1e3 + ipv * 10.0 + 0.5;
}

// The documented layout: planar channels, index c*288^2 + 288*(48*iti + ipi) + 48*itv + ipv,
// written here without the library's index function. With with_negative, one cell of G
// holds -0.25.
std::vector<char> table_bytes(bool with_negative = false) {
  std::vector<char> b;
  for (int c = 0; c < 3; ++c)
    for (int iti = 0; iti < 6; ++iti)
      for (int ipi = 0; ipi < 48; ++ipi)
        for (int itv = 0; itv < 6; ++itv)
          for (int ipv = 0; ipv < 48; ++ipv) {
            double v = cell_value(c, iti, ipi, itv, ipv);
            if (with_negative && c == 1 && iti == 1 && ipi == 2 && itv == 3 && ipv == 4) {
              v = -0.25;
            }
            put(&b, v);
          }
  return b;
}

// Every cell becomes one sample at the documented angles with its three channel values.
TEST(UtiaBin, ReadsEveryCellAtItsAngles) {
  const auto dir = fresh_dir("utia");
  const auto path = dir / "m.bin";
  write_bytes(path, table_bytes(true));
  ReadReport rep;
  const Dataset d = read_dataset(path.string(), {}, &rep);
  ASSERT_EQ(d.size(), 288u * 288u);
  EXPECT_EQ(d.channels, 3);
  EXPECT_FALSE(d.isotropic);
  EXPECT_EQ(rep.format, "utia");
  EXPECT_EQ(rep.negative_values, 1u);
  for (auto [iti, ipi, itv, ipv] :
       {std::array<int, 4>{0, 0, 0, 0}, {1, 2, 3, 4}, {5, 47, 5, 47}, {2, 17, 0, 31}}) {
    const std::size_t i = 288 * (48 * iti + ipi) + 48 * itv + ipv;
    EXPECT_EQ(d.theta_i[i], 15.0 * iti);
    EXPECT_EQ(d.phi_i[i], 7.5 * ipi);
    EXPECT_EQ(d.theta_o[i], 15.0 * itv);
    EXPECT_EQ(d.phi_o[i], 7.5 * ipv);
    for (int c = 0; c < 3; ++c) {
      const double want = (c == 1 && iti == 1 && ipi == 2 && itv == 3 && ipv == 4)
                              ? -0.25
                              : cell_value(c, iti, ipi, itv, ipv);
      EXPECT_EQ(d.brdf[c][i], want) << c << " " << i;
    }
  }
}

// A file of the wrong size (truncated, or with one value too many) is refused with the size
// it should have and the file's name.
TEST(UtiaBin, WrongSizeIsALocatedError) {
  const auto dir = fresh_dir("utia");
  std::vector<char> b = table_bytes();
  b.resize(b.size() - 8);
  write_bytes(dir / "short.bin", b);
  const std::string e = error_of([&] { read_dataset((dir / "short.bin").string(), {}); });
  EXPECT_NE(e.find("short.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("1990656 bytes"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  b.resize(b.size() + 16);
  write_bytes(dir / "long.bin", b);
  EXPECT_NE(error_of([&] { read_dataset((dir / "long.bin").string(), {}); }).find("1990664"),
            std::string::npos);
}

// A value that is not finite names its channel and angles.
TEST(UtiaBin, NonFiniteValueNamesTheCell) {
  const auto dir = fresh_dir("utia");
  std::vector<char> b = table_bytes();
  const double nan = std::nan("");
  const std::size_t k = 2ull * 288 * 288 + 288 * (48 * 4 + 8) + 48 * 2 + 1;
  std::memcpy(b.data() + 8 * k, &nan, 8);
  write_bytes(dir / "nan.bin", b);
  const std::string e = error_of([&] { read_dataset((dir / "nan.bin").string(), {}); });
  EXPECT_NE(e.find("channel B, theta_i 60, phi_i 60, theta_v 30, phi_v 7.5"), std::string::npos)
      << e;
}

// --encoding srgb applies the inverse sRGB curve to every value; linear keeps them.
TEST(UtiaBin, SrgbEncodingDecodesTheCurve) {
  EXPECT_NEAR(srgb_decode(0.5), 0.214041140, 1e-9);
  EXPECT_DOUBLE_EQ(srgb_decode(srgb_encode(0.3)), 0.3);
  EXPECT_DOUBLE_EQ(srgb_decode(-0.5), -srgb_decode(0.5));
  const auto dir = fresh_dir("utia");
  std::vector<char> b;
  for (std::size_t i = 0; i < kUtiaValues; ++i) put(&b, 0.5);
  write_bytes(dir / "half.bin", b);
  ReadOptions o;
  o.encoding = ValueEncoding::kSrgb;
  const Dataset d = read_dataset((dir / "half.bin").string(), o);
  EXPECT_NEAR(d.brdf[0][100], 0.214041140, 1e-9);
  EXPECT_EQ(read_dataset((dir / "half.bin").string(), {}).brdf[0][100], 0.5);
}

// The fit domain: max theta, excluded regions and subsampling keep exactly the samples they
// describe, and the report counts them.
TEST(UtiaBin, DomainOptionsChooseTheSamples) {
  const auto dir = fresh_dir("utia");
  write_bytes(dir / "m.bin", table_bytes());
  ReadOptions o;
  o.domain.max_theta_deg = 45;
  ReadReport rep;
  Dataset d = read_dataset((dir / "m.bin").string(), o, &rep);
  EXPECT_EQ(d.size(), 192u * 192u);  // theta 0..45: 4 of 6 polar steps, light and view
  EXPECT_EQ(rep.beyond_max_theta, 288u * 288u - 192u * 192u);
  EXPECT_NE(rep.domain.find("36864 of 82944"), std::string::npos) << rep.domain;

  o = {};
  o.domain.exclude = {Region::kRetro};
  d = read_dataset((dir / "m.bin").string(), o, &rep);
  EXPECT_GT(rep.excluded_by_region, 0u);
  EXPECT_EQ(d.size() + rep.excluded_by_region, 288u * 288u);
  for (std::size_t i = 0; i < d.size(); ++i) ASSERT_NE(classify_sample(d, i), Region::kRetro);

  o = {};
  o.domain.subsample = 10;
  d = read_dataset((dir / "m.bin").string(), o, &rep);
  EXPECT_EQ(d.size(), (288u * 288u + 9) / 10);
  EXPECT_EQ(d.brdf[0][1], cell_value(0, 0, 0, 0, 10));  // the 11th cell is the second kept

  o = {};
  o.domain.max_theta_deg = 0.5;
  o.domain.exclude = {Region::kRetro, Region::kSpecular, Region::kOther};
  EXPECT_NE(error_of([&] { read_dataset((dir / "m.bin").string(), o); }).find("no sample left"),
            std::string::npos);
  o = {};
  o.domain.subsample = 0;
  EXPECT_NE(error_of([&] { read_dataset((dir / "m.bin").string(), o); }).find("--subsample"),
            std::string::npos);
}

// The format comes from the extension, or from --format; unknown ones are refused by name.
TEST(Formats, ByExtensionOrName) {
  EXPECT_EQ(format_from_path("a/b.BIN"), SampleFormat::kUtia);
  EXPECT_EQ(format_from_path("x.csv"), SampleFormat::kCsv);
  EXPECT_EQ(format_from_path("gold.binary"), SampleFormat::kMerl);
  EXPECT_EQ(format_from_path("m.dat"), SampleFormat::kMit);
  EXPECT_EQ(format_from_path("m.astm"), SampleFormat::kAstm);
  EXPECT_EQ(format_from_path("m.alta"), SampleFormat::kAlta);
  EXPECT_NE(error_of([] { format_from_path("m.xyz"); }).find("--format"), std::string::npos);
  EXPECT_EQ(format_from_name("merl"), SampleFormat::kMerl);
  EXPECT_NE(error_of([] { format_from_name("exr"); }).find("csv, utia"), std::string::npos);
  EXPECT_EQ(region_from_name("retro"), Region::kRetro);
  EXPECT_NE(error_of([] { region_from_name("back"); }).find("grazing_same_side"),
            std::string::npos);
}

// write_utia_bin stores the function's values at the documented index, bit for bit.
TEST(UtiaBin, WriterRoundTrips) {
  const auto dir = fresh_dir("utia");
  const auto path = (dir / "w.bin").string();
  write_utia_bin(path, [](double ti, double pi, double to, double po) {
    return std::array<double, 3>{ti + pi / 1000, to + po / 1000, 0.1 * ti - to};
  });
  EXPECT_EQ(std::filesystem::file_size(path), kUtiaValues * 8);
  const Dataset d = read_dataset(path, {});
  for (std::size_t i = 0; i < d.size(); i += 997) {
    EXPECT_EQ(d.brdf[0][i], d.theta_i[i] + d.phi_i[i] / 1000);
    EXPECT_EQ(d.brdf[1][i], d.theta_o[i] + d.phi_o[i] / 1000);
    EXPECT_EQ(d.brdf[2][i], 0.1 * d.theta_i[i] - d.theta_o[i]);
  }
  EXPECT_NE(error_of([&] {
              write_utia_bin((dir / "bad.bin").string(), [](double, double, double, double) {
                return std::array<double, 3>{1, std::nan(""), 1};
              });
            }).find("not finite"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.bin"));
}

}  // namespace
}  // namespace anisofit
