// Stage 3 of a fit: how sure it is.
//
// From J^T J (and, without sigma, the sandwich's meat sum r^2 j j^T) accumulated at the
// solution: the covariance of the solver variables (ceres::Covariance, dense SVD), the rank
// check (parameters the data does not feel, near-null directions of the correlation-scaled
// normal matrix), the heteroscedasticity-robust HC1 sandwich when the file gives no sigma,
// and the mapping to named parameters and gauge invariants.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/warning.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// The pseudo-inverse of the normal matrix by ceres::Covariance (dense SVD). All NaN and
// *ok = false when Ceres cannot compute it.
Eigen::MatrixXd covariance_from_normal(const Eigen::MatrixXd& jtj, const std::vector<double>& y,
                                       bool* ok);

// Rank of J^T J in correlation scaling: which solver variables the data cannot determine.
struct RankCheck {
  bool deficient = false;
  double ratio = 1.0;              // smallest / largest eigenvalue of the scaled matrix
  std::vector<bool> undetermined;  // per solver variable
};
RankCheck check_rank(const Eigen::MatrixXd& jtj, const std::vector<double>& y);

// Fills covariance_kind, rank_deficient, values, stderrs, free_names, correlation,
// invariants and invariant_stderrs of *result, and adds the covariance, rank and sigma
// warnings. n is the number of residuals.
void estimate_uncertainty(const Dataset& data, const Parametrization& p, const FitOptions& options,
                          const std::vector<double>& y, const Accumulation& acc, FitResult* result);

}  // namespace anisofit
