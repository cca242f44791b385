// An offset the instrument did not subtract (a dark level, stray light): every intensity
// raised by a constant. The fit holds ka at 0 by default; the score test of the held ka finds
// the offset and warns ka_held_misfits, naming --free ka, and --free ka takes it out of kd.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fit/held_tests.h"
#include "fit/solver.h"
#include "fit_test_util.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

// Model T as fit_saturation_test has it, with an offset of 0.01 (2 % of the lobe's peak
// 0.1 + 2 * 0.8 * 1 at normal incidence, ten times the noise of the dimmest samples).
ModelParams truth(double offset) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.1, t.s2 = 0.4, t.s3 = 1.0, t.ks[0] = 0.8, t.kd[0] = 0.1, t.ka[0] = offset;
  return t;
}

Dataset data(double offset, std::uint64_t seed) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 2000;
  Noise n;
  n.relative = 0.02;
  return synthesize(truth(offset), d, n, seed);
}

double value(const FitResult& r, const std::string& name) {
  for (const NamedValue& v : r.values) {
    if (v.name == name) return v.values[0];
  }
  return NAN;
}
double error(const FitResult& r, const std::string& name) {
  for (const NamedValue& v : r.stderrs) {
    if (v.name == name) return v.values[0];
  }
  return NAN;
}

// Property: held at 0, the offset biases kd by many of its errors on every seed, and the fit
// says so (ka_held_misfits, naming --free ka, with the ka a free fit finds); with --free ka, kd
// and ka are back within 4 of their errors of the truth (the stability map's "within its
// errors": seed 5's ka is 3.2 of its errors off, as one in a few hundred must be).
TEST(Offset, IsFoundNamedAndTakenOutByFreeKa) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Dataset d = data(0.01, seed);
    FitOptions o;
    const FitResult held = fit(d, o);
    const double bias = (value(held, "kd") - 0.1) / error(held, "kd");
    std::printf("seed %llu: held kd %.4f +- %.4f (%.0f errors off)",
                static_cast<unsigned long long>(seed), value(held, "kd"), error(held, "kd"), bias);
    EXPECT_GT(bias, 10.0) << "the offset no longer biases the held fit: the test proves nothing";
    ASSERT_TRUE(testing::has_warning(held, WarningCode::kKaHeldMisfits))
        << testing::warning_list(held);
    EXPECT_TRUE(testing::has_warning(held, "--free ka"));
    for (const Warning& w : held.warnings) {
      if (w.code != WarningCode::kKaHeldMisfits) continue;
      EXPECT_NEAR(w.number("ka"), 0.01, 4.0 * w.number("ka_error"));
      EXPECT_LT(w.number("p_value"), kHeldTestAlpha);
      EXPECT_EQ(w.text("moved"), "kd");
    }
    o.free_ka = true;
    const FitResult freed = fit(d, o);
    std::printf("; --free ka: kd %.4f +- %.4f, ka %.5f +- %.5f\n", value(freed, "kd"),
                error(freed, "kd"), value(freed, "ka"), error(freed, "ka"));
    EXPECT_NEAR(value(freed, "kd"), 0.1, 4.0 * error(freed, "kd"));
    EXPECT_NEAR(value(freed, "ka"), 0.01, 4.0 * error(freed, "ka"));
    EXPECT_FALSE(testing::has_warning(freed, WarningCode::kKaHeldMisfits));
  }
}

}  // namespace
}  // namespace anisofit
