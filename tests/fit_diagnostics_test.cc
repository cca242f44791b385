// Diagnostics that tell the truth: each warning fires where the data do not support the
// result, and stays silent on clean data.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fit/diagnostics.h"
#include "fit/held_tests.h"
#include "fit/problem.h"
#include "fit/selection.h"
#include "fit/solver.h"
#include "fit_test_util.h"
#include "samples/regions.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

ModelParams takagi(double a, double b, double ks, double kd) {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.s1 = a, p.s2 = b, p.s3 = 1.0, p.ks[0] = ks, p.kd[0] = kd;
  return p;
}

Dataset random_design(const ModelParams& truth, double relative_noise, std::uint64_t seed,
                      std::size_t count = 2000) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = count;
  Noise noise;
  noise.relative = relative_noise;
  return synthesize(truth, design, noise, seed);
}

// Property: a specular term too weak for the noise (peak 0.04 on a diffuse level of 5, 3 %
// noise, where the lambert fit has the lower BIC and the fitted a/c, b/c are off by 50 % or
// more) carries "the lobe is not significant"; a clear lobe does not.
TEST(FitDiagnostics, AWeakLobeIsReportedAsNotSignificant) {
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  const FitResult weak = fit(random_design(takagi(0.05, 0.3, 0.02, 5.0), 0.03, 1), o);
  EXPECT_TRUE(testing::has_warning(weak, WarningCode::kLobeNotSignificant))
      << testing::warning_list(weak);
  EXPECT_TRUE(testing::has_warning(weak, "the lobe is not significant"));
  const FitResult clear = fit(random_design(takagi(0.05, 0.3, 1.0, 0.2), 0.01, 1), o);
  EXPECT_FALSE(testing::has_warning(clear, WarningCode::kLobeNotSignificant))
      << testing::warning_list(clear);
}

// Property: the lambert fit's BIC in closed form (two passes over the fit's own residual
// arrays) is the BIC of fitting lambert itself, to far below the evidence threshold (10),
// whatever the internal intensity scale: one channel and RGB, with sigma and without, ka free,
// and kd at its bound 0 with ka free (an intensity that falls as cos theta_i grows). Where the
// lambert fit is not linear least squares (log residuals, a robust loss) there is no closed
// form (NaN).
TEST(FitDiagnostics, LambertBicInClosedFormIsTheLambertFits) {
  ModelParams rgb = takagi(0.1, 0.3, 1.0, 0.2);
  rgb.channels = 3, rgb.ks = {1.0, 0.7, 0.5}, rgb.kd = {0.2, 0.3, 0.1};
  // I = 0.5 - 0.3 cos theta_i, with a small deterministic ripple: lambert's best kd is < 0.
  Dataset falling;
  falling.channels = 1;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 30; ++j) {
      const double ti = 1.0 + 2.1 * i, to = 1.5 + 2.9 * j, cos_i = std::cos(ti * kDegToRad);
      const double value = (0.5 - 0.3 * cos_i) * (1.0 + 0.01 * std::sin(7.0 * i + 3.0 * j)) / cos_i;
      falling.add_sample(ti, 10.0 * i, to, 7.0 * j, &value);
    }
  struct Case {
    const char* name;
    ModelParams truth;
    bool free_ka, sigma;
  } cases[] = {{"1 channel", takagi(0.08, 0.3, 1.0, 0.2), false, false},
               {"rgb, ka free", rgb, true, false},
               {"rgb, sigma", rgb, false, true},
               {"kd at 0, ka free", rgb, true, false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Design design;
    design.kind = DesignKind::kRandom;
    design.count = 3000;
    Noise noise;
    noise.relative = 0.02;
    noise.floor = 0.01;
    noise.record_sigma = c.sigma;
    const bool at_bound = std::string(c.name) == "kd at 0, ka free";
    const Dataset data = at_bound ? falling : synthesize(c.truth, design, noise, 4);
    ASSERT_EQ(data.has_sigma, c.sigma);
    FitOptions o;
    o.model = FamilyMember::kLambert;
    o.free_ka = c.free_ka;
    const FitResult f = fit(data, o);
    if (at_bound) {
      ASSERT_EQ(f.params.kd[0], 0.0) << "the case must hold kd at its bound";
    }
    for (double scale : {1.0, 3.7}) {
      const ResidualData rd = make_residual_data(
          data, FamilyMember::kLambert, ResidualSpace::kLinear, nullptr, nullptr, scale, 2);
      EXPECT_NEAR(lambert_bic(rd, data.has_sigma, c.free_ka, 2), f.bic, 1e-3) << scale;
    }
  }
  const Dataset data = random_design(takagi(0.1, 0.3, 1.0, 0.2), 0.02, 5);
  const ResidualData log_rd = make_residual_data(data, FamilyMember::kLambert, ResidualSpace::kLog,
                                                 nullptr, nullptr, 1.0, 2);
  EXPECT_TRUE(std::isnan(lambert_bic(log_rd, false, false, 2)));
}

// Property: a region whose data are all zero gets a finite relative error, marked as
// floored, instead of inf (or 1e41 for data of 1e-40).
TEST(FitDiagnostics, RegionRelativeErrorOfZeroDataIsFloored) {
  Dataset data = random_design(takagi(0.05, 0.3, 1.0, 0.2), 0.01, 2);
  data.source = "zero-retro";
  std::size_t zeroed = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (classify_sample(data, i) == Region::kOther) {
      data.brdf[0][i] = 1e-40;
      ++zeroed;
    }
  }
  ASSERT_GT(zeroed, 10u);
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  const FitResult r = fit(data, o);
  const RegionError& other = r.by_region[static_cast<int>(Region::kOther)];
  EXPECT_TRUE(std::isfinite(other.relative_error));
  EXPECT_LT(other.relative_error, 1e3);
  EXPECT_TRUE(other.floored);
  const RegionError& specular = r.by_region[static_cast<int>(Region::kSpecular)];
  EXPECT_FALSE(specular.floored);
}

// Property: "the lobe is narrower than the sampling" does not fire when the shape is
// determined anyway: a noise-free fit, and the planes design (three incidence planes),
// whose fit recovers a/c and b/c within 2 %.
TEST(FitDiagnostics, NoLobeResolutionAlarmWhenTheShapeIsDetermined) {
  const ModelParams truth = takagi(0.05, 0.3, 1.0, 0.2);
  Design design;
  design.kind = DesignKind::kPlanes;
  for (double noise_level : {0.0, 0.01}) {
    Noise noise;
    noise.relative = noise_level;
    const Dataset data = synthesize(truth, design, noise, 3);
    FitOptions o;
    o.model = FamilyMember::kTakagi;
    const FitResult r = fit(data, o);
    const auto e = testing::invariant_errors(r.params, truth);
    ASSERT_LT(std::max(e.ratio1, e.ratio2), 0.02) << testing::describe(r.params);
    EXPECT_FALSE(testing::has_warning(r, WarningCode::kLobeUnresolved))
        << noise_level << " " << testing::warning_list(r);
  }
}

// Property: 200 rows all at one geometry cannot identify any lobe: compare does not conclude
// "anisotropy supported" and says the design cannot identify the candidates it left out.
TEST(FitDiagnostics, CompareDoesNotConcludeFromOneGeometry) {
  const ModelParams truth = takagi(0.05, 0.3, 1.0, 0.2);
  Dataset data;
  data.source = "one-geometry";
  RandomStream rng(5);
  const auto i = intensity(truth, direction_from_degrees(30, 0), direction_from_degrees(35, 170));
  for (int k = 0; k < 200; ++k) {
    const double f =
        brdf_from_intensity(i[0], std::cos(30 * kDegToRad)) * (1.0 + 0.01 * rng.gaussian());
    data.add_sample(30, 0, 35, 170, &f);
  }
  CompareOptions co;
  co.folds = 0;
  const Selection sel = compare_models(data, co);
  EXPECT_NE(sel.selected_model, "takagi");
  EXPECT_NE(sel.selected_model, "ohira");
  EXPECT_FALSE(sel.verdict.rank_deficient.empty());
}

// Property: psi held at 0 while the scratches run at 5 deg (b/a = 20, where b/c is then
// biased by 20 %) is reported with the psi a free fit finds; data aligned with psi = 0 are
// not.
TEST(FitDiagnostics, AMisalignedHeldPsiIsReported) {
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  ModelParams truth = takagi(0.01, 0.2, 0.5, 0.1);
  const FitResult aligned = fit(random_design(truth, 0.01, 1), o);
  EXPECT_FALSE(testing::has_warning(aligned, WarningCode::kPsiHeldMisfits))
      << testing::warning_list(aligned);
  truth.psi = 5.0 * kDegToRad;
  const FitResult misaligned = fit(random_design(truth, 0.01, 1), o);
  EXPECT_TRUE(testing::has_warning(misaligned, WarningCode::kPsiHeldMisfits))
      << testing::warning_list(misaligned);
  EXPECT_TRUE(testing::has_warning(misaligned, "--free psi"));
}

// A request to stop (Interrupted) that reaches the refit of an alternative stops the fit: it is
// not taken for a refit that failed, which the fit goes on without (before, Ctrl-C during the
// psi-free refit of a fit with psi held was lost and the fit returned as if never asked). The
// same for the ka-free refit. Both refit only where their score test found evidence.
TEST(FitDiagnostics, AnInterruptedRefitIsNotAFailedOne) {
  FitOptions o;
  o.model = FamilyMember::kTakagi;  // psi and ka held: their tests refit with them free
  const Dataset data = random_design(takagi(0.05, 0.2, 0.5, 0.1), 0.01, 1, 200);
  FitResult result;
  HeldScores evidence;
  evidence.psi_tested = evidence.ka_tested = true;
  evidence.psi.p_value = evidence.ka.p_value = 0.0;
  int refits = 0;
  const RefitFn stopped = [&](const FitOptions&) -> FitResult {
    ++refits;
    throw Interrupted();
  };
  EXPECT_THROW(held_psi_test(data, o, evidence, stopped, &result), Interrupted);
  EXPECT_THROW(held_ka_test(o, evidence, stopped, &result), Interrupted);
  const RefitFn failed = [&](const FitOptions&) -> FitResult {
    ++refits;
    throw Error("the refit failed");
  };
  EXPECT_NO_THROW(held_psi_test(data, o, evidence, failed, &result));
  EXPECT_NO_THROW(held_ka_test(o, evidence, failed, &result));
  EXPECT_EQ(refits, 4);
  // No evidence: no refit.
  HeldScores none = evidence;
  none.psi.p_value = none.ka.p_value = 0.5;
  held_psi_test(data, o, none, failed, &result);
  held_ka_test(o, none, failed, &result);
  EXPECT_EQ(refits, 4);
}

}  // namespace
}  // namespace anisofit
