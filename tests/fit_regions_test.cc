// Where the two models part: errors by angular region, above all same-side grazing.
#include <gtest/gtest.h>

#include <cstdio>

#include "fit/problem.h"
#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

using testing::relative_error;

void print_regions(const char* label, const FitResult& r) {
  std::printf("%-28s", label);
  for (Region region : kRegions) {
    const RegionError& e = r.by_region[static_cast<int>(region)];
    std::printf("  %s %.4f (n %zu)", std::string(region_name(region)).c_str(), e.relative_error,
                e.count);
  }
  std::printf("\n");
}

ModelParams brushed_metal() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.05, t.s2 = 0.25, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.0;
  return t;
}

FitResult fit_member(const Dataset& data, FamilyMember m) {
  FitOptions o;
  o.model = m;
  return fit(data, o);
}

// ||a - b|| / ||b|| over the samples of one region (every region when region is null).
double relative_difference(const Dataset& d, const std::vector<double>& a,
                           const std::vector<double>& b, const Region* region) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (region != nullptr && classify_sample(d, i) != *region) continue;
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}

std::vector<double> measured(const Dataset& d) {
  std::vector<double> out(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) out[i] = d.intensity(i, 0);
  return out;
}

// Property (docs/models.md claim 2 on data): on model T brushed-metal data (kd = 0) with
// same-side grazing samples and 1 % noise, the T fit is at the noise level in every region,
// while the fitted O lobe is exactly 0 at every grazing_same_side sample although the data
// is not, so O's relative error there exceeds its relative error elsewhere.
TEST(FitRegions, GrazingSameSideSeparatesTheModels) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  design.grazing = 2000;
  Noise noise;
  noise.relative = 0.01;
  const Dataset data = synthesize(brushed_metal(), design, noise, 21);
  const FitResult t = fit_member(data, FamilyMember::kTakagi);
  const FitResult o = fit_member(data, FamilyMember::kOhira);
  print_regions("T data, takagi fit:", t);
  print_regions("T data, ohira fit:", o);
  for (Region region : kRegions) {
    if (t.by_region[static_cast<int>(region)].count == 0) continue;
    EXPECT_LT(relative_error(t, region), 0.02) << region_name(region);  // noise is 0.01
  }
  ASSERT_GT(o.by_region[static_cast<int>(Region::kGrazingSameSide)].count, 1000u);
  const ModelParams& p = o.params;
  std::size_t grazing = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (classify_sample(data, i) != Region::kGrazingSameSide) continue;
    ++grazing;
    EXPECT_EQ(
        ohira_lobe(data.light(i), data.view(i), p.s1, p.s2, p.s3, std::cos(p.psi), std::sin(p.psi)),
        0.0);
    EXPECT_GT(data.brdf[0][i], 0.0);
  }
  EXPECT_GT(grazing, 1000u);
  const auto o_pred = predict(data, FamilyMember::kOhira, o.params);
  const std::vector<double> meas = measured(data);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (classify_sample(data, i) == Region::kGrazingSameSide) continue;
    num += (o_pred[0][i] - meas[i]) * (o_pred[0][i] - meas[i]);
    den += meas[i] * meas[i];
  }
  const double elsewhere = std::sqrt(num / den);
  std::printf("ohira relative error: grazing_same_side %.3f, elsewhere %.3f\n",
              relative_error(o, Region::kGrazingSameSide), elsewhere);
  EXPECT_GT(relative_error(o, Region::kGrazingSameSide), elsewhere);
  // All O predicts there is its diffuse term: the lobe contributes nothing.
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (classify_sample(data, i) != Region::kGrazingSameSide) continue;
    EXPECT_EQ(o_pred[0][i], o.params.kd[0] * data.lz[i]);
  }
  // Evidence agrees: T is far better by BIC on its own data.
  EXPECT_LT(t.bic, o.bic);
}

// Property: fitted only up to theta = 60 degrees (as many instruments measure), both models
// match the data they saw, but at same-side grazing angles they were not fitted to, T
// extrapolates to the truth while O predicts exactly nothing. Prints how far they part.
TEST(FitRegions, ExtrapolationToGrazingFromThetaSixty) {
  Design low;
  low.kind = DesignKind::kRandom;
  low.count = 20000;
  low.theta_max = 60.0;
  Noise noise;
  noise.relative = 0.01;
  const ModelParams truth = brushed_metal();
  const Dataset data = synthesize(truth, low, noise, 22);
  const FitResult t = fit_member(data, FamilyMember::kTakagi);
  const FitResult o = fit_member(data, FamilyMember::kOhira);
  std::printf("fitted on theta <= 60: rmse takagi %.4g, ohira %.4g\n", t.rmse, o.rmse);

  Design grazing;
  grazing.kind = DesignKind::kRandom;
  grazing.count = 1;
  grazing.theta_max = 10.0;  // one ordinary sample; the grazing ones are what we look at
  grazing.grazing = 3000;
  const Dataset probe = synthesize(truth, grazing, Noise{}, 23);
  const std::vector<double> truth_i = measured(probe);
  const auto t_pred = predict(probe, FamilyMember::kTakagi, t.params);
  const auto o_pred = predict(probe, FamilyMember::kOhira, o.params);
  const Region g = Region::kGrazingSameSide;
  const double t_err = relative_difference(probe, t_pred[0], truth_i, &g);
  const double o_err = relative_difference(probe, o_pred[0], truth_i, &g);
  const double parting = relative_difference(probe, o_pred[0], t_pred[0], &g);
  std::printf(
      "at unseen same-side grazing angles: takagi vs truth %.4f, ohira vs truth %.4f, "
      "ohira vs takagi %.4f (relative)\n",
      t_err, o_err, parting);
  EXPECT_LT(t_err, 0.05);
  EXPECT_GT(o_err, 10.0 * t_err);
  EXPECT_GT(parting, 0.5);
  for (std::size_t i = 0; i < probe.size(); ++i) {  // O's lobe is absent there: diffuse only
    if (classify_sample(probe, i) != g) continue;
    EXPECT_EQ(o_pred[0][i], o.params.kd[0] * probe.lz[i]);
  }
}

// The reverse experiment: O-generated data fitted by T. Prints where T's error
// concentrates; the property checked is that O fits its own data at the noise level in every
// region while T does not manage that everywhere.
TEST(FitRegions, OhiraDataFittedByTakagi) {
  ModelParams truth = ModelParams::defaults(Lobe::kOhira);
  truth.s1 = 0.08, truth.s2 = 0.3, truth.s3 = 1.0, truth.ks[0] = 1.0, truth.kd[0] = 0.1;
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 20000;
  design.grazing = 2000;
  Noise noise;
  noise.relative = 0.01;
  const Dataset data = synthesize(truth, design, noise, 24);
  const FitResult t = fit_member(data, FamilyMember::kTakagi);
  const FitResult o = fit_member(data, FamilyMember::kOhira);
  print_regions("O data, ohira fit:", o);
  print_regions("O data, takagi fit:", t);
  double worst_t = 0.0;
  Region worst_region = Region::kOther;
  for (Region region : kRegions) {
    if (o.by_region[static_cast<int>(region)].count == 0) continue;
    EXPECT_LT(relative_error(o, region), 0.02) << region_name(region);
    if (relative_error(t, region) > worst_t)
      worst_t = relative_error(t, region), worst_region = region;
  }
  std::printf("takagi's error on O data concentrates in %s (relative error %.3f)\n",
              std::string(region_name(worst_region)).c_str(), worst_t);
  EXPECT_GT(worst_t, 0.02);
  EXPECT_LT(o.bic, t.bic);
}

}  // namespace
}  // namespace anisofit
