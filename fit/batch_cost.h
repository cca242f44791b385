// The batched residual block the fitter hands Ceres (see fit/solver.h and docs/fitting.md).
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "core/parallel.h"
#include "fit/problem.h"

namespace anisofit {

// One Ceres residual block for samples [begin, end). With J the block's Jacobian and r its
// residuals, J = Q R gives |r + J d|^2 = |Q^T r + R d|^2 + |r_perp|^2 for every step d, so the
// block reports the k + 1 residuals (Q^T r, |r_perp|) with Jacobian (R; 0): the same cost, the
// same gradient J^T r and the same Gauss-Newton model as the samples themselves, at the price
// of one pass over them. R is formed from J^T J = V L V^T as L^(1/2) V^T and Q^T r as
// L^(-1/2) V^T J^T r (exact where L > 0; J^T r has no component where L = 0).
//
// With `ranges` and `threads`, one block covers every range: the ranges' sums are formed on
// `threads` threads and added in range order, so that the block's residuals do not depend on
// the thread count. (Ceres adds the costs and gradients of many blocks evaluated on several
// threads in the order the threads happen to take them: the rounding of that sum, and with it
// the solver's path to the last bits, would depend on the threads.)
class BatchCost final : public ceres::CostFunction {
 public:
  BatchCost(const ResidualData* rd, const Parametrization* p, std::size_t begin, std::size_t end)
      : BatchCost(rd, p, {{begin, end}}, 1) {}
  BatchCost(const ResidualData* rd, const Parametrization* p,
            std::vector<std::pair<std::size_t, std::size_t>> ranges, int threads)
      : rd_(rd), p_(p), ranges_(std::move(ranges)), threads_(threads) {
    set_num_residuals(p->n() + 1);
    mutable_parameter_block_sizes()->push_back(p->n());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int k = p_->n();
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    Accumulation acc;
    if (ranges_.size() == 1) {
      accumulate(*rd_, *p_, parameters[0], ranges_[0].first, ranges_[0].second, want_jacobian,
                 false, &acc);
    } else {
      std::vector<Accumulation> partial(ranges_.size());
      parallel_for(static_cast<int>(ranges_.size()), threads_, [&](int t) {
        accumulate(*rd_, *p_, parameters[0], ranges_[t].first, ranges_[t].second, want_jacobian,
                   false, &partial[t]);
      });
      acc = std::move(partial[0]);
      for (std::size_t t = 1; t < partial.size(); ++t) {
        acc.rtr += partial[t].rtr;
        if (want_jacobian) acc.jtj += partial[t].jtj, acc.jtr += partial[t].jtr;
      }
    }
    if (!std::isfinite(acc.rtr)) return false;
    std::fill(residuals, residuals + k + 1, 0.0);
    if (!want_jacobian) {
      residuals[k] = std::sqrt(acc.rtr);
      return true;
    }
    if (!acc.jtj.allFinite() || !acc.jtr.allFinite()) return false;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(acc.jtj);
    const Eigen::VectorXd& lambda = es.eigenvalues();
    const Eigen::MatrixXd& v = es.eigenvectors();
    const double tiny = std::max(lambda.maxCoeff(), 0.0) * 1e-15 + 1e-300;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(
        jacobians[0], k + 1, k);
    jac.setZero();
    const Eigen::VectorXd vtr = v.transpose() * acc.jtr;
    double z2 = 0.0;
    for (int i = 0; i < k; ++i) {
      if (lambda[i] <= tiny) continue;
      const double root = std::sqrt(lambda[i]);
      jac.row(i) = root * v.col(i).transpose();
      residuals[i] = vtr[i] / root;
      z2 += residuals[i] * residuals[i];
    }
    residuals[k] = std::sqrt(std::max(acc.rtr - z2, 0.0));
    return true;
  }

 private:
  const ResidualData* rd_;
  const Parametrization* p_;
  std::vector<std::pair<std::size_t, std::size_t>> ranges_;
  int threads_;
};

}  // namespace anisofit
