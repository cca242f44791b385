// One light miscalibrated (fit/light_scale.h): four fixed lights, one of them 5 % brighter,
// under a weak lobe. The grouping of samples by light, the light_scale_differs warning that
// names the bright light, and --free light-scale, which brings the shape back within its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/light_scale.h"
#include "fit/solver.h"
#include "samples/synthetic.h"
#include "tests/light_scale_test_util.h"

namespace anisofit {
namespace {

using testing::four_lights;
constexpr double kTrueBc = testing::kLightScaleTrueBc, kTruePsiDeg = testing::kLightScaleTruePsiDeg;
ModelParams truth() { return testing::light_scale_truth(); }
Dataset measured(std::uint64_t seed, double factor, std::size_t count = 400) {
  return testing::four_light_samples(seed, factor, count);
}

const Warning* find(const FitResult& r, WarningCode code) {
  for (const Warning& w : r.warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

double value(const std::vector<NamedValue>& v, const std::string& name) {
  for (const NamedValue& x : v) {
    if (x.name == name) return x.values[0];
  }
  return std::nan("");
}

// How far b/c and psi are from the truth, in their standard errors.
struct Off {
  double bc, psi;
};
Off off(const FitResult& r) {
  return {(value(r.invariants, "b/c") - kTrueBc) / value(r.invariant_stderrs, "b/c"),
          (value(r.values, "psi") - kTruePsiDeg) / value(r.stderrs, "psi")};
}

FitOptions psi_free() {
  FitOptions o;
  o.free_psi = true;
  return o;
}

// Property: the four lights are found as four groups of 100 samples, at their directions;
// the random design (one light a sample) and a light with fewer than kMinLightGroupSamples
// samples give no groups, and say why.
TEST(LightScale, SamplesAreGroupedByTheirLight) {
  const Dataset d = measured(1, 1.0);
  const LightGroups g = light_groups(d);
  ASSERT_EQ(g.size(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(g.samples[k], 100u);
  EXPECT_DOUBLE_EQ(g.theta_deg[0], 30.0);
  EXPECT_DOUBLE_EQ(g.phi_deg[1], 90.0);
  Design random;
  random.kind = DesignKind::kRandom;
  random.count = 400;
  std::string why;
  EXPECT_TRUE(light_groups(synthesize(truth(), random, Noise{}, 1), &why).empty());
  EXPECT_NE(why.find("more than 32 light directions"), std::string::npos) << why;
  EXPECT_TRUE(light_groups(measured(1, 1.0, 60), &why).empty());  // 15 samples a light
  EXPECT_NE(why.find("fewer than the 20"), std::string::npos) << why;
  Design planes;  // 19 lights: theta_i 0 once, 15 to 89.9 at three azimuths
  planes.kind = DesignKind::kPlanes;
  EXPECT_EQ(light_groups(synthesize(truth(), planes, Noise{}, 1), &why).size(), 19) << why;
  EXPECT_NE(why.find("fewer than the 20"), std::string::npos) << why;
}

// Property: the warning fires on the 5 % bright light in at least 9 of 10 seeds, and names
// it as the light held at 1 (the brightest), with the sentence pointing to --free
// light-scale. (How far b/c and psi are off with the lights held is printed.)
TEST(LightScale, TheBrightLightIsFoundAndNamed) {
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const FitResult r = fit(measured(seed, 1.05), psi_free());
    const Off o = off(r);
    const Warning* w = find(r, WarningCode::kLightScaleDiffers);
    std::printf("seed %d: b/c %.1f SE, psi %.1f SE off; %s\n", static_cast<int>(seed), o.bc, o.psi,
                w ? warning_message(*w).c_str() : "no warning");
    if (w == nullptr) continue;
    ++found;
    const std::vector<std::string> lights = w->names("lights");
    ASSERT_EQ(lights.size(), 4u);
    EXPECT_NE(lights[0].find("theta_i 30, phi_i 0 deg: 1 (held: the brightest)"), std::string::npos)
        << lights[0];
    EXPECT_NE(warning_message(*w).find("--free light-scale"), std::string::npos);
  }
  EXPECT_GE(found, 9);
}

// Property: --free light-scale fits the other three lights' scales within 3 of their errors
// of 1 / 1.05 (the bright one held at 1) and brings b/c and psi back within 3 of their
// errors (which now include the scales' uncertainty) in at least 9 of 10 seeds.
TEST(LightScale, FreeingTheScalesRemovesTheBias) {
  FitOptions o = psi_free();
  o.free_light_scale = true;
  int back = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const FitResult r = fit(measured(seed, 1.05), o);
    ASSERT_EQ(r.light_scales.size(), 4u);
    EXPECT_TRUE(r.light_scales[0].held);
    for (int g = 1; g < 4; ++g) {
      const LightScale& l = r.light_scales[g];
      EXPECT_NEAR(l.scale, 1.0 / 1.05, 3.0 * l.error) << "seed " << seed << " light " << g;
      EXPECT_GT(l.error, 0.0);
    }
    const Off off_free = off(r);
    std::printf("seed %d freed: b/c %.1f SE, psi %.1f SE off, %d fits\n", static_cast<int>(seed),
                off_free.bc, off_free.psi, r.light_scale_rounds);
    back += std::fabs(off_free.bc) < 3.0 && std::fabs(off_free.psi) < 3.0;
    EXPECT_EQ(find(r, WarningCode::kLightScaleDiffers), nullptr);
    EXPECT_EQ(r.n_free, fit(measured(seed, 1.05), psi_free()).n_free + 3);
  }
  EXPECT_GE(back, 9);
}

// Property: the scales' uncertainty widens the model's errors: b/c's standard error with the
// scales free is larger than with them held, on the same data (equal lights).
TEST(LightScale, TheErrorsIncludeTheScalesUncertainty) {
  const Dataset d = measured(3, 1.0);
  FitOptions o = psi_free();
  const FitResult held = fit(d, o);
  o.free_light_scale = true;
  const FitResult freed = fit(d, o);
  EXPECT_GT(value(freed.invariant_stderrs, "b/c"), value(held.invariant_stderrs, "b/c"));
  EXPECT_NE(freed.covariance_kind.find("lights' scales"), std::string::npos);
}

// Property: --free light-scale is refused, saying why, on samples without fixed lights.
TEST(LightScale, RefusedWithoutFixedLights) {
  Design random;
  random.kind = DesignKind::kRandom;
  random.count = 400;
  FitOptions o;
  o.free_light_scale = true;
  Noise n;
  n.relative = 0.01;
  try {
    fit(synthesize(truth(), random, n, 1), o);
    FAIL() << "a random design was fitted with --free light-scale";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not fall under a few fixed lights"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace anisofit
