// The first-order (KKT) conditions at a fit's solution (fit/polish.h first_order_check) and
// what a fit says of a parameter at a bound of its domain.
//
// The case: Ward's rolled aluminium (rho_d 0.1, rho_s 0.21, alpha_x 0.04, alpha_y 0.09),
// 2000 random samples with 1 % noise, fitted by model T. T's lobe takes Ward's diffuse share,
// so kd ends at its bound 0, and Levenberg-Marquardt's projected steps stop short of the
// optimum of the other parameters while reporting convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "fit/options.h"
#include "fit/polish.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "fit/starts.h"
#include "samples/reference_models.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

Dataset rolled_aluminium(std::uint64_t seed) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 2000;
  Noise n;
  n.relative = 0.01;
  return synthesize_ward(WardParams{0.1, 0.21, 0.04, 0.09, 0.0}, d, n, seed);
}

Dataset brushed_t(double noise, std::uint64_t seed) {
  Noise n;
  n.relative = noise;
  return testing::reference_samples(2000, n, seed);
}

const NamedValue* find(const std::vector<NamedValue>& list, const std::string& name) {
  for (const NamedValue& v : list) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

// Property: Ceres' Levenberg-Marquardt alone, from the fit's own starts, ends with kd at its
// bound and the first-order conditions failing (a step on the free variables would lower
// the cost by more than the tolerance); the Gauss-Newton finish from there holds kd and
// meets them, at a lower cost. Without the check the first solution would pass as converged.
TEST(FirstOrder, FailWhereLevenbergMarquardtStopsShortAtABound) {
  for (std::uint64_t seed : {0u, 4u}) {
    const Dataset data = rolled_aluminium(seed);
    FitOptions o;
    o.threads = 1;
    const ResidualData rd = make_residual_data(data, o.model, o.residual, nullptr, nullptr);
    const Parametrization p(o.model, data.channels, o, 0.0);
    Polish lm;
    lm.cost = std::numeric_limits<double>::infinity();
    for (const Start& s : find_starts(data, rd, p, o)) {
      Polish pol = polish(rd, p, s.y, o);
      if (pol.cost < lm.cost) lm = pol;
    }
    ASSERT_TRUE(lm.converged) << lm.termination;  // what Ceres says
    Accumulation at_lm;
    accumulate_all(rd, p, lm.y.data(), true, false, 1, &at_lm);
    const Optimality before = first_order_check(p, lm.y, at_lm, rd.n_used);
    EXPECT_FALSE(before.ok) << "seed " << seed << ": decrement " << before.decrement;

    Polish gn;
    ASSERT_TRUE(gauss_newton_finish(rd, p, lm.y, o, false, &gn)) << "seed " << seed;
    const Optimality after = first_order_check(p, gn.y, gn.accumulation, rd.n_used);
    EXPECT_TRUE(after.ok) << "seed " << seed << ": decrement " << after.decrement;
    EXPECT_LT(gn.cost, lm.cost);
    const std::vector<int> sides = bound_sides(p, gn.y);
    EXPECT_EQ(sides[p.i_kd[0]], -1) << "kd stays at its lower bound";
  }
}

// Property: the default fit of that data meets the first-order conditions, and a fit started
// elsewhere (at the truth's neighbourhood of T's shape, kd off its bound) ends at the same
// cost: the reported solution is the optimum, not a point where the solver stopped.
TEST(FirstOrder, TheDefaultFitReachesTheOptimumWithABoundActive) {
  const Dataset data = rolled_aluminium(0);
  FitOptions o;
  const FitResult r = fit(data, o);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.first_order_ok) << r.first_order_decrement;
  EXPECT_LE(r.first_order_decrement, kOptimalityTolerance);
  for (const Warning& w : r.warnings) EXPECT_NE(w.code, WarningCode::kNotOptimal);

  FitOptions other;
  other.init = {{"a", {0.03}}, {"b", {0.06}}, {"ks", {2.0}}, {"kd", {0.05}}};
  const FitResult r2 = fit(data, other);
  EXPECT_TRUE(r2.first_order_ok);
  EXPECT_NEAR(r2.cost, r.cost, 1e-9 * r.cost);
}

// Property: kd at its bound is reported as such (at_bound, a bound_active warning) with no
// symmetric standard error (NaN, null in the JSON), the other parameters keep finite errors
// (conditional on kd staying at 0, as the covariance kind says), and their correlation with
// kd is undefined.
TEST(AtBound, NoSymmetricErrorForAParameterAtItsBound) {
  const FitResult r = fit(rolled_aluminium(0), FitOptions{});
  ASSERT_EQ(r.at_bound.size(), 1u);
  EXPECT_EQ(r.at_bound[0].parameter, "kd");
  EXPECT_EQ(r.at_bound[0].side, "lower");
  EXPECT_EQ(r.at_bound[0].bound, 0.0);
  bool warned = false;
  for (const Warning& w : r.warnings) {
    warned = warned || (w.code == WarningCode::kBoundActive && w.text("parameter") == "kd");
  }
  EXPECT_TRUE(warned);
  ASSERT_NE(find(r.stderrs, "kd"), nullptr);
  EXPECT_TRUE(std::isnan(find(r.stderrs, "kd")->values[0]));
  for (const char* name : {"a", "b", "ks"}) {
    const double se = find(r.stderrs, name)->values[0];
    EXPECT_TRUE(std::isfinite(se) && se > 0.0) << name << " " << se;
  }
  for (std::size_t q = 0; q < r.invariant_stderrs.size(); ++q) {
    const double se = r.invariant_stderrs[q].values[0];
    EXPECT_TRUE(std::isfinite(se) && se > 0.0) << r.invariants[q].name;
  }
  EXPECT_NE(r.covariance_kind.find("conditional on kd held at its bound"), std::string::npos)
      << r.covariance_kind;
}

// Property: the check raises no false alarm on well-posed fits: noise-free data (residuals
// at rounding level) and 1 % noise, where no bound is active and nothing is reported at one.
TEST(FirstOrder, NoFalseAlarmOnWellPosedData) {
  for (double noise : {0.0, 0.01}) {
    const FitResult r = fit(brushed_t(noise, 7), FitOptions{});
    EXPECT_TRUE(r.converged) << noise;
    EXPECT_TRUE(r.first_order_ok) << noise << ": decrement " << r.first_order_decrement;
    EXPECT_TRUE(r.at_bound.empty()) << noise;
    for (const NamedValue& e : r.stderrs) EXPECT_TRUE(std::isfinite(e.values[0])) << e.name;
  }
}

}  // namespace
}  // namespace anisofit
