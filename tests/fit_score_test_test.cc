// The score test of held parameters (fit/score_test.h): its chi-square tail against known
// quantiles, its size under heteroscedastic noise (the property that lets a warning built on it
// promise a false-alarm rate), and its step against the full least-squares fit where the model
// is linear (one Gauss-Newton step is then the solution).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "fit/score_test.h"

namespace anisofit {
namespace {

// chi-square 95 % and 99.9 % quantiles for 1 to 4 degrees of freedom (tables).
TEST(ScoreTest, ChiSquareSurvivalMatchesTheTables) {
  const double q95[] = {3.841459, 5.991465, 7.814728, 9.487729};
  const double q999[] = {10.827566, 13.815511, 16.266236, 18.466827};
  for (int n = 1; n <= 4; ++n) {
    EXPECT_NEAR(chi_square_survival(q95[n - 1], n), 0.05, 1e-6) << n;
    EXPECT_NEAR(chi_square_survival(q999[n - 1], n), 0.001, 1e-7) << n;
  }
  EXPECT_EQ(chi_square_survival(0.0, 3), 1.0);
  EXPECT_EQ(chi_square_survival(INFINITY, 3), 0.0);
}

struct Sums {
  Eigen::MatrixXd jtj, meat;
  Eigen::VectorXd jtr;
};

// Residuals r = X b_hat - y of the least-squares fit of y on the first `fitted` columns of X
// (the rest held at 0), and the sums over rows z = X_k (every column).
Sums held_fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, int fitted) {
  const Eigen::MatrixXd xf = x.leftCols(fitted);
  const Eigen::VectorXd b = xf.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd r = xf * b - y;
  Sums s;
  s.jtj = x.transpose() * x;
  s.jtr = x.transpose() * r;
  s.meat = x.transpose() * r.cwiseAbs2().asDiagonal() * x;
  return s;
}

// y = 1 + x + e with the noise's deviation growing 20-fold across x (relative noise, as
// measured reflectance has): testing a held x^2 (and x^3) at the 5 % level rejects about 5 %
// of 4000 draws. An equal-noise F or likelihood-ratio test is not valid here; a score test
// whose variance ignored the noise's shape rejects far more often (checked below).
TEST(ScoreTest, RejectsAtItsLevelUnderUnequalNoise) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int n = 200, draws = 4000;
  for (int tested : {1, 2}) {
    int rejected = 0, rejected_naive = 0;
    for (int d = 0; d < draws; ++d) {
      Eigen::MatrixXd x(n, 2 + tested);
      Eigen::VectorXd y(n);
      for (int i = 0; i < n; ++i) {
        const double t = uni(rng);
        x(i, 0) = 1.0, x(i, 1) = t, x(i, 2) = t * t;
        if (tested == 2) x(i, 3) = t * t * t;
        y(i) = 1.0 + t + 0.01 * (0.05 + t * t * 20.0) * gauss(rng);
      }
      const Sums s = held_fit(x, y, 2);
      std::vector<int> held;
      for (int j = 0; j < tested; ++j) held.push_back(2 + j);
      const ScoreTest st = score_test(s.jtj, s.jtr, s.meat, {0, 1}, held, n);
      EXPECT_EQ(st.df, tested);
      if (st.p_value < 0.05) ++rejected;
      // The same score with the equal-noise variance sigma^2 S (S the projected information).
      const Eigen::VectorXd r = x.leftCols(2) * x.leftCols(2).colPivHouseholderQr().solve(y) - y;
      const double s2 = r.squaredNorm() / (n - 2);
      const Eigen::VectorXd step = st.step;
      const Eigen::MatrixXd xt = x.rightCols(tested), xf = x.leftCols(2);
      const Eigen::MatrixXd resid = xt - xf * xf.colPivHouseholderQr().solve(xt);
      const double naive = step.dot((resid.transpose() * resid) * step) / s2;
      if (naive > (tested == 1 ? 3.841459 : 5.991465)) ++rejected_naive;
    }
    const double rate = static_cast<double>(rejected) / draws;
    std::printf("tested %d: score test rejects %.3f, equal-noise test %.3f\n", tested, rate,
                static_cast<double>(rejected_naive) / draws);
    EXPECT_GT(rate, 0.035);
    EXPECT_LT(rate, 0.07);
    EXPECT_GT(static_cast<double>(rejected_naive) / draws, 0.09);
  }
}

// Where the residual is linear in every parameter, the step from the held value is the
// least-squares estimate of the held parameter, and its standard error the HC1 sandwich's.
TEST(ScoreTest, StepIsTheLeastSquaresEstimateWhenTheModelIsLinear) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  const int n = 500;
  Eigen::MatrixXd x(n, 3);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double t = -1.0 + 2.0 * i / (n - 1);
    x(i, 0) = 1.0, x(i, 1) = t, x(i, 2) = std::cos(3 * t);
    y(i) = 0.5 - t + 0.015 * x(i, 2) + 0.05 * gauss(rng);
  }
  const Sums s = held_fit(x, y, 2);
  const ScoreTest st = score_test(s.jtj, s.jtr, s.meat, {0, 1}, {2}, n);
  const Eigen::VectorXd full = x.colPivHouseholderQr().solve(y);
  // The residual is r = X b - y, so the step moves the held parameter from 0 to its estimate.
  EXPECT_NEAR(st.step(0), full(2), 1e-9);
  const Eigen::VectorXd r = x * full - y;
  const Eigen::MatrixXd bread = (x.transpose() * x).inverse();
  const Eigen::MatrixXd hc1 = bread * (x.transpose() * r.cwiseAbs2().asDiagonal() * x) * bread *
                              (static_cast<double>(n) / (n - 3));
  // The score test's variance is taken at the held fit's residuals, the Wald one at the full
  // fit's: they agree where the held parameter's effect is of the order of its error (here
  // about 5 errors); a larger effect inflates the score test's (a conservative error).
  EXPECT_NEAR(st.step_se(0), std::sqrt(hc1(2, 2)), 0.1 * std::sqrt(hc1(2, 2)));
  EXPECT_LT(st.p_value, 1e-3);
}

// Nothing to test, no variance, or no residual left over: no evidence against the held value.
TEST(ScoreTest, EmptyOrSingularTestsAreNotSignificant) {
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Identity(3, 3), meat = Eigen::MatrixXd::Zero(3, 3);
  Eigen::VectorXd jtr = Eigen::VectorXd::Ones(3);
  EXPECT_EQ(score_test(jtj, jtr, meat, {0, 1}, {}, 100).p_value, 1.0);
  EXPECT_EQ(score_test(jtj, jtr, meat, {0, 1}, {2}, 100).p_value, 1.0);  // no variance
  EXPECT_EQ(score_test(jtj, jtr, Eigen::MatrixXd::Identity(3, 3), {0, 1}, {2}, 3).p_value, 1.0);
}

}  // namespace
}  // namespace anisofit
