// Stage 3 of a fit: how sure it is.
//
// From J^T J (and, without sigma, the sandwich's meat sum r^2 j j^T) accumulated at the
// solution: the covariance of the solver variables (in correlation-scaled coordinates), the rank
// check (parameters the data does not feel, near-null directions of the correlation-scaled
// normal matrix), the heteroscedasticity-robust HC1 sandwich when the file gives no sigma,
// and the mapping to named parameters and gauge invariants.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/warning.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// Directions of the correlation-scaled normal matrix whose eigenvalue is below kRankRatio of
// the largest are not determined by the data.
inline constexpr double kRankRatio = 1e-10;

// (J^T J)^-1 computed in correlation-scaled coordinates: D (D J^T J D)^+ D with
// D = diag(1/sqrt(jtj_jj)), the pseudo-inverse dropping only the directions below kRankRatio
// (which check_rank reports). Directions the data determine poorly keep their large
// variance: the cutoff is unit-free, so it never drops a direction only because its
// variables have large or small units. All NaN and *ok = false when jtj is not finite.
Eigen::MatrixXd covariance_from_normal(const Eigen::MatrixXd& jtj, bool* ok);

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
// Small samples (at most kLeverageResiduals residuals, where leverage matters) take the HC4
// sandwich instead of HC1: `leverage_meat` gives its meat for a bread (problem.h).
inline constexpr std::size_t kLeverageResiduals = 65536;
using LeverageMeatFn = std::function<Eigen::MatrixXd(const Eigen::MatrixXd& bread)>;
// With `added` (p.n() square), that is added to the solver variables' covariance: the
// uncertainty of nuisance parameters fitted beside them (fit/light_scale.h).
void estimate_uncertainty(const Dataset& data, const Parametrization& p, const FitOptions& options,
                          const std::vector<double>& y, const Accumulation& acc, FitResult* result,
                          const LeverageMeatFn& leverage_meat = {},
                          const Eigen::MatrixXd* added = nullptr);

}  // namespace anisofit
