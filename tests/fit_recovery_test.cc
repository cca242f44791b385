// Recovery of known parameters from synthetic data, from the default initialisation (no
// --init): the fitter must find the global optimum by itself.
#include <gtest/gtest.h>

#include <cstdio>

#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

using testing::describe;
using testing::invariant_errors;
using testing::random_truth;

constexpr int kDraws = 50;
constexpr double kTolerance = 1e-6;

// The psi tolerance scales with how anisotropic the lobe is: for a round lobe psi has no
// effect on the data, and its error grows like (value error) / (1 - s1/s2).
double psi_tolerance_deg(const ModelParams& t) {
  const double anisotropy = std::fabs(1.0 - std::min(t.s1, t.s2) / std::max(t.s1, t.s2));
  return anisotropy < 1e-3 ? 180.0 : kTolerance * kRadToDeg / anisotropy;
}

void run_recovery(Lobe lobe, const Design& design, const char* label) {
  std::mt19937_64 rng(lobe == Lobe::kTakagi ? 11 : 12);
  double worst = 0.0;
  std::string worst_case;
  int misses = 0;
  for (int draw = 0; draw < kDraws; ++draw) {
    const ModelParams truth = random_truth(rng, lobe, true);
    const Dataset data = synthesize(truth, design, Noise{}, 1000 + draw);
    FitOptions options;
    options.model = lobe == Lobe::kTakagi ? FamilyMember::kTakagi : FamilyMember::kOhira;
    options.free_psi = true;
    const FitResult r = fit(data, options);
    const auto e = invariant_errors(r.params, truth);
    const bool miss = e.max_shape() > kTolerance || e.psi_deg > psi_tolerance_deg(truth);
    if (miss) {
      ++misses;
      std::printf("[%s] miss: truth %s\n          fit   %s (%s)\n", label, describe(truth).c_str(),
                  describe(r.params).c_str(), r.termination.c_str());
    }
    if (e.max_shape() >= worst) {
      worst = e.max_shape();
      worst_case = describe(truth) + " -> " + describe(r.params);
    }
  }
  std::printf("[%s] %d draws, %d misses; worst invariant error %.3g at %s\n", label, kDraws, misses,
              worst, worst_case.c_str());
  EXPECT_EQ(misses, 0) << label;
}

// Property: noise-free model T data on a random hemisphere design is fitted back to the
// true gauge-invariant quantities (a/c, b/c, ks*c, kd, psi) within 1e-6, for 50 random
// surfaces with psi free, from no initial guess.
TEST(FitRecovery, TakagiRandomHemisphere) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  design.grazing = 200;
  run_recovery(Lobe::kTakagi, design, "takagi/random");
}

// Property: the same for model O.
TEST(FitRecovery, OhiraRandomHemisphere) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  design.grazing = 200;
  run_recovery(Lobe::kOhira, design, "ohira/random");
}

// Property: an RGB fit recovers the shared shape and every channel's ks and kd (a metal-like
// coloured ks with a plastic-like coloured kd, psi free and rotated brushing).
TEST(FitRecovery, RgbSharedShapePerChannelCoefficients) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.channels = 3;
  truth.s1 = 0.06, truth.s2 = 0.25, truth.s3 = 1.0, truth.psi = 35.0 * kDegToRad;
  truth.ks = {0.95, 0.8, 0.6};
  truth.kd = {0.3, 0.1, 0.05};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  const Dataset data = synthesize(truth, design, Noise{}, 5);
  FitOptions options;
  options.model = FamilyMember::kTakagi;
  options.free_psi = true;
  const FitResult r = fit(data, options);
  const auto e = invariant_errors(r.params, truth);
  EXPECT_LT(e.max_shape(), kTolerance) << describe(r.params);
  EXPECT_LT(e.psi_deg, 1e-6);
  ASSERT_EQ(r.params.channels, 3);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r.params.ks[c], truth.ks[c], 1e-6 * truth.ks[c]) << "channel " << c;
    EXPECT_NEAR(r.params.kd[c], truth.kd[c], 1e-6) << "channel " << c;
  }
}

// Property: brushing turned by psi is recovered in canonical form, also when the truth is
// given "the other way round" (a > b, equivalent to b, a with psi + 90 degrees).
TEST(FitRecovery, RotatedBrushingCanonicalForm) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.3, truth.s2 = 0.05, truth.s3 = 1.0, truth.psi = 20.0 * kDegToRad;  // a > b
  truth.ks[0] = 1.0, truth.kd[0] = 0.2;
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  const Dataset data = synthesize(truth, design, Noise{}, 6);
  FitOptions options;
  options.model = FamilyMember::kTakagi;
  options.free_psi = true;
  const FitResult r = fit(data, options);
  EXPECT_NEAR(r.params.s1, 0.05, 1e-7);
  EXPECT_NEAR(r.params.s2, 0.3, 1e-7);
  EXPECT_NEAR(r.params.psi * kRadToDeg, -70.0, 1e-6);  // 20 + 90 wrapped into (-90, 90]
  EXPECT_LE(r.params.s1, r.params.s2);
}

// Property: the simpler members recover their own data: takagi-iso (a = b) and lambert.
TEST(FitRecovery, SimplerMembers) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 5000;
  ModelParams iso = ModelParams::defaults(Lobe::kTakagi);
  iso.s1 = iso.s2 = 0.15, iso.s3 = 1.0, iso.ks[0] = 2.0, iso.kd[0] = 0.4;
  FitOptions options;
  options.model = FamilyMember::kTakagiIso;
  FitResult r = fit(synthesize(iso, design, Noise{}, 7), options);
  EXPECT_NEAR(r.params.s1, 0.15, 1e-7);
  EXPECT_NEAR(r.params.s2, 0.15, 1e-7);
  EXPECT_NEAR(r.params.ks[0], 2.0, 1e-6);
  EXPECT_NEAR(r.params.kd[0], 0.4, 1e-7);

  ModelParams lambert = ModelParams::defaults(Lobe::kTakagi);
  lambert.ks[0] = 0.0, lambert.kd[0] = 0.7;
  options.model = FamilyMember::kLambert;
  r = fit(synthesize(lambert, design, Noise{}, 8), options);
  EXPECT_NEAR(r.params.kd[0], 0.7, 1e-9);
  EXPECT_EQ(r.params.ks[0], 0.0);
}

// Property: --init starts from the user's values (the grid is skipped) and still converges;
// the log residual space recovers the truth as well.
TEST(FitRecovery, UserInitAndLogResidual) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.08, truth.s2 = 0.2, truth.s3 = 1.0, truth.ks[0] = 1.5, truth.kd[0] = 0.1;
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 10000;
  const Dataset data = synthesize(truth, design, Noise{}, 9);
  FitOptions options;
  options.model = FamilyMember::kTakagi;
  options.init = {{"a", {0.1}}, {"b", {0.3}}};
  FitResult r = fit(data, options);
  EXPECT_EQ(r.starts_tried, 1);
  EXPECT_LT(invariant_errors(r.params, truth).max_shape(), kTolerance) << describe(r.params);

  options.init.clear();
  options.residual = ResidualSpace::kLog;
  r = fit(data, options);
  EXPECT_LT(invariant_errors(r.params, truth).max_shape(), kTolerance) << describe(r.params);
}

}  // namespace
}  // namespace anisofit

namespace anisofit {
namespace {

// Property: on the coarse UTIA-style grid (15 degree polar steps) a narrow lobe can fall
// between samples; then the fit must either still recover the truth or say, in a warning,
// that the lobe is narrower than the sampling. Never a silent wrong answer.
TEST(FitRecovery, CoarseGridRecoversOrWarns) {
  Design design;
  design.kind = DesignKind::kUtia;
  std::mt19937_64 rng(13);
  int recovered = 0, warned = 0, silent_misses = 0;
  for (int draw = 0; draw < 20; ++draw) {
    const ModelParams truth = testing::random_truth(rng, Lobe::kTakagi, false);
    const Dataset data = synthesize(truth, design, Noise{}, 40 + draw);
    FitOptions options;
    options.model = FamilyMember::kTakagi;
    const FitResult r = fit(data, options);
    const bool ok = testing::invariant_errors(r.params, truth).max_shape() <= 1e-6;
    const bool warning = testing::has_warning(r, "narrower than the sampling");
    recovered += ok;
    warned += warning;
    if (!ok && !warning) {
      ++silent_misses;
      std::printf("silent miss: truth %s fit %s\n", testing::describe(truth).c_str(),
                  testing::describe(r.params).c_str());
    }
  }
  std::printf("utia grid: %d of 20 recovered, %d warned of a lobe narrower than the sampling\n",
              recovered, warned);
  EXPECT_EQ(silent_misses, 0);
}

}  // namespace
}  // namespace anisofit

namespace anisofit {
namespace {

// Property: the same with 1 % noise and narrow lobes (a/c in [0.02, 0.1]): either the
// gauge-invariant quantities lie within 4 reported standard errors of the truth, or the
// fit warns that the lobe is narrower than the sampling.
TEST(FitRecovery, CoarseGridNoisyNarrowLobesRecoverOrWarn) {
  Design design;
  design.kind = DesignKind::kUtia;
  Noise noise;
  noise.relative = 0.01;
  noise.record_sigma = true;
  std::mt19937_64 rng(14);
  int warned = 0, silent_misses = 0;
  for (int draw = 0; draw < 20; ++draw) {
    ModelParams truth = testing::random_truth(rng, Lobe::kTakagi, false);
    truth.s1 = testing::log_uniform(rng, 0.02, 0.1);
    truth.s2 = testing::log_uniform(rng, truth.s1, 0.15);
    const Dataset data = synthesize(truth, design, noise, 60 + draw);
    FitOptions options;
    options.model = FamilyMember::kTakagi;
    const FitResult r = fit(data, options);
    const double truths[] = {truth.s1 / truth.s3, truth.s2 / truth.s3, truth.ks[0] * truth.s3};
    bool within = true;
    for (int q = 0; q < 3; ++q) {
      const double v = r.invariants[q].values[0], se = r.invariant_stderrs[q].values[0];
      within &= std::isfinite(se) && std::fabs(v - truths[q]) <= 4.0 * se;
    }
    const bool warning = testing::has_warning(r, "narrower than the sampling");
    warned += warning;
    if (!within && !warning) {
      ++silent_misses;
      std::printf("silent miss: truth %s fit %s\n", testing::describe(truth).c_str(),
                  testing::describe(r.params).c_str());
    }
  }
  std::printf("utia grid, 1%% noise, narrow lobes: %d of 20 warned\n", warned);
  EXPECT_EQ(silent_misses, 0);
}

}  // namespace
}  // namespace anisofit

namespace anisofit {
namespace {

// Property: noise-free recovery within 1e-6 on a full 4D grid fine enough for the lobe: the
// half/difference grid, whose theta_h rings crowd towards the specular peak, for 50 random
// surfaces per model (psi free, no initial guess).
TEST(FitRecovery, TakagiHalfDifferenceGrid) {
  Design design;
  design.kind = DesignKind::kHalfDiff;
  design.rings = 24;
  design.theta_step = 10.0;
  design.phi_step = 30.0;
  design.theta_max = 80.0;
  run_recovery(Lobe::kTakagi, design, "takagi/halfdiff");
}

TEST(FitRecovery, OhiraHalfDifferenceGrid) {
  Design design;
  design.kind = DesignKind::kHalfDiff;
  design.rings = 24;
  design.theta_step = 10.0;
  design.phi_step = 30.0;
  design.theta_max = 80.0;
  run_recovery(Lobe::kOhira, design, "ohira/halfdiff");
}

}  // namespace
}  // namespace anisofit
