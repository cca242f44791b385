// Stage 2 of a fit: polishing starts with Ceres and putting the winner in canonical form.
//
// Each start is polished by Levenberg-Marquardt (DENSE_QR, box bounds of the domain, no
// projected line search) over one residual block of batched samples (fit/batch_cost.h). When the
// data has more than twice FitOptions::polish_subsample samples (16384 by default), every start is
// polished on an evenly spaced subsample of that many first and only the best is finished on
// every sample: by Gauss-Newton
// steps, one pass over the samples each (the subsample's solution is close, so a full Newton
// step is almost always taken), until every step is below kNewtonTolerance of its standard
// error; where Gauss-Newton stalls (a singular normal matrix, a step that does not lower the
// cost when halved, kNewtonSteps steps without converging), by Levenberg-Marquardt as on the
// subsample. A Levenberg-Marquardt solution is finished the same way when Gauss-Newton can go
// on from it: with a bound active, Ceres' projected steps can stop short of the optimum of
// the free variables (the first-order conditions, first_order_check, then fail), which the
// finish, holding the bound variables, reaches.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/solver.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/starts.h"
#include "samples/dataset.h"

namespace anisofit {

inline constexpr double kNewtonTolerance = 1e-3;  // of a step's standard error
inline constexpr int kNewtonSteps = 12;

// The threads a fit uses: options.threads, or every hardware thread when it is 0.
int thread_count(const FitOptions& options);

// Whether the uncertainty needs the sandwich's meat sum r^2 j j^T: without sigma (HC1) and with
// a robust loss (the M-estimator's sandwich), unless the caller reads only the essentials.
bool needs_meat(const Dataset& data, const FitOptions& options);

// The Ceres loss of a LossSpec (null for plain least squares).
std::unique_ptr<ceres::LossFunction> make_loss(const LossSpec& spec);

// The solver options of every polish.
ceres::Solver::Options polish_solver_options(const FitOptions& options);

struct Polish {
  std::vector<double> y;
  double cost = 0.0;
  int iterations = 0;  // without Ceres' iteration 0
  bool converged = false;
  bool failed = false;  // Ceres FAILURE: y means nothing
  std::string termination;
  // Set by the Gauss-Newton finish: J^T J, J^T r, r^T r (and the sandwich's meat when asked)
  // at y, from its last pass over every sample.
  bool has_accumulation = false;
  Accumulation accumulation;
  double subsample_seconds = 0.0;  // of the starts' polish on the subsample, when there was one
};

// One polish of the problem `rd` from y.
Polish polish(const ResidualData& rd, const Parametrization& p, std::vector<double> y,
              const FitOptions& options);

// The Gauss-Newton finish from y on every sample of `rd` (see above); the meat is accumulated
// at the solution when `with_meat`. Returns false (and leaves *out alone) where it stalls.
bool gauss_newton_finish(const ResidualData& rd, const Parametrization& p,
                         const std::vector<double>& y, const FitOptions& options, bool with_meat,
                         Polish* out);

// Every start polished (on the subsample first when the data is large); the best on all data.
// `near_solution`: the one start is the solution of a nested problem of the same data (the
// held-psi fit that a psi-free refit tests), already near this one's; it goes straight to the
// Gauss-Newton finish on every sample, and only where that stalls is it polished as any start.
Polish polish_starts(const Dataset& data, const ResidualData& rd, const Parametrization& p,
                     const std::vector<Start>& starts, const FitOptions& options,
                     const ceres::LossFunction* loss, bool near_solution = false);

// The first-order (Karush-Kuhn-Tucker) conditions at y, from J^T J, J^T r and r^T r there. A
// variable at a bound whose gradient pushes it outwards is held there (as is one that a
// Newton step would push through its bound); for the others, the Newton decrement
// g^T H^-1 g is the decrease of r^T r that one more Gauss-Newton step on them would bring.
// In units of the noise variance r^T r / (n - k) it says how far from the optimum y is in
// the data's own terms; the conditions hold below kOptimalityTolerance (fit/result.h: a step
// of about 1 % of a standard error). Rounding-level residuals (exact data) count as optimal.
struct Optimality {
  double decrement = 0.0;  // in noise variances
  bool ok = true;
};
Optimality first_order_check(const Parametrization& p, const std::vector<double>& y,
                             const Accumulation& acc, std::size_t n_used);

// The same surface in canonical form: psi in (-90, 90] deg and, for takagi with psi free,
// a <= b (a swap with psi + 90 deg).
std::vector<double> canonical_form(const Parametrization& p, const std::vector<double>& y);

}  // namespace anisofit
