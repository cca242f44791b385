// Calibration of the reported standard errors: do the 95 % intervals cover the truth 95 %
// of the time?
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

constexpr int kSeeds = 200;
constexpr int kSmallSeeds = 400;  // at 200 samples a fit takes about a millisecond

ModelParams calibration_truth() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.1, t.s2 = 0.3, t.s3 = 1.0, t.psi = 20.0 * kDegToRad, t.ks[0] = 1.0, t.kd[0] = 0.3;
  return t;
}

// Fraction of seeds whose 95 % interval (value +- 1.96 stderr) holds the truth, by name.
std::map<std::string, double> coverage(bool record_sigma, std::size_t count = 3000,
                                       int seeds = kSeeds) {
  const ModelParams truth = calibration_truth();
  const std::map<std::string, double> true_values = {
      {"a", truth.s1}, {"b", truth.s2}, {"ks", truth.ks[0]}, {"kd", truth.kd[0]}, {"psi", 20.0}};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = count;
  design.grazing = count / 30;
  Noise noise;
  noise.relative = 0.01;
  noise.record_sigma = record_sigma;
  std::map<std::string, int> hits;
  for (int seed = 0; seed < seeds; ++seed) {
    const Dataset data = synthesize(truth, design, noise, 500 + seed);
    FitOptions o;
    o.model = FamilyMember::kTakagi;
    o.free_psi = true;
    const FitResult r = fit(data, o);
    for (const NamedValue& err : r.stderrs) {
      const std::string& name = err.name;
      double value = 0.0;
      for (const NamedValue& v : r.values) {
        if (v.name == name) value = v.values[0];
      }
      const double se = err.values[0];
      if (std::fabs(value - true_values.at(name)) <= 1.96 * se) ++hits[name];
    }
  }
  std::map<std::string, double> out;
  for (const auto& [name, v] : true_values) out[name] = hits[name] / double(seeds);
  return out;
}

// Property: with 1 % relative noise and sigma written in the file, the 95 % intervals from
// the reported standard errors cover the truth between 90 % and 98 % of 200 seeds, for
// every parameter (the binomial spread of a 95 % rate over 200 trials is 1.5 %).
TEST(FitCalibration, IntervalsCoverWithSigma) {
  const auto cov = coverage(true);
  for (const auto& [name, c] : cov) {
    std::printf("with sigma:    %-3s 95%% interval coverage %.1f %%\n", name.c_str(), 100 * c);
    EXPECT_GE(c, 0.90) << name;
    EXPECT_LE(c, 0.98) << name;
  }
}

// Property: without sigma the noise is unequal across samples (relative noise); the
// heteroscedasticity-robust sandwich errors still cover the truth about 95 % of the time.
// The band is a little wider than with sigma: the sandwich is an asymptotic estimate.
TEST(FitCalibration, SandwichIntervalsCoverWithoutSigma) {
  const auto cov = coverage(false);
  for (const auto& [name, c] : cov) {
    std::printf("without sigma: %-3s 95%% interval coverage %.1f %% (sandwich)\n", name.c_str(),
                100 * c);
    EXPECT_GE(c, 0.88) << name;
    EXPECT_LE(c, 0.99) << name;
  }
}

// Property: a small sample (200 samples, 6 of them grazing) keeps the intervals from being too
// narrow: with sigma, and without it by the HC4 sandwich (each squared residual divided by
// (1 - h)^min(4, h/mean h), h its leverage: the samples near the peak, which carry the lobe,
// have high leverage, and a least-squares fit pulls them in), the 95 % intervals cover the
// truth in 93 % to 99 % of 400 seeds (binomial spread 1.1 %). HC1 covered 72-91 % here,
// HC3 89-96 %; HC4 errs on the wide side (96-98.5 %).
TEST(FitCalibration, SmallSampleIntervalsCover) {
  for (bool sigma : {true, false}) {
    const auto cov = coverage(sigma, 200, kSmallSeeds);
    for (const auto& [name, c] : cov) {
      std::printf("200 samples, %s: %-3s 95%% interval coverage %.1f %%\n",
                  sigma ? "with sigma   " : "without sigma", name.c_str(), 100 * c);
      EXPECT_GE(c, 0.93) << name << (sigma ? " with sigma" : " without sigma");
      EXPECT_LE(c, 0.99) << name << (sigma ? " with sigma" : " without sigma");
    }
  }
}

}  // namespace
}  // namespace anisofit
