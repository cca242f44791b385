// The ALTA text reader (io/alta.h): each parametrisation read back to known directions, the
// output conventions, interval columns as sigma, and located errors.
#include <gtest/gtest.h>

#include <cmath>

#include "brdf/frame.h"
#include "io/formats.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::write_text;

constexpr double kRad = kPi / 180;

Dataset read_text(const std::string& text, ReadReport* rep = nullptr) {
  const auto dir = fresh_dir("alta");
  write_text(dir / "d.alta", text);
  return read_dataset((dir / "d.alta").string(), {}, rep);
}

// Spherical angles in radians become the Dataset's degrees unchanged.
TEST(Alta, SphericalRowsAreTheAngles) {
  const Dataset d =
      read_text("#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#PARAM_OUT INV_STERADIAN\n" +
                std::to_string(30 * kRad) + " " + std::to_string(10 * kRad) + " " +
                std::to_string(60 * kRad) + " " + std::to_string(200 * kRad) + " 0.75\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d.theta_i[0], 30, 1e-4);
  EXPECT_NEAR(d.phi_i[0], 10, 1e-4);
  EXPECT_NEAR(d.theta_o[0], 60, 1e-4);
  EXPECT_NEAR(wrap_degrees_360(d.phi_o[0]), 200, 1e-4);
  EXPECT_EQ(d.brdf[0][0], 0.75);
  EXPECT_FALSE(d.isotropic);
}

// ISOTROPIC_TL_TV_PROJ_DPHI: theta_l, then the view's polar angle times the cosine and sine
// of the azimuth difference; the light is at phi = 0 and the Dataset isotropic. Three
// outputs are RGB; INV_STERADIAN_COSINE_FACTOR values are divided by cos theta_l.
TEST(Alta, ProjectedIsotropicRowsAndCosineFactor) {
  const double tl = 40 * kRad, tv = 50 * kRad, dphi = 120 * kRad;
  char row[256];
  std::snprintf(row, sizeof row, "%.17g\t%.17g\t%.17g 0.5 0.25 0.125\n", tl, tv * std::cos(dphi),
                tv * std::sin(dphi));
  ReadReport rep;
  const Dataset d = read_text(
      "# CEA retro-reflection\n#DIM 3 3\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n"
      "#PARAM_OUT INV_STERADIAN_COSINE_FACTOR\n" +
          std::string(row),
      &rep);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(d.isotropic);
  EXPECT_EQ(d.channels, 3);
  EXPECT_NEAR(d.theta_i[0], 40, 1e-9);
  EXPECT_NEAR(d.phi_i[0], 0, 1e-9);
  EXPECT_NEAR(d.theta_o[0], 50, 1e-9);
  EXPECT_NEAR(d.phi_o[0], 120, 1e-9);
  EXPECT_NEAR(d.brdf[0][0], 0.5 / std::cos(tl), 1e-12);
  EXPECT_NEAR(d.brdf[2][0], 0.125 / std::cos(tl), 1e-12);
  EXPECT_EQ(rep.comments.at(0), " CEA retro-reflection");
}

// Rusinkiewicz angles: the half vector at theta_h (phi_h), the light theta_d from it.
TEST(Alta, RusinkiewiczRows) {
  const Dataset d3 = read_text("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n0.3 0.4 1.0 2\n");
  ASSERT_EQ(d3.size(), 1u);
  EXPECT_TRUE(d3.isotropic);
  EXPECT_NEAR(std::acos(d3.half(0).z()), 0.3, 1e-9);
  EXPECT_NEAR(std::acos(d3.half(0).dot(d3.light(0))), 0.4, 1e-9);
  const Dataset d4 = read_text("#DIM 4 1\n#PARAM_IN RUSIN_TH_PH_TD_PD\n0.3 1.2 0.4 1.0 2\n");
  ASSERT_EQ(d4.size(), 1u);
  EXPECT_FALSE(d4.isotropic);
  EXPECT_NEAR(std::atan2(d4.half(0).y(), d4.half(0).x()), 1.2, 1e-9);
  EXPECT_NEAR(std::acos(d4.half(0).z()), 0.3, 1e-9);
}

// #VS 2: the interval (min, max) of each output, sigma its half-width; #VS 1: the half-width.
TEST(Alta, IntervalColumnsBecomeSigma) {
  Dataset d =
      read_text("#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#VS 2\n0.1 0 0.2 3 1.0 0.8 1.4\n");
  ASSERT_TRUE(d.has_sigma);
  EXPECT_NEAR(d.sigma[0][0], 0.3, 1e-15);
  d = read_text("#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#VS 1\n0.1 0 0.2 3 1.0 0.05\n");
  EXPECT_EQ(d.sigma[0][0], 0.05);
}

// Rows below the horizon are counted, not kept; a missing #PARAM_OUT is a warning.
TEST(Alta, BelowHorizonAndDefaults) {
  ReadReport rep;
  const Dataset d = read_text(
      "#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n0.1 0 0.2 3 1\n"
      "0.1 0 1.7 3 1\n",
      &rep);
  EXPECT_EQ(d.size(), 1u);
  EXPECT_EQ(rep.below_horizon, 1u);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("no #PARAM_OUT"), std::string::npos);
}

// Every error names the file and the line.
TEST(Alta, LocatedErrors) {
  auto err = [](const std::string& text) { return error_of([&] { read_text(text); }); };
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN CARTESIAN\n")
                .find("d.alta:2: unknown input parametrisation "
                      "'CARTESIAN'"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n1 2 3 4\n")
                .find("d.alta:1: #DIM gives 3 inputs but SPHERICAL_TL_PL_TV_PV has 4"),
            std::string::npos);
  EXPECT_NE(err("#PARAM_IN RUSIN_TH_TD_PD\n0 0 0 1\n").find("d.alta:2: data before #DIM"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n0.1 0.1 0 1\n0.1 0.1 0\n")
                .find("d.alta:4: 3 fields, 4 expected"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n0.1 x 0 1\n")
                .find("d.alta:3: field 2 'x' is not a finite number"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n#PARAM_OUT ENERGY\n")
                .find("d.alta:3: unknown output parametrisation"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 2\n#PARAM_IN RUSIN_TH_TD_PD\n0.1 0.1 0 1 1\n").find("1 or 3"),
            std::string::npos);
  EXPECT_NE(err("#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#VS 2\n0.1 0 0.2 3 1.0 1.4 0.8\n")
                .find("d.alta:4: the interval of output 1 is empty or reversed"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n").find("no data rows"), std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n#ALTA FORMAT BINARY\n").find("binary"),
            std::string::npos);
}

Dataset read_in(const std::string& text, AngleUnit angles, ReadReport* rep = nullptr) {
  const auto dir = fresh_dir("alta");
  write_text(dir / "d.alta", text);
  ReadOptions options;
  options.angles = angles;
  return read_dataset((dir / "d.alta").string(), options, rep);
}

// ALTA angles are radians. A file written in degrees was read as radians: its angles wrapped
// around the sphere (30 rad is 1719 deg), some rows were fitted as other directions and the
// rest dropped as below the surface, with no word. An angle no radian can be (a polar angle
// beyond pi, any other beyond 2 pi) is now refused where it is, naming --angles degrees.
TEST(Alta, AnglesThatCannotBeRadiansAreRefusedNamingTheOption) {
  auto err = [](const std::string& text) { return error_of([&] { read_text(text); }); };
  const std::string spherical = "#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n";
  EXPECT_NE(err(spherical + "0 0 1 0 0.5\n30 10 60 200 0.75\n")
                .find("d.alta:4: field 1: polar angle 30 is beyond pi, so the file's angles "
                      "cannot be radians (the format's unit); if they are degrees, read the file "
                      "with --angles degrees"),
            std::string::npos);
  EXPECT_NE(
      err(spherical + "0.5 0.1 0.6 200 1\n").find("d.alta:3: field 4: angle 200 is beyond 2 pi"),
      std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n0.5 40 30 1\n")
                .find("d.alta:3: fields 2 and 3: polar angle 50 is beyond pi"),
            std::string::npos);
  EXPECT_NE(err("#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n0.3 45 1 2\n")
                .find("d.alta:3: field 2: polar angle 45 is beyond pi"),
            std::string::npos);
  EXPECT_NE(err("#DIM 4 1\n#PARAM_IN RUSIN_TH_PH_TD_PD\n0.3 90 0.4 1 2\n")
                .find("d.alta:3: field 2: angle 90 is beyond 2 pi"),
            std::string::npos);
  // Radians up to pi and 2 pi are read, written to two decimals too; a polar angle past pi/2
  // is a direction below the surface, counted and not kept (BelowHorizonAndDefaults).
  ReadReport rep;
  EXPECT_EQ(read_in(spherical + "0.1 -6.28 3.15 6.29 1\n0.1 0 0.2 3 1\n", AngleUnit::kRadians, &rep)
                .size(),
            1u);
  EXPECT_EQ(rep.below_horizon, 1u);
}

// --angles degrees (AngleUnit::kDegrees) reads the same file in degrees as the radians file,
// says so, and refuses what no degree can be (a polar angle beyond 180, another beyond 360).
TEST(Alta, AnglesInDegreesWhenTold) {
  const std::string spherical = "#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n";
  ReadReport rep;
  const Dataset d = read_in(spherical + "30 10 60 200 0.75\n", AngleUnit::kDegrees, &rep);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d.theta_i[0], 30, 1e-9);
  EXPECT_NEAR(d.phi_i[0], 10, 1e-9);
  EXPECT_NEAR(d.theta_o[0], 60, 1e-9);
  EXPECT_NEAR(wrap_degrees_360(d.phi_o[0]), 200, 1e-9);
  EXPECT_NE(rep.warnings.back().find("angles read as degrees (--angles degrees)"),
            std::string::npos);
  const double tl = 40, tv = 50, dphi = 120;
  char row[256];
  std::snprintf(row, sizeof row, "%.17g %.17g %.17g 0.5\n", tl, tv * std::cos(dphi * kRad),
                tv * std::sin(dphi * kRad));
  const Dataset projected = read_in(
      "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n" + std::string(row), AngleUnit::kDegrees);
  ASSERT_EQ(projected.size(), 1u);
  EXPECT_NEAR(projected.theta_o[0], 50, 1e-9);
  EXPECT_NEAR(projected.phi_o[0], 120, 1e-9);
  EXPECT_NE(error_of([&] { read_in(spherical + "30 10 60 400 1\n", AngleUnit::kDegrees); })
                .find("d.alta:3: field 4: angle 400 is beyond 360, so the file's angles cannot be "
                      "degrees (--angles degrees); without it they are read as radians"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              read_in(spherical + "200 10 60 40 1\n", AngleUnit::kDegrees);
            }).find("field 1: polar angle 200 is beyond 180"),
            std::string::npos);
}

// The option is the command line's --angles (and load(..., angles=) in Python): it applies to
// the formats whose files carry angles in a unit they do not state.
TEST(Alta, AnglesOptionOnlyForAltaAndAstm) {
  const auto dir = fresh_dir("alta");
  write_text(dir / "s.csv", "theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,180,1\n");
  ReadOptions options;
  options.angles = AngleUnit::kDegrees;
  EXPECT_NE(error_of([&] { read_dataset((dir / "s.csv").string(), options); })
                .find("--angles degrees applies to ALTA and ASTM files only, not to csv files, "
                      "whose angles are degrees already"),
            std::string::npos);
  EXPECT_EQ(angle_unit_from_name("degrees"), AngleUnit::kDegrees);
  EXPECT_NE(error_of([] { angle_unit_from_name("gradians"); }).find("unknown --angles 'gradians'"),
            std::string::npos);
}

}  // namespace
}  // namespace anisofit
