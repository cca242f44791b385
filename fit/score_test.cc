#include "fit/score_test.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <numbers>

namespace anisofit {
namespace {}  // namespace

double chi_square_survival(double x, int n) {
  if (n < 1 || !(x > 0.0)) return 1.0;
  if (!std::isfinite(x)) return 0.0;
  const double h = 0.5 * x;
  // Even n: exp(-h) sum_{i < n/2} h^i / i!. Odd n: erfc(sqrt h) plus
  // exp(-h) sum_{i = 1}^{(n-1)/2} h^(i - 1/2) / Gamma(i + 1/2).
  double sum = 0.0;
  if (n % 2 == 0) {
    double term = 1.0;
    for (int i = 0; i < n / 2; ++i) {
      sum += term;
      term *= h / (i + 1);
    }
    return std::exp(-h) * sum;
  }
  double term = std::sqrt(h) / std::tgamma(1.5);
  for (int i = 1; i <= (n - 1) / 2; ++i) {
    sum += term;
    term *= h / (i + 0.5);
  }
  return std::erfc(std::sqrt(h)) + std::exp(-h) * sum;
}

ScoreTest score_test(const Eigen::MatrixXd& jtj, const Eigen::VectorXd& jtr,
                     const Eigen::MatrixXd& meat, const std::vector<int>& fitted,
                     const std::vector<int>& tested, std::size_t n_residuals) {
  ScoreTest out;
  const int p = static_cast<int>(fitted.size()), m = static_cast<int>(tested.size());
  out.df = m;
  out.step = Eigen::VectorXd::Zero(m);
  out.step_se = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN());
  if (m == 0) return out;
  const std::size_t k = static_cast<std::size_t>(p + m);
  if (n_residuals <= k) return out;
  // The tested parameters' score and information with the fitted variables projected out:
  // u = s_t - B^T A^-1 s_f, S = C - B^T A^-1 B, for A = J_f^T J_f, B = J_f^T J_t, C = J_t^T J_t.
  // u = L s with L = [-B^T A^-1, I]; its variance L M L^T (M the meat over the same rows).
  Eigen::MatrixXd proj(m, p);  // B^T A^-1
  if (p > 0) {
    const Eigen::MatrixXd a = jtj(fitted, fitted);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
    if (ldlt.info() != Eigen::Success) return out;
    proj = ldlt.solve(jtj(fitted, tested)).transpose();
  }
  std::vector<int> all = fitted;
  all.insert(all.end(), tested.begin(), tested.end());
  Eigen::MatrixXd l(m, p + m);
  l << -proj, Eigen::MatrixXd::Identity(m, m);
  const Eigen::VectorXd u = l * jtr(all);
  const Eigen::MatrixXd s = l * jtj(all, tested);  // C - B^T A^-1 B
  const double hc1 = static_cast<double>(n_residuals) / static_cast<double>(n_residuals - k);
  const Eigen::MatrixXd v = hc1 * l * meat(all, all) * l.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> v_ldlt(v), s_ldlt(s);
  if (v_ldlt.info() != Eigen::Success || s_ldlt.info() != Eigen::Success) return out;
  if (!(v_ldlt.vectorD().minCoeff() > 0.0) || !(s_ldlt.vectorD().minCoeff() > 0.0)) return out;
  out.statistic = u.dot(v_ldlt.solve(u));
  out.p_value = chi_square_survival(out.statistic, m);
  // The residual is r + z^T delta to first order: the step minimising it is -S^-1 u, with
  // covariance S^-1 V S^-1.
  const Eigen::MatrixXd s_inv = s_ldlt.solve(Eigen::MatrixXd::Identity(m, m));
  out.step = -s_inv * u;
  out.step_se = (s_inv * v * s_inv).diagonal().cwiseSqrt();
  return out;
}

}  // namespace anisofit
