// Stage 4 of a fit: what the solution says about the data and about itself.
//
// Errors in intensity units overall and by angular region, information criteria from the
// Gaussian likelihood, and the warnings of the solution: no convergence, active bounds and
// what they mean, a lobe narrower than the sampling.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// The lobe's shoulder, where the samples that carry its shape lie: 20 % to 80 % of its peak
// 2 s3 (samples at the very peak tell its height, samples far outside only its tails).
inline constexpr double kShoulderLow = 0.4, kShoulderHigh = 1.6;  // times s3

// rmse and by_region of *result from its params (unweighted I_model - I_data over the
// samples the fit used), over `threads` threads (the same sums whatever their number); with
// `shoulder`, also the number of samples on the lobe's shoulder.
void region_errors(const Dataset& data, const ResidualData& rd, FitResult* result, int threads,
                   std::size_t* shoulder = nullptr);

// rmse alone: from the cost where the residuals are the unweighted intensity errors (no
// sigma, linear, no loss), else as region_errors computes it.
void essential_rmse(const Dataset& data, const ResidualData& rd, FitResult* result, int threads);

// aic and bic of *result from its cost: with sigma, -2 log L = chi^2; without,
// n (log(2 pi RSS / n) + 1) and the noise variance counts as a parameter.
void information_criteria(bool has_sigma, FitResult* result);

// Relative standard error of a shape ratio within which the lobe's width counts as known.
inline constexpr double kWidthKnown = 0.05;

// Fewer residuals than this a free parameter: the standard errors' large-sample assumptions
// fail (at 10 random samples for 4 free parameters the shape was 5-7 of its errors off).
inline constexpr std::size_t kResidualsPerParameter = 10;

// Warnings of the solution y (canonical form): too few residuals for the parameters,
// convergence, active bounds (also listed in
// result->active_bounds) and the lobe's resolution by the sampling (`shoulder` samples on
// its shoulder, from region_errors).
void solution_warnings(const Parametrization& p, const std::vector<double>& y, std::size_t shoulder,
                       FitResult* result);

// BIC difference below which a lobe is not strong evidence over the lambert fit (Kass and
// Raftery's "strong" is 6 to 10; we ask for the upper end).
inline constexpr double kLobeEvidence = 10.0;  // also for a held psi

// Fits lambert to the same data and warns when the member's lobe does not lower BIC by
// kLobeEvidence (likelihood with sigma, or with the estimated noise variance without).
// A refit of the same data with other options (fit() on the same dataset, reusing its arrays).
using RefitFn = std::function<FitResult(const FitOptions&)>;
// The refit of an alternative, or nothing where it failed with an Error (its test is then not
// made); a request to stop (Interrupted) and OutOfMemory go on to the caller: they are not
// failures of the alternative.
std::optional<FitResult> refit_alternative(const RefitFn& refit, const FitOptions& options);
// Where the lambert fit is linear least squares (linear residuals, no loss) it is solved in
// closed form from the fit's own residual arrays, in two passes (lambert_bic); otherwise it is
// refitted.
void lobe_significance(const ResidualData& rd, bool has_sigma, const FitOptions& options,
                       const RefitFn& refit, FitResult* result);

// The BIC of the lambert fit (kd >= 0 per channel, and ka per channel with free_ka) of the
// data behind `rd`, in user units as fit() gives it: one pass for the normal equations, one
// for the cost at their solution. NaN where that fit is not linear least squares (log
// residuals, a robust loss) or has no usable residual.
double lambert_bic(const ResidualData& rd, bool has_sigma, bool free_ka, int threads);

// For takagi and ohira with psi held: where the score test of the held psi (`scores`,
// fit/held_tests.h) finds evidence below kHeldTestAlpha, refits with psi free from the
// solution and warns when that turns psi by kPsiMaterialDeg or more (the held direction then
// biases the shape). Where the score test does not apply (a robust loss), the refit is made
// and its evidence is a BIC lower by more than kLobeEvidence.
// A held psi is reported only when the free fit turns it by at least this much.
inline constexpr double kPsiMaterialDeg = 0.5;
struct HeldScores;
void held_psi_test(const Dataset& data, const FitOptions& options, const HeldScores& scores,
                   const RefitFn& refit, FitResult* result);

}  // namespace anisofit
