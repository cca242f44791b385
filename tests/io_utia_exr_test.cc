// The UTIA table stored as a 288 x 288 OpenEXR image (io/utia.h): its row order, checked
// against the .bin and from the values; written by the tests with OpenEXR itself.
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>

#include <cmath>

#include "io/formats.h"
#include "io/utia.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::put;
using testing::write_bytes;

// A table a real measurement could hold: at theta_i = 0 the value does not depend on phi_i
// (one light direction), elsewhere it does. Values are multiples of 1/64, exact in float.
double physical_value(int c, int iti, int ipi, int itv, int ipv) {
  const int lit = iti == 0 ? 0 : (ipi * 7 + itv * 3 + ipv) % 48;
  return c + iti * 0.25 + itv * 0.125 + ipv / 64.0 + lit / 8.0;
}

// A table of the polar angles alone: every row of a block alike, so neither end tells.
double theta_only_value(int c, int iti, int, int itv, int) { return 1 + c + iti + 0.5 * itv; }

using Value = double (*)(int, int, int, int, int);

std::vector<char> bin_bytes(Value f) {
  std::vector<char> b;
  for (int c = 0; c < 3; ++c)
    for (int iti = 0; iti < 6; ++iti)
      for (int ipi = 0; ipi < 48; ++ipi)
        for (int itv = 0; itv < 6; ++itv)
          for (int ipv = 0; ipv < 48; ++ipv) put(&b, f(c, iti, ipi, itv, ipv));
  return b;
}

// The documented image: pixel (x, y), y from the top, is table row 287 - y (bottom-up) or
// row y (top_down), column x; row 48 iti + ipi, column 48 itv + ipv. HALF pixels when half.
void write_image(const std::string& path, Value f, bool top_down, int side = 288, bool half = false,
                 bool with_blue = true) {
  std::vector<float> px(3ull * side * side, 0.0f);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const int row = top_down ? y : side - 1 - y;
      for (int c = 0; c < 3; ++c)
        px[3 * (std::size_t(y) * side + x) + c] =
            row < 288 && x < 288 ? static_cast<float>(f(c, row / 48, row % 48, x / 48, x % 48))
                                 : 0.0f;
    }
  Imf::Header header(side, side);
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  std::vector<std::string> names = {"R", "G"};
  if (with_blue) names.push_back("B");
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(type));
  // The frame buffer holds the file's pixel type (OpenEXR converts on reading only).
  std::vector<Imath::half> hx(px.begin(), px.end());
  const std::size_t size = half ? sizeof(Imath::half) : sizeof(float);
  char* base = half ? reinterpret_cast<char*>(hx.data()) : reinterpret_cast<char*>(px.data());
  Imf::FrameBuffer frame;
  for (std::size_t c = 0; c < names.size(); ++c) {
    frame.insert(names[c], Imf::Slice(type, base + c * size, 3 * size, 3 * size * side));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(frame);
  file.writePixels(side);
}

void expect_same_samples(const Dataset& a, const Dataset& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.theta_i[i], b.theta_i[i]);
    ASSERT_EQ(a.phi_i[i], b.phi_i[i]);
    ASSERT_EQ(a.theta_o[i], b.theta_o[i]);
    ASSERT_EQ(a.phi_o[i], b.phi_o[i]);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(a.brdf[c][i], b.brdf[c][i]) << i << " " << c;
  }
}

bool mentions(const ReadReport& r, const std::string& what) {
  for (const std::string& w : r.warnings) {
    if (w.find(what) != std::string::npos) return true;
  }
  return false;
}

// The image in the documented (bottom-up) order reads to the samples of the .bin of the same
// table, cell for cell, with no warning: the row order agrees with the .bin.
TEST(UtiaExr, BottomUpImageReadsAsTheBin) {
  const auto dir = fresh_dir("utiaexr");
  write_bytes(dir / "t.bin", bin_bytes(physical_value));
  write_image((dir / "t.exr").string(), physical_value, false);
  ReadReport rb, re;
  const Dataset b = read_dataset((dir / "t.bin").string(), {}, &rb);
  const Dataset e = read_dataset((dir / "t.exr").string(), {}, &re);
  EXPECT_EQ(re.format, "utia");
  expect_same_samples(b, e);
  EXPECT_TRUE(rb.warnings.empty());
  EXPECT_TRUE(re.warnings.empty()) << re.warnings.front();
  const std::vector<double> table = [&] {
    std::vector<double> t(kUtiaValues);
    for (int c = 0; c < 3; ++c)
      for (int iti = 0; iti < 6; ++iti)
        for (int ipi = 0; ipi < 48; ++ipi)
          for (int itv = 0; itv < 6; ++itv)
            for (int ipv = 0; ipv < 48; ++ipv)
              t[utia_index(c, iti, ipi, itv, ipv)] = physical_value(c, iti, ipi, itv, ipv);
    return t;
  }();
  const UtiaRowCheck check = check_utia_rows(table);
  EXPECT_EQ(check.verdict, UtiaRowCheck::kInOrder);
  EXPECT_EQ(check.first_block_spread, 0.0);
  EXPECT_GT(check.last_block_spread, 0.1);
}

// An image stored top-down (the rows of theta_i = 0 at the top) is recognised by its values,
// read to the same samples, and the report says how it was read. Half pixels read as well.
TEST(UtiaExr, TopDownImageIsRecognisedAndSaid) {
  const auto dir = fresh_dir("utiaexr");
  write_bytes(dir / "t.bin", bin_bytes(physical_value));
  write_image((dir / "t.exr").string(), physical_value, true, 288, true);
  ReadReport re;
  const Dataset b = read_dataset((dir / "t.bin").string(), {});
  const Dataset e = read_dataset((dir / "t.exr").string(), {}, &re);
  expect_same_samples(b, e);  // the values are exact in half too
  EXPECT_TRUE(mentions(re, "read top-down"));
}

// When neither end's rows agree more than the other's, the order cannot be checked: the image
// is read bottom-up and the report says that the order was not checked.
TEST(UtiaExr, UncheckableOrderIsWarned) {
  const auto dir = fresh_dir("utiaexr");
  write_image((dir / "t.exr").string(), theta_only_value, false);
  ReadReport re;
  const Dataset e = read_dataset((dir / "t.exr").string(), {}, &re);
  EXPECT_TRUE(mentions(re, "could not be checked"));
  EXPECT_EQ(e.theta_i[0], 0.0);
  EXPECT_EQ(e.brdf[0][0], theta_only_value(0, 0, 0, 0, 0));
}

// A .bin whose last rows are the agreeing ones is read as its layout says, with a warning.
TEST(UtiaExr, ReversedBinIsReadAsItsLayoutSaysWithAWarning) {
  const auto dir = fresh_dir("utiaexr");
  auto reversed = [](int c, int iti, int ipi, int itv, int ipv) {
    return physical_value(c, 5 - iti, 47 - ipi, itv, ipv);
  };
  write_bytes(dir / "r.bin", bin_bytes(reversed));
  ReadReport r;
  const Dataset d = read_dataset((dir / "r.bin").string(), {}, &r);
  EXPECT_TRUE(mentions(r, "reverse order"));
  EXPECT_EQ(d.brdf[0][0], reversed(0, 0, 0, 0, 0));
}

// Wrong sizes, missing channels and files that are not images are refused with the file named
// and nothing read.
TEST(UtiaExr, WrongImagesAreLocatedErrors) {
  const auto dir = fresh_dir("utiaexr");
  write_image((dir / "small.exr").string(), physical_value, false, 144);
  EXPECT_NE(error_of([&] {
              read_dataset((dir / "small.exr").string(), {});
            }).find("288 x 288 pixels, this one is 144 x 144"),
            std::string::npos);
  write_image((dir / "rg.exr").string(), physical_value, false, 288, false, false);
  EXPECT_NE(
      error_of([&] { read_dataset((dir / "rg.exr").string(), {}); }).find("channel B missing"),
      std::string::npos);
  // EXR magic, then garbage: OpenEXR's own error, with the file named.
  std::vector<char> bytes = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 'x', 'y'};
  write_bytes(dir / "bad.exr", bytes);
  const std::string e = error_of([&] { read_dataset((dir / "bad.exr").string(), {}); });
  EXPECT_NE(e.find("bad.exr"), std::string::npos) << e;
  EXPECT_NE(e.find("OpenEXR"), std::string::npos) << e;
  // A file named .exr that is a .bin inside is read as the .bin it is.
  write_bytes(dir / "bin.exr", bin_bytes(physical_value));
  EXPECT_EQ(read_dataset((dir / "bin.exr").string(), {}).size(), 288u * 288u);
}

// write_utia_exr writes the documented image: the library's reader and the .bin writer agree
// with it value for value (values exact in float), and a value beyond float is refused.
TEST(UtiaExr, WriterRoundTrips) {
  const auto dir = fresh_dir("utiaexr");
  auto f = [](double ti, double pi, double to, double po) {
    const double lit = ti == 0 ? 0 : std::fmod(pi * 3 + to, 48.0);
    return std::array<double, 3>{ti / 8 + lit, to / 8 + po / 64, 1 + ti / 4 - to / 8};
  };
  write_utia_exr((dir / "w.exr").string(), f);
  write_utia_bin((dir / "w.bin").string(), f);
  ReadReport re;
  expect_same_samples(read_dataset((dir / "w.bin").string(), {}),
                      read_dataset((dir / "w.exr").string(), {}, &re));
  EXPECT_TRUE(re.warnings.empty());
  EXPECT_NE(error_of([&] {
              write_utia_exr((dir / "big.exr").string(), [](double, double, double, double) {
                return std::array<double, 3>{1, 1e300, 1};
              });
            }).find("32-bit float"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "big.exr"));
}

}  // namespace
}  // namespace anisofit
