// Outliers and robust losses (fit/robust.h): the heavy-tail test against the robust noise
// level, --loss huber:auto, and the M-estimator's sandwich for the standard errors of a
// robust fit.
//
// The case: model T (a/c 0.05, b/c 0.25, ks 0.5, kd 0.1), 2000 random samples with 1 %
// relative noise, and 2 % of the samples at 10 times their value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/robust.h"
#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

Dataset brushed(double outliers, std::uint64_t seed, bool sigma = false) {
  Noise n;
  n.relative = 0.01;
  n.outlier_fraction = outliers;
  n.record_sigma = sigma;
  return testing::reference_samples(2000, n, seed);
}

bool warns(const FitResult& r, WarningCode code) {
  return std::any_of(r.warnings.begin(), r.warnings.end(),
                     [&](const Warning& w) { return w.code == code; });
}

// The largest relative error of a/c, b/c and ks*c against the truth.
double worst_error(const FitResult& r) {
  const double truth[3] = {0.05, 0.25, 0.5};
  double worst = 0.0;
  for (int q = 0; q < 3; ++q) {
    worst = std::max(worst, std::fabs(r.invariants[q].values[0] / truth[q] - 1.0));
  }
  return worst;
}

// Property: 2 % outliers make the residual tail heavy and the plain fit says so (with the
// noise level and the suggestion), for files with and without sigma and in log residuals;
// the same data without outliers (noise proportional to the signal, so bright samples are
// far noisier than dark ones) raise no alarm over ten seeds.
TEST(HeavyTails, ReportedWithOutliersAndNotOnCleanData) {
  for (bool sigma : {false, true}) {
    for (ResidualSpace space : {ResidualSpace::kLinear, ResidualSpace::kLog}) {
      FitOptions o;
      o.residual = space;
      const FitResult dirty = fit(brushed(0.02, 1, sigma), o);
      EXPECT_TRUE(warns(dirty, WarningCode::kHeavyTails)) << "sigma " << sigma;
      EXPECT_GT(dirty.tail_share, 0.01);
      for (std::uint64_t seed = 0; seed < 10; ++seed) {
        const FitResult clean = fit(brushed(0.0, seed, sigma), o);
        EXPECT_FALSE(warns(clean, WarningCode::kHeavyTails))
            << "sigma " << sigma << " seed " << seed << " share " << clean.tail_share;
        EXPECT_LT(clean.tail_share, kHeavyTailShare);
      }
    }
  }
}

// The outlier-free data with a retro-reflection peak no member has: the BRDF of samples whose
// view is within 10 deg of the light raised by up to 3 times (a Gaussian of 4 deg in that
// angle).
Dataset with_retro_peak(Dataset d) {
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double cos_angle = d.lx[i] * d.vx[i] + d.ly[i] * d.vy[i] + d.lz[i] * d.vz[i];
    const double angle = std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180.0 / M_PI;
    if (angle < 10.0) d.brdf[0][i] *= 1.0 + 2.0 * std::exp(-0.5 * std::pow(angle / 4.0, 2));
  }
  return d;
}

bool warns_region(const FitResult& r, const std::string& region) {
  return std::any_of(r.warnings.begin(), r.warnings.end(), [&](const Warning& w) {
    return w.code == WarningCode::kResidualsConcentrated && w.text("region") == region;
  });
}

// Property: a retro-reflection peak the model does not have leaves the residuals concentrated
// in the retro region, and the fit says which region; the same data without the peak raise
// no such warning over ten seeds.
TEST(ResidualsConcentrated, NameTheRegionTheModelMisses) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 4000;
  d.retro_cone = 0.0;  // keep the samples near the light
  Noise n;
  n.relative = 0.01;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const Dataset clean = synthesize(testing::reference_truth(), d, n, seed);
    const FitResult plain = fit(clean, FitOptions{});
    EXPECT_FALSE(warns(plain, WarningCode::kResidualsConcentrated)) << seed;
    if (seed < 3) {
      const FitResult peaked = fit(with_retro_peak(clean), FitOptions{});
      EXPECT_TRUE(warns_region(peaked, "retro")) << seed;
    }
  }
}

// Property: with 2 % outliers the plain fit is off by more than 10 % in a shape invariant,
// and --loss huber:auto, which takes its scale from the data, recovers every invariant to
// within 1 % with no scale given; its loss names the scale it found.
TEST(HuberAuto, RecoversWhatOutliersPull) {
  const Dataset data = brushed(0.02, 1);
  const FitResult plain = fit(data, FitOptions{});
  EXPECT_GT(worst_error(plain), 0.1);
  FitOptions o;
  o.loss = parse_loss("huber:auto");
  const FitResult robust = fit(data, o);
  EXPECT_LT(worst_error(robust), 0.01);
  EXPECT_EQ(robust.loss.rfind("huber:", 0), 0u) << robust.loss;
  EXPECT_NE(robust.loss.find("(auto"), std::string::npos) << robust.loss;
  EXPECT_FALSE(warns(robust, WarningCode::kHeavyTails));  // the loss handles them
  // cauchy:auto too.
  o.loss = parse_loss("cauchy:auto");
  EXPECT_LT(worst_error(fit(data, o)), 0.01);
}

// Property: the standard errors of a robust fit describe the spread of its estimates: over 40
// seeds of the outlier data, without sigma, the standard deviation of a/c, b/c and ks*c is
// within [0.75, 1.33] of the median reported error, at a fixed scale and at huber:auto's. (The
// robustified J^T J alone, as a plain sandwich's bread, gave errors 1.5-1.6 times too small.)
TEST(RobustSandwich, ErrorsMatchTheSpreadOverSeeds) {
  for (const char* loss : {"huber:0.003", "huber:auto"}) {
    std::vector<double> estimates[3], errors[3];
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      FitOptions o;
      o.loss = parse_loss(loss);
      o.test_alternatives = false;
      const FitResult r = fit(brushed(0.02, seed), o);
      for (int q = 0; q < 3; ++q) {
        estimates[q].push_back(r.invariants[q].values[0]);
        errors[q].push_back(r.invariant_stderrs[q].values[0]);
      }
    }
    for (int q = 0; q < 3; ++q) {
      double mean = 0.0, var = 0.0;
      for (double v : estimates[q]) mean += v / estimates[q].size();
      for (double v : estimates[q]) var += (v - mean) * (v - mean) / (estimates[q].size() - 1);
      std::vector<double> e = errors[q];
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      const double ratio = std::sqrt(var) / e[e.size() / 2];
      std::printf("%s, invariant %d: spread / median error %.3f\n", loss, q, ratio);
      EXPECT_GT(ratio, 0.75) << loss << " invariant " << q;
      EXPECT_LT(ratio, 1.33) << loss << " invariant " << q;
    }
  }
}

}  // namespace
}  // namespace anisofit
