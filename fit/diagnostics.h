// Stage 4 of a fit: what the solution says about the data and about itself.
//
// Errors in intensity units overall and by angular region, information criteria from the
// Gaussian likelihood, and the warnings of the solution: no convergence, active bounds and
// what they mean, a lobe narrower than the sampling.
#pragma once

#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// rmse and by_region of *result from its params (unweighted I_model - I_data over the
// samples the fit used).
void region_errors(const Dataset& data, const ResidualData& rd, FitResult* result);

// aic and bic of *result from its cost: with sigma, -2 log L = chi^2; without,
// n (log(2 pi RSS / n) + 1) and the noise variance counts as a parameter.
void information_criteria(bool has_sigma, FitResult* result);

// Warnings of the solution y (canonical form): convergence, active bounds (also listed in
// result->active_bounds) and the lobe's resolution by the sampling.
void solution_warnings(const Dataset& data, const ResidualData& rd, const Parametrization& p,
                       const std::vector<double>& y, FitResult* result);

}  // namespace anisofit
