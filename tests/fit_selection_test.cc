// Model selection picks the simplest model the evidence supports.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "fit/selection.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

Design selection_design() {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 2000;
  d.grazing = 100;
  return d;
}

// Rate at which `expected` is selected over `seeds` noisy datasets of `truth`.
double selection_rate(const ModelParams& truth, const std::string& expected, int seeds,
                      std::uint64_t seed0, bool lobe) {
  Noise noise;
  noise.relative = 0.02;
  noise.floor = 0.002;
  std::map<std::string, int> chosen;
  for (int s = 0; s < seeds; ++s) {
    ModelParams t = truth;
    if (!lobe) t.ks = {0.0, 0.0, 0.0};
    const Dataset data = synthesize(t, selection_design(), noise, seed0 + s);
    CompareOptions o;
    o.folds = 0;  // selection is by BIC; held-out errors are tested below
    ++chosen[compare_models(data, o).selected_model];
  }
  std::printf("truth %-10s selected:", expected.c_str());
  for (const auto& [name, count] : chosen) std::printf(" %s %d/%d", name.c_str(), count, seeds);
  std::printf("\n");
  return chosen[expected] / double(seeds);
}

// Property: noisy data from an isotropic surface selects takagi-iso, not the anisotropic
// takagi (which fits at least as well, with more parameters), in at least 95 of 100 seeds.
TEST(FitSelection, IsotropicDataSelectsTakagiIso) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = t.s2 = 0.2, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.3;
  EXPECT_GE(selection_rate(t, "takagi-iso", 100, 100, true), 0.95);
}

// Property: anisotropic T data selects takagi.
TEST(FitSelection, AnisotropicTakagiDataSelectsTakagi) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.08, t.s2 = 0.3, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  EXPECT_GE(selection_rate(t, "takagi", 20, 300, true), 0.95);
}

// Property: O data selects ohira.
TEST(FitSelection, OhiraDataSelectsOhira) {
  ModelParams t = ModelParams::defaults(Lobe::kOhira);
  t.s1 = 0.1, t.s2 = 0.35, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  EXPECT_GE(selection_rate(t, "ohira", 20, 400, true), 0.95);
}

// Property: diffuse-only data selects lambert.
TEST(FitSelection, DiffuseDataSelectsLambert) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.kd[0] = 0.5;
  EXPECT_GE(selection_rate(t, "lambert", 20, 500, false), 0.95);
}

// Property: with folds, every candidate gets a held-out error; on anisotropic data the
// selected takagi has a lower held-out error than takagi-iso, and the reason quotes the
// numbers (a Delta BIC and held-out RMSEs).
TEST(FitSelection, HeldOutErrorsAndReason) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.08, t.s2 = 0.3, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Noise noise;
  noise.relative = 0.02;
  const Dataset data = synthesize(t, selection_design(), noise, 7);
  CompareOptions o;
  o.folds = 5;
  const Selection sel = compare_models(data, o);
  std::printf("reason: %s\n", sel.reason.c_str());
  EXPECT_EQ(sel.selected_model, "takagi");
  const Candidate* iso = nullptr;
  for (const Candidate& c : sel.candidates) {
    EXPECT_TRUE(std::isfinite(c.heldout_rmse)) << c.label;
    if (c.label == "takagi-iso") iso = &c;
  }
  ASSERT_NE(iso, nullptr);
  EXPECT_LT(sel.candidates[sel.selected].heldout_rmse, iso->heldout_rmse);
  EXPECT_NE(sel.reason.find("BIC"), std::string::npos);
  EXPECT_NE(sel.reason.find("held-out RMSE"), std::string::npos);
  EXPECT_NE(sel.reason.find("anisotropy supported"), std::string::npos);
}

}  // namespace
}  // namespace anisofit
