// The ASTM E1392 reader (io/astm.h): radians to degrees, columns by VARS, located errors.
#include <gtest/gtest.h>

#include "io/formats.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::write_text;

Dataset read_text(const std::string& text, ReadReport* rep = nullptr) {
  const auto dir = fresh_dir("astm");
  write_text(dir / "d.astm", text);
  return read_dataset((dir / "d.astm").string(), {}, rep);
}

// Rows in VARS order, angles in radians; the channels after the angles are RGB; other header
// keywords are kept as comments; a transmission row (theta_s > 90 deg) is counted, not kept.
TEST(Astm, ReadsRowsByVars) {
  ReadReport rep;
  const Dataset d = read_text(
      "SOURCE Cornell light measurement\r\nNUM_POINTS 3\r\n"
      "VARS theta_i,phi_i,theta_s,phi_s,R,G,B\r\n"
      "0.5235987755982988,0,1.0471975511965976,3.141592653589793,0.1,0.2,0.3\r\n"
      "1.5707963267948966, 1.5707963267948966, 0.2, 0, -0.01, 0.02, 0.03\r\n"
      "0.1,0,1.8,0,1,1,1\r\n",
      &rep);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.channels, 3);
  EXPECT_DOUBLE_EQ(d.theta_i[0], 30);
  EXPECT_DOUBLE_EQ(d.theta_o[0], 60);
  EXPECT_DOUBLE_EQ(d.phi_o[0], 180);
  EXPECT_EQ(d.brdf[2][0], 0.3);
  EXPECT_EQ(d.theta_i[1], 90.0);  // pi/2 exactly 90, not 90.00000000000001
  EXPECT_EQ(d.brdf[0][1], -0.01);
  EXPECT_EQ(rep.negative_values, 1u);
  EXPECT_EQ(rep.below_horizon, 1u);
  EXPECT_EQ(rep.comments.at(0), "SOURCE Cornell light measurement");
}

// One channel of any name; VARS may list the angles in another order.
TEST(Astm, OneChannelAnyOrder) {
  const Dataset d = read_text("NUM_POINTS 1\nVARS phi_s theta_s phi_i theta_i Y\n0 0.2 0 0.1 5\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.channels, 1);
  EXPECT_NEAR(d.theta_i[0], 0.1 * 180 / kPi, 1e-12);
  EXPECT_NEAR(d.theta_o[0], 0.2 * 180 / kPi, 1e-12);
  EXPECT_EQ(d.brdf[0][0], 5);
}

// Every error names the file and the line.
TEST(Astm, LocatedErrors) {
  auto err = [](const std::string& text) { return error_of([&] { read_text(text); }); };
  EXPECT_NE(err("VARS theta_i phi_i theta_s phi_s R\n0 0 0 0 1\n")
                .find("d.astm:2: data before "
                      "NUM_POINTS"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 2\nVARS theta_i phi_i theta_s phi_s R\n0 0 0 0 1\n")
                .find("d.astm:3: NUM_POINTS says 2 rows, the file has 1 (truncated?)"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 1\nVARS theta_i phi_i theta_s R\n").find("d.astm:2: VARS lacks phi_s"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 1\nVARS theta_i phi_i theta_s phi_s R G\n").find("2 channels"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 1\nVARS theta_i phi_i theta_s phi_s R\n0 0 0 1\n")
                .find("d.astm:3: 4 fields, 5 expected"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 1\nVARS theta_i phi_i theta_s phi_s R\n0 0 0 0 1e999\n")
                .find("d.astm:3: field 5 (r) '1e999' is not a finite number"),
            std::string::npos);
  EXPECT_NE(err("NUM_POINTS 1\nVARS theta_i phi_i theta_s phi_s R\n-0.1 0 0 0 1\n")
                .find("d.astm:3: theta_i -0.1 is negative"),
            std::string::npos);
}

// ASTM angles are radians: a file in degrees read as radians wrapped around the sphere. A
// theta beyond pi or a phi beyond 2 pi is refused where it is, naming --angles degrees, which
// reads the file in degrees (exactly: 30 stays 30); there a theta beyond 180 or a phi beyond
// 360 is refused. A theta between pi/2 and pi remains a transmission row, counted.
TEST(Astm, AnglesThatCannotBeRadiansAreRefusedNamingTheOption) {
  auto err = [](const std::string& text) { return error_of([&] { read_text(text); }); };
  const std::string head = "NUM_POINTS 2\nVARS theta_i phi_i theta_s phi_s R\n";
  EXPECT_NE(err(head + "0.5 0 0.6 3.1 1\n30 0 60 180 1\n")
                .find("d.astm:4: theta_i: polar angle 30 is beyond pi, so the file's angles "
                      "cannot be radians (the format's unit); if they are degrees, read the file "
                      "with --angles degrees"),
            std::string::npos);
  EXPECT_NE(err(head + "0.5 0 0.6 3.1 1\n0.5 0 0.6 180 1\n")
                .find("d.astm:4: phi_s: angle 180 is beyond 2 pi"),
            std::string::npos);
  const auto dir = fresh_dir("astm");
  write_text(dir / "d.astm", head + "0 0 0 0 1\n30 0 60 180 1\n");
  ReadOptions degrees;
  degrees.angles = AngleUnit::kDegrees;
  ReadReport rep;
  const Dataset d = read_dataset((dir / "d.astm").string(), degrees, &rep);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.theta_i[1], 30.0);
  EXPECT_EQ(d.theta_o[1], 60.0);
  EXPECT_EQ(d.phi_o[1], 180.0);
  EXPECT_NE(rep.warnings.back().find("angles read as degrees"), std::string::npos);
  write_text(dir / "d.astm", head + "0 0 0 0 1\n30 0 60 400 1\n");
  EXPECT_NE(error_of([&] {
              read_dataset((dir / "d.astm").string(), degrees);
            }).find("d.astm:4: phi_s: angle 400 is beyond 360"),
            std::string::npos);
  write_text(dir / "d.astm", head + "0 0 0 0 1\n95 0 60 40 1\n");
  EXPECT_EQ(read_dataset((dir / "d.astm").string(), degrees, &rep).size(), 1u);
  EXPECT_EQ(rep.below_horizon, 1u);
}

}  // namespace
}  // namespace anisofit
