// The score (Lagrange multiplier) test of parameters held at a value: does freeing them lower
// the cost by more than noise would? Computed at the held fit alone, from the sums of one pass
// over the residuals with the held parameters' derivatives appended to the fitted ones'; no
// refit. Its variance is the sandwich's (heteroscedasticity-consistent), so the statistic is
// chi-square with as many degrees of freedom as parameters tested whatever the noise's shape,
// where a likelihood-ratio or BIC comparison of unweighted fits assumes equal noise everywhere.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace anisofit {

struct ScoreTest {
  double statistic = 0.0;  // chi-square with `df` degrees of freedom under the held value
  int df = 0;
  double p_value = 1.0;
  // The one Gauss-Newton step of the tested parameters from the held value (the others
  // re-fitted to first order) and its sandwich standard errors.
  Eigen::VectorXd step, step_se;
};

// Sums over the residuals r_k with rows z_k = dr_k/dv of every variable v (fitted and tested):
// jtj = sum z z^T, jtr = sum z r, meat = sum r^2 z z^T. `tested` are the indices of the held
// parameters, `fitted` those of the fitted variables free at the solution (a fitted variable
// at a bound is left out: it is held there). The meat is scaled by n / (n - k) for the k
// variables (HC1). An empty test, or one whose projected information is singular, has
// statistic 0 and p-value 1.
ScoreTest score_test(const Eigen::MatrixXd& jtj, const Eigen::VectorXd& jtr,
                     const Eigen::MatrixXd& meat, const std::vector<int>& fitted,
                     const std::vector<int>& tested, std::size_t n_residuals);

// P(X > x) for X chi-square with a whole number n >= 1 of degrees of freedom (the closed
// forms: a finite sum, with erfc for odd n).
double chi_square_survival(double x, int n);

}  // namespace anisofit
