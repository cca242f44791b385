// The full-data finish of a large fit (fit/polish.h): Gauss-Newton steps from the subsample's
// solution reach the minimum Levenberg-Marquardt reaches, their last pass gives the normal
// matrix at the solution, a stalled finish falls back to Levenberg-Marquardt, and a fit gives
// the same numbers whatever the thread count. Also the refits the alternatives' tests make,
// which read only the parameters, cost, rmse and BIC.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fit/options.h"
#include "fit/polish.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

Dataset brushed(std::size_t count, double noise, std::uint64_t seed, int channels = 1) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.channels = channels;
  truth.s1 = 0.08, truth.s2 = 0.3, truth.s3 = 1.0;
  truth.ks = {1.0, 0.8, 0.6};
  truth.kd = {0.2, 0.25, 0.3};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = count;
  design.grazing = count / 20;
  Noise n;
  n.relative = noise;
  return synthesize(truth, design, n, seed);
}

// A finish problem on brushed data (takagi, psi held at 0): the data, the options the
// finish is given (`threads` for them; 0 is every hardware thread), the residuals of every
// sample and the parametrisation.
struct BrushedProblem {
  BrushedProblem(std::size_t count, double noise, std::uint64_t seed, int threads = 0)
      : data(brushed(count, noise, seed)),
        options(options_with_threads(threads)),
        rd(make_residual_data(data, options.model, options.residual, nullptr, nullptr, 1.0,
                              std::max(threads, 1))),
        p(options.model, data.channels, options, 0.0) {}

  static FitOptions options_with_threads(int threads) {
    FitOptions o;
    o.threads = threads;
    return o;
  }

  // The solver variables of the model with semi-axes (a, b, 1) and every channel's ks, kd.
  std::vector<double> start(double a, double b, double ks, double kd) const {
    ModelParams mp = ModelParams::defaults(Lobe::kTakagi);
    mp.channels = p.channels;
    mp.s1 = a, mp.s2 = b, mp.s3 = 1.0;
    mp.ks = {ks, ks, ks}, mp.kd = {kd, kd, kd};
    const std::vector<double> x = mp.full_vector();
    return p.from_full(x.data());
  }

  Dataset data;
  FitOptions options;
  ResidualData rd;
  Parametrization p;
};

// Property: from a start a few percent off, the Gauss-Newton finish ends where
// Levenberg-Marquardt (tolerances 1e-15) ends, to a small fraction of a standard error, in
// a few steps, and its J^T J, J^T r, r^T r are those of a fresh pass at its solution.
TEST(GaussNewtonFinish, ReachesTheMinimumOfLevenbergMarquardt) {
  const BrushedProblem b(60000, 0.01, 3, 2);
  const std::vector<double> y0 = b.start(0.083, 0.29, 1.03, 0.19);

  Polish gn;
  ASSERT_TRUE(gauss_newton_finish(b.rd, b.p, y0, b.options, true, &gn));
  const Polish lm = polish(b.rd, b.p, y0, b.options);
  ASSERT_TRUE(lm.converged) << lm.termination;
  EXPECT_TRUE(gn.converged);
  EXPECT_LE(gn.iterations, 6);
  ASSERT_TRUE(gn.has_accumulation);

  Accumulation at;
  accumulate_all(b.rd, b.p, gn.y.data(), true, true, 1, &at);
  const double dof = static_cast<double>(b.rd.n_used - b.p.n());
  const Eigen::MatrixXd cov = at.jtj.inverse() * (at.rtr / dof);
  for (int j = 0; j < b.p.n(); ++j) {
    const double se = std::sqrt(cov(j, j));
    EXPECT_LE(std::fabs(gn.y[j] - lm.y[j]), 1e-3 * se) << b.p.names[j];
  }
  EXPECT_NEAR(gn.cost, lm.cost, 1e-9 * lm.cost);
  // The finish's accumulation is a pass at its own solution, meat included.
  EXPECT_NEAR(gn.accumulation.rtr, at.rtr, 1e-12 * at.rtr);
  EXPECT_LE((gn.accumulation.jtj - at.jtj).norm(), 1e-12 * at.jtj.norm());
  EXPECT_LE((gn.accumulation.meat - at.meat).norm(), 1e-12 * at.meat.norm());
}

// Property: on exact data the finish converges to the truth within rounding (its step test
// then cannot use the standard errors, which are 0).
TEST(GaussNewtonFinish, ConvergesOnExactData) {
  const BrushedProblem b(40000, 0.0, 4);
  Polish gn;
  ASSERT_TRUE(
      gauss_newton_finish(b.rd, b.p, b.start(0.081, 0.302, 0.99, 0.2), b.options, true, &gn));
  const std::vector<double> truth = b.start(0.08, 0.3, 1.0, 0.2);
  for (int j = 0; j < b.p.n(); ++j) EXPECT_NEAR(gn.y[j], truth[j], 1e-10) << b.p.names[j];
}

// Property: where Gauss-Newton cannot make progress (a start so far off that the
// linearisation points away: b/c 30 times too small), it says so instead of returning a
// point, and fit() on such data still converges (its finish falls back to
// Levenberg-Marquardt, or the subsample polish has already brought it close).
TEST(GaussNewtonFinish, StallsHonestlyAndTheFitStillConverges) {
  const BrushedProblem b(40000, 0.01, 5);
  Polish gn;
  const std::vector<double> far = b.start(0.0101, 0.0102, 50.0, 0.0);
  const bool finished = gauss_newton_finish(b.rd, b.p, far, b.options, true, &gn);
  std::printf("[ summary  ] finish from far: %s\n", finished ? "converged" : "stalled");
  if (finished) {
    // It may also succeed; then it must be the minimum.
    const Polish lm = polish(b.rd, b.p, far, b.options);
    EXPECT_NEAR(gn.cost, lm.cost, 1e-6 * lm.cost);
  }
  const FitResult r = fit(b.data, b.options);
  EXPECT_TRUE(r.converged) << r.termination;
  EXPECT_NEAR(r.params.s2 / r.params.s3, 0.3, 0.01);
}

// Property: a fit splits its passes into parts of fixed size and adds them in order, so one
// thread and two give the same numbers, bit for bit (RGB data, large enough for the
// subsample polish and the Gauss-Newton finish, with the alternatives' refits).
TEST(FitThreads, SameNumbersWhateverTheThreadCount) {
  const Dataset data = brushed(50000, 0.02, 6, 3);
  FitOptions one, two;
  one.threads = 1, two.threads = 2;
  const FitResult r1 = fit(data, one), r2 = fit(data, two);
  ASSERT_EQ(r1.values.size(), r2.values.size());
  for (std::size_t i = 0; i < r1.values.size(); ++i) {
    EXPECT_EQ(r1.values[i].values, r2.values[i].values) << r1.values[i].name;
  }
  for (std::size_t i = 0; i < r1.stderrs.size(); ++i) {
    EXPECT_EQ(r1.stderrs[i].values, r2.stderrs[i].values) << r1.stderrs[i].name;
  }
  EXPECT_EQ(r1.cost, r2.cost);
  EXPECT_EQ(r1.rmse, r2.rmse);
  EXPECT_EQ(r1.bic, r2.bic);
  EXPECT_EQ(r1.warnings.size(), r2.warnings.size());
}

// Property: a refit that computes only the essentials gives the same parameters, cost, BIC
// and (from its cost) the same rmse as the full fit, and no standard errors that could be
// mistaken for a sandwich.
TEST(FitEssentials, SameParametersCostAndCriteria) {
  const Dataset data = brushed(50000, 0.01, 7);
  FitOptions full, essentials;
  full.test_alternatives = essentials.test_alternatives = false;
  essentials.essentials_only = true;
  const FitResult f = fit(data, full), e = fit(data, essentials);
  EXPECT_EQ(f.params.s1, e.params.s1);
  EXPECT_EQ(f.params.s2, e.params.s2);
  EXPECT_EQ(f.params.ks[0], e.params.ks[0]);
  EXPECT_NEAR(e.cost, f.cost, 1e-12 * f.cost);
  EXPECT_NEAR(e.bic, f.bic, 1e-9 * std::fabs(f.bic));
  EXPECT_NEAR(e.rmse, f.rmse, 1e-9 * f.rmse);
  EXPECT_NE(e.covariance_kind.find("not computed"), std::string::npos);
}

}  // namespace
}  // namespace anisofit
