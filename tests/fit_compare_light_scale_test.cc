// A comparison with one light miscalibrated (CompareOptions::free_light_scale): four fixed
// lights, one of them 5 % brighter, under a weak lobe. The scales estimated once and divided
// out of the data every candidate sees; the candidates' errors with the scales' uncertainty;
// the option refused on samples without fixed lights.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.h"
#include "fit/light_scale.h"
#include "fit/selection.h"
#include "samples/synthetic.h"
#include "tests/light_scale_test_util.h"

namespace anisofit {
namespace {

constexpr double kTrueBc = testing::kLightScaleTrueBc, kTruePsiDeg = testing::kLightScaleTruePsiDeg;
Dataset measured(std::uint64_t seed, double factor) {
  return testing::four_light_samples(seed, factor);
}

CompareOptions options(int folds) {
  CompareOptions o;
  o.folds = folds;
  o.threads = 2;
  o.free_light_scale = true;
  return o;
}

const Candidate& find(const Selection& sel, const std::string& label) {
  for (const Candidate& c : sel.candidates) {
    if (c.label == label) return c;
  }
  throw Error("no candidate " + label);
}

double value(const std::vector<NamedValue>& v, const std::string& name) {
  for (const NamedValue& x : v) {
    if (x.name == name) return x.values[0];
  }
  return std::nan("");
}

// Property: the comparison's scales are within 3 of their errors of 1 / 1.05 (the bright
// light held at 1), and the true model (takagi, psi free) fitted to the divided data has b/c
// and psi within 3 of their errors of the truth, in at least 4 of 5 seeds.
TEST(CompareLightScale, TheScalesAndTheShapeComeBack) {
  int back = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Selection sel = compare_models(measured(seed, 1.05), options(0));
    ASSERT_EQ(sel.light_scales.size(), 4u);
    EXPECT_TRUE(sel.light_scales[0].held);
    for (int g = 1; g < 4; ++g) {
      const LightScale& l = sel.light_scales[g];
      EXPECT_NEAR(l.scale, 1.0 / 1.05, 3.0 * l.error) << "seed " << seed << " light " << g;
    }
    const FitResult& t = find(sel, "takagi (psi free)").fit;
    const double bc = (value(t.invariants, "b/c") - kTrueBc) / value(t.invariant_stderrs, "b/c");
    const double psi = (value(t.values, "psi") - kTruePsiDeg) / value(t.stderrs, "psi");
    // For the record (docs/fitting.md): the same comparison with the lights held.
    CompareOptions held_options = options(0);
    held_options.free_light_scale = false;
    const FitResult h =
        find(compare_models(measured(seed, 1.05), held_options), "takagi (psi free)").fit;
    std::printf(
        "seed %d: scales by %s in %d fits; b/c %.1f SE, psi %.1f SE off (held: %.1f, %.1f); "
        "selected %s\n",
        static_cast<int>(seed), sel.light_scale_label.c_str(), sel.light_scale_rounds, bc, psi,
        (value(h.invariants, "b/c") - kTrueBc) / value(h.invariant_stderrs, "b/c"),
        (value(h.values, "psi") - kTruePsiDeg) / value(h.stderrs, "psi"),
        sel.candidates[sel.selected].label.c_str());
    back += std::fabs(bc) < 3.0 && std::fabs(psi) < 3.0;
  }
  EXPECT_GE(back, 4);
}

// Property: against a comparison of the same divided data without the option (the same noise
// model, so the same weights), every candidate has the same delta BIC (the scales are counted
// in every candidate alike) and 3 more free parameters, a larger b/c error for takagi (the
// scales' uncertainty is in it) and a held-out error (its folds fitted the divided data).
TEST(CompareLightScale, TheErrorsIncludeTheScalesUncertainty) {
  const Dataset data = measured(3, 1.05);
  const Selection freed = compare_models(data, options(2));
  std::vector<double> scale;
  for (const LightScale& l : freed.light_scales) scale.push_back(l.scale);
  CompareOptions held_options = options(2);
  held_options.free_light_scale = false;
  const Selection held =
      compare_models(scaled_by_light(data, light_groups(data), scale), held_options);
  ASSERT_EQ(freed.candidates.size(), held.candidates.size());
  EXPECT_EQ(freed.noise_model, held.noise_model);
  for (std::size_t k = 0; k < freed.candidates.size(); ++k) {
    const Candidate& f = freed.candidates[k];
    const Candidate& h = held.candidates[k];
    ASSERT_EQ(f.label, h.label);
    EXPECT_NEAR(f.delta_bic, h.delta_bic, 1e-6 * (1.0 + std::fabs(h.delta_bic))) << f.label;
    EXPECT_EQ(f.fit.n_free, h.fit.n_free + 3) << f.label;
    EXPECT_TRUE(std::isfinite(f.heldout_rmse)) << f.label;
  }
  for (const char* label : {"takagi", "takagi (psi free)"}) {
    const double with = value(find(freed, label).fit.invariant_stderrs, "b/c");
    const double without = value(find(held, label).fit.invariant_stderrs, "b/c");
    std::printf("%s: b/c error %.4g with the scales' uncertainty, %.4g without\n", label, with,
                without);
    EXPECT_GT(with, without) << label;
  }
}

// Property: the option is refused, saying why, on samples without fixed lights.
TEST(CompareLightScale, RefusedWithoutFixedLights) {
  Design random;
  random.kind = DesignKind::kRandom;
  random.count = 400;
  Noise n;
  n.relative = 0.01;
  try {
    compare_models(synthesize(testing::light_scale_truth(), random, n, 1), options(0));
    FAIL() << "a random design was compared with free_light_scale";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not fall under a few fixed lights"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace anisofit
