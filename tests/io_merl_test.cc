// The MERL binary reader and writer (io/merl.h) on small tables written byte for byte.
#include <gtest/gtest.h>

#include <cmath>

#include "brdf/frame.h"
#include "io/formats.h"
#include "io/merl.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::put;
using testing::write_bytes;

constexpr int kH = 3, kD = 2, kP = 4;

// Header of three int32, then three planar float64 channels; cell (ih, id, ip) at
// ip + kP (id + kD ih). Cell (1, 0, 2) of channel 0 is "not measured" (-1).
std::vector<char> merl_bytes(int h = kH, int d = kD, int p = kP) {
  std::vector<char> b;
  put<std::int32_t>(&b, h), put<std::int32_t>(&b, d), put<std::int32_t>(&b, p);
  for (int c = 0; c < 3; ++c)
    for (int ih = 0; ih < h; ++ih)
      for (int id = 0; id < d; ++id)
        for (int ip = 0; ip < p; ++ip) {
          const bool unmeasured = c == 0 && ih == 1 && id == 0 && ip == 2;
          put(&b, unmeasured ? -1.0 : 1000.0 * c + 100.0 * ih + 10.0 * id + ip + 1.0);
        }
  return b;
}

// Each measured cell above the horizon becomes one sample at its centre: the half vector at
// theta_h = ((ih + 0.5)/n)^2 90 deg, the light theta_d = (id + 0.5) 90/n deg away from it,
// the stored value times the channel's scale; the Dataset is isotropic.
TEST(Merl, ReadsCellsAtTheirCentresWithScales) {
  const auto dir = fresh_dir("merl");
  write_bytes(dir / "m.binary", merl_bytes());
  ReadReport rep;
  const Dataset d = read_dataset((dir / "m.binary").string(), {}, &rep);
  EXPECT_TRUE(d.isotropic);
  EXPECT_EQ(rep.records, 24u);
  EXPECT_EQ(rep.unmeasured, 1u);
  EXPECT_EQ(d.size() + rep.unmeasured + rep.below_horizon, 24u);
  ASSERT_GT(d.size(), 10u);
  int matched = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Vec3<double> h = d.half(i);
    const double th = std::acos(std::min(1.0, h.z())) * kRadToDeg;
    const double td = std::acos(std::min(1.0, h.dot(d.light(i)))) * kRadToDeg;
    for (int ih = 0; ih < kH; ++ih)
      for (int id = 0; id < kD; ++id) {
        const double u = (ih + 0.5) / kH;
        if (std::fabs(th - u * u * 90) < 1e-6 && std::fabs(td - (id + 0.5) * 45) < 1e-6) {
          // phi_d from the value's last digit: the stored value is 100 ih + 10 id + ip + 1.
          const double ip =
              std::round(d.brdf[1][i] / kMerlScale[1] - 1000 - 100 * ih - 10 * id - 1);
          EXPECT_NEAR(d.brdf[0][i], (100.0 * ih + 10 * id + ip + 1) * kMerlScale[0], 1e-15);
          EXPECT_NEAR(d.brdf[2][i], (2000.0 + 100 * ih + 10 * id + ip + 1) * kMerlScale[2], 1e-15);
          ++matched;
        }
      }
  }
  EXPECT_EQ(matched, static_cast<int>(d.size()));
}

// The grid convention on one cell: light and view of cell (0, 1, 1) of a 90 x 90 x 180 grid.
TEST(Merl, CellDirectionsFollowRusinkiewicz) {
  Vec3<double> l, v;
  merl_cell_directions(MerlGrid{}, 0, 1, 1, &l, &v);
  const Vec3<double> h = half_vector(l, v);
  EXPECT_NEAR(std::acos(h.z()) * kRadToDeg, std::pow(0.5 / 90, 2) * 90, 1e-9);
  EXPECT_NEAR(std::acos(h.dot(l)) * kRadToDeg, 1.5, 1e-9);
  // phi_d: the azimuth of the light about the half vector, measured from the plane of h and z.
  const Vec3<double> x = Vec3<double>(0, 1, 0).cross(h).normalized();
  EXPECT_NEAR(std::atan2(l.y(), l.dot(x)) * kRadToDeg, 1.5, 1e-6);
  EXPECT_NEAR(l.norm(), 1.0, 1e-15);
  EXPECT_NEAR(v.norm(), 1.0, 1e-15);
}

// Truncated files, wrong dimensions and a short header are refused by name, with the sizes.
TEST(Merl, LocatedErrors) {
  const auto dir = fresh_dir("merl");
  std::vector<char> b = merl_bytes();
  b.resize(b.size() - 1);
  write_bytes(dir / "t.binary", b);
  std::string e = error_of([&] { read_dataset((dir / "t.binary").string(), {}); });
  EXPECT_NE(e.find("t.binary"), std::string::npos);
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  write_bytes(dir / "h.binary", std::vector<char>(8, 0));
  EXPECT_NE(error_of([&] { read_dataset((dir / "h.binary").string(), {}); }).find("12 bytes"),
            std::string::npos);
  b = merl_bytes();
  const std::int32_t bad = -90;
  std::memcpy(b.data() + 4, &bad, 4);
  write_bytes(dir / "d.binary", b);
  e = error_of([&] { read_dataset((dir / "d.binary").string(), {}); });
  EXPECT_NE(e.find("dimension 2 at byte 4 is -90"), std::string::npos) << e;
}

// write_merl then read_merl gives the function's values at the same directions.
TEST(Merl, WriterRoundTrips) {
  const auto dir = fresh_dir("merl");
  const auto path = (dir / "w.binary").string();
  const MerlGrid g{6, 5, 8};
  auto f = [](double ti, double, double to, double) {
    return std::array<double, 3>{0.1 + ti / 90, 0.2 + to / 90, 0.3};
  };
  write_merl(path, f, g);
  ReadReport rep;
  const Dataset d = read_dataset(path, {}, &rep);
  EXPECT_EQ(rep.unmeasured + rep.below_horizon + d.size(), g.cells());
  EXPECT_EQ(rep.below_horizon, 0u);  // the writer marks them unmeasured
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_NEAR(d.brdf[0][i], 0.1 + d.theta_i[i] / 90, 1e-12);
    EXPECT_NEAR(d.brdf[1][i], 0.2 + d.theta_o[i] / 90, 1e-12);
    EXPECT_NEAR(d.brdf[2][i], 0.3, 1e-12);
  }
}

}  // namespace
}  // namespace anisofit
