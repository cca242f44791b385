// The gauge and rank deficiency: what the data cannot determine is refused or reported.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

using ::testing::HasSubstr;

// Property: asking to free the shape scale together with ks is refused, with the reason
// (the lobe is homogeneous of degree 1 in its semi-axes).
TEST(FitGauge, FreeingAllFourIsRefusedWithTheReason) {
  FitOptions o;
  try {
    free_parameter("c", FamilyMember::kTakagi, &o);
    FAIL() << "freeing c was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("homogeneous of degree 1"));
    EXPECT_THAT(e.what(), HasSubstr("The gauge holds one of them (c or ks)"));
  }
  EXPECT_THROW(free_parameter("r", FamilyMember::kOhira, &o), Error);
  EXPECT_THROW(free_parameter("all", FamilyMember::kTakagi, &o), Error);
  EXPECT_FALSE(o.free_psi || o.free_ka);
  EXPECT_THAT(gauge_reason(FamilyMember::kTakagi), HasSubstr("homogeneous of degree 1"));
  EXPECT_THROW(gauge_holding("none", 1.0, FamilyMember::kTakagi), Error);
  EXPECT_THROW(gauge_holding("c", 0.0, FamilyMember::kTakagi), Error);
  EXPECT_THROW(gauge_holding("c", std::nan(""), FamilyMember::kTakagi), Error);
  EXPECT_THROW(gauge_holding("r", 1.0, FamilyMember::kTakagi), Error);  // r belongs to ohira
  EXPECT_THROW(gauge_holding("ks", 1.0, FamilyMember::kLambert), Error);
  EXPECT_EQ(gauge_holding("ks", 2.0, FamilyMember::kOhira).kind, Gauge::Kind::kSpecular);
  EXPECT_EQ(gauge_holding("ks", 2.0, FamilyMember::kOhira).value, 2.0);
}

// Property: the gauge-invariant quantities do not depend on the gauge: holding c = 1,
// c = 40 or ks = 0.5 gives the same a/c, b/c, ks*c (and the held value is honoured).
TEST(FitGauge, InvariantsAgreeAcrossGauges) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.1, truth.s2 = 0.3, truth.s3 = 1.0, truth.ks[0] = 1.2, truth.kd[0] = 0.2;
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 8000;
  Noise noise;
  noise.relative = 0.01;
  const Dataset data = synthesize(truth, design, noise, 3);
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  const FitResult base = fit(data, o);
  EXPECT_EQ(base.params.s3, 1.0);
  for (const std::string g : {"c=40", "ks=0.5"}) {
    o.gauge = g == "c=40" ? gauge_holding("c", 40.0, FamilyMember::kTakagi)
                          : gauge_holding("ks", 0.5, FamilyMember::kTakagi);
    const FitResult r = fit(data, o);
    SCOPED_TRACE(g);
    if (g == "c=40") {
      EXPECT_EQ(r.params.s3, 40.0);
    }
    if (g == "ks=0.5") {
      EXPECT_EQ(r.params.ks[0], 0.5);
    }
    EXPECT_NEAR(r.params.s1 / r.params.s3, base.params.s1 / base.params.s3, 1e-7);
    EXPECT_NEAR(r.params.s2 / r.params.s3, base.params.s2 / base.params.s3, 1e-7);
    EXPECT_NEAR(r.params.ks[0] * r.params.s3, base.params.ks[0] * base.params.s3, 1e-6);
    EXPECT_EQ(r.gauge, g);
    // The invariants' standard errors are gauge-independent too.
    EXPECT_NEAR(r.invariant_stderrs[0].values[0], base.invariant_stderrs[0].values[0],
                1e-3 * base.invariant_stderrs[0].values[0]);
  }
}

// Property: data that cannot determine the lobe shape (every sample exactly at the
// specular peak H = N, where the lobe is 2c whatever a and b) is reported as rank
// deficient in the warnings, with unknown standard errors, instead of a crash.
TEST(FitGauge, RankDeficiencyIsReported) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.1, truth.s2 = 0.3, truth.ks[0] = 1.0, truth.kd[0] = 0.3;
  Dataset data;
  data.source = "peak-only";
  for (double theta = 0.0; theta <= 80.0; theta += 2.0) {
    for (double phi = 0.0; phi < 360.0; phi += 30.0) {
      const auto i = intensity(truth, direction_from_degrees(theta, phi),
                               direction_from_degrees(theta, phi + 180.0));
      const double f = brdf_from_intensity(i[0], std::cos(theta * kDegToRad));
      data.add_sample(theta, phi, theta, phi + 180.0, &f);
    }
  }
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  const FitResult r = fit(data, o);
  EXPECT_TRUE(r.rank_deficient);
  EXPECT_TRUE(testing::has_warning(r, "rank deficient")) << testing::warning_list(r);
  EXPECT_TRUE(testing::has_warning(r, "b/c"));
  // No sample lies on the lobe's shoulder, and the user is told so in words.
  EXPECT_TRUE(testing::has_warning(r, "narrower than the sampling"));
  // ks*c and kd are still determined by the data (2 ks c + kd cos theta_i).
  EXPECT_NEAR(r.params.ks[0] * r.params.s3, 1.0, 1e-6);
  EXPECT_NEAR(r.params.kd[0], 0.3, 1e-6);
}

// Property: collinear linear terms (a freed ambient term on data at a single incidence
// angle, where kd cos theta_i and ka cannot be told apart) are reported as rank deficient.
TEST(FitGauge, CollinearAmbientAndDiffuseAreReported) {
  Dataset data;
  data.source = "one-incidence";
  for (double theta_o = 0.0; theta_o <= 80.0; theta_o += 5.0) {
    for (double phi = 0.0; phi < 360.0; phi += 45.0) {
      const double f = 0.2;
      data.add_sample(40.0, 0.0, theta_o, phi, &f);
    }
  }
  FitOptions o;
  o.model = FamilyMember::kLambert;
  o.free_ka = true;
  const FitResult r = fit(data, o);
  EXPECT_TRUE(r.rank_deficient);
  EXPECT_TRUE(testing::has_warning(r, "kd")) << testing::warning_list(r);
  EXPECT_TRUE(testing::has_warning(r, "ka"));
}

}  // namespace
}  // namespace anisofit
