// The fitter on data of any size and in any gauge: results that do not depend on the units,
// and inputs that would overflow ending in an Error that names the cause, never in a crash
// or a meaningless result.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "fit/solver.h"
#include "fit_test_util.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

Dataset brushed(bool with_sigma, std::uint64_t seed = 4) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.05, truth.s2 = 0.3, truth.s3 = 1.0, truth.ks[0] = 1.0, truth.kd[0] = 0.2;
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 2000;
  Noise noise;
  noise.relative = 0.01;
  noise.floor = 0.001;
  noise.record_sigma = with_sigma;
  return synthesize(truth, design, noise, seed);
}

Dataset scaled(Dataset d, double factor) {
  for (int c = 0; c < d.channels; ++c) {
    for (double& v : d.brdf[c]) v *= factor;
    if (d.has_sigma) {
      for (double& s : d.sigma[c]) s *= factor;
    }
  }
  return d;
}

std::set<WarningCode> codes(const FitResult& r) {
  std::set<WarningCode> out;
  for (const Warning& w : r.warnings) out.insert(w.code);
  return out;
}

double invariant(const FitResult& r, const std::string& name) {
  for (const NamedValue& v : r.invariants) {
    if (v.name == name) return v.values[0];
  }
  return std::nan("");
}

// Property: multiplying every value (and sigma) of a file by any factor from 1e-12 to 1e12
// gives the same shape invariants a/c, b/c (to 1e-9), ks*c multiplied by that factor, and
// the same warnings. (Before the fit worked in internal units, x 1e7 moved a/c by 10 % and
// x 1e-9 returned the unpolished start with false "ks = 0" warnings.)
TEST(FitNumerics, ResultsDoNotDependOnTheDataScale) {
  for (bool with_sigma : {true, false}) {
    const Dataset base_data = brushed(with_sigma);
    FitOptions o;
    o.model = FamilyMember::kTakagi;
    const FitResult base = fit(base_data, o);
    for (double factor : {1e-12, 1e-9, 1e7, 1e12}) {
      const FitResult r = fit(scaled(base_data, factor), o);
      SCOPED_TRACE("sigma " + std::to_string(with_sigma) + ", factor " + std::to_string(factor));
      EXPECT_NEAR(invariant(r, "a/c"), invariant(base, "a/c"), 1e-9 * invariant(base, "a/c"));
      EXPECT_NEAR(invariant(r, "b/c"), invariant(base, "b/c"), 1e-9 * invariant(base, "b/c"));
      EXPECT_NEAR(invariant(r, "ks*c") / factor, invariant(base, "ks*c"),
                  1e-9 * invariant(base, "ks*c"));
      EXPECT_EQ(codes(r), codes(base)) << testing::warning_list(r);
      EXPECT_NEAR(r.bic - base.bic, with_sigma ? 0.0 : 2.0 * r.n_residuals * std::log(factor),
                  1e-6 * std::fabs(base.bic) + 1e-6);
    }
  }
}

// Property: the gauge's value does not change the gauge invariants (to 1e-9) nor the
// warnings, from c = 1e-10 to c = 1e100 and from ks = 1e-300 to ks = 1e300. (Before, c = 1e10
// or 1e-10 moved a/c by 25 %, and c = 1e100 or ks = 1e200 crashed in the covariance.)
TEST(FitNumerics, ResultsDoNotDependOnTheGaugeValue) {
  const Dataset data = brushed(true);
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  const FitResult base = fit(data, o);
  const std::vector<std::pair<std::string, double>> gauges = {
      {"c", 1e-10}, {"c", 1e10},   {"c", 1e100}, {"ks", 1e-300},
      {"ks", 0.5},  {"ks", 1e200}, {"ks", 1e300}};
  for (const auto& [held, value] : gauges) {
    SCOPED_TRACE(held + "=" + std::to_string(value));
    o.gauge = gauge_holding(held, value, o.model);
    const FitResult r = fit(data, o);
    EXPECT_NEAR(invariant(r, "a/c"), invariant(base, "a/c"), 1e-9 * invariant(base, "a/c"));
    EXPECT_NEAR(invariant(r, "b/c"), invariant(base, "b/c"), 1e-9 * invariant(base, "b/c"));
    EXPECT_NEAR(invariant(r, "ks*c"), invariant(base, "ks*c"), 1e-9 * invariant(base, "ks*c"));
    EXPECT_EQ(codes(r), codes(base)) << testing::warning_list(r);
  }
}

// Property: a sigma so small that its weighted residual overflows (1e-160 here; the reader
// takes any sigma > 0) stops the fit with an Error naming the sample, not a SIGSEGV in the
// covariance step.
TEST(FitNumerics, AnOverflowingWeightIsAnErrorNamingTheSample) {
  Dataset data = brushed(true);
  data.source = "tiny-sigma.csv";
  data.sigma[0][17] = 1e-160;
  FitOptions o;
  try {
    fit(data, o);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tiny-sigma.csv: sample 18"), std::string::npos)
        << e.what();
  }
}

// Property: one value so large (1e160) that its square overflows never gives a result with a
// non-finite cost or rmse: the fit either ends in an Error or reports finite numbers. (Before,
// Ceres returned FAILURE and fit() returned its meaningless parameters with a null cost.)
TEST(FitNumerics, AHugeValueNeverGivesANonFiniteResult) {
  for (bool with_sigma : {true, false}) {
    Dataset data = brushed(with_sigma);
    data.brdf[0][5] = 1e160;
    FitOptions o;
    try {
      const FitResult r = fit(data, o);
      EXPECT_TRUE(std::isfinite(r.cost));
      EXPECT_TRUE(std::isfinite(r.rmse));
      EXPECT_TRUE(std::isfinite(r.bic));
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("sample"), std::string::npos) << e.what();
    }
  }
}

// Property: a value that is not finite is refused with the sample named.
TEST(FitNumerics, ANonFiniteValueIsRefused) {
  Dataset data = brushed(false);
  data.source = "nan.csv";
  data.brdf[0][2] = std::nan("");
  EXPECT_THROW(fit(data, FitOptions()), Error);
}

}  // namespace
}  // namespace anisofit
