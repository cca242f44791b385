// Fitting a member of the model family to a dataset with Ceres.
//
// Strategy (no initial guess needed):
//  1. For a coarse grid of lobe shapes (and psi when free), the linear coefficients
//     (ks, kd, ka) are solved exactly by non-negative least squares on a subsample, so each
//     shape is scored at its best linear coefficients (variable projection).
//  2. The best `starts` shapes are polished by Ceres (Levenberg-Marquardt with the box
//     bounds of the paper's domain), first on the subsample when the data is large, and the
//     winner is finished on every sample by Gauss-Newton steps (fit/polish.h).
//  3. The result is put in canonical form (psi in (-90, 90], a <= b for takagi) and the
//     covariance is formed from J^T J at the solution (fit/uncertainty.h).
// Residuals are evaluated in batches of samples: each Ceres residual block covers a few
// thousand samples and hands Ceres an exact square-root form of its Gauss-Newton model
// (fit/batch_cost.h), so cost and per-iteration work are those of one pass over the data.
#pragma once

#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// Throws Error for a dataset or options the fit cannot use (empty data, a gauge or --init
// that does not belong to the model, ...). Numerical trouble is reported in the result's
// warnings, never by a crash.
FitResult fit(const Dataset& data, const FitOptions& options);

}  // namespace anisofit
