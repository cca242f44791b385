// JSON form of a FitResult (the `fit --json` file and the entries of report.json).
//
// Top-level keys: model, gauge, params, stderr, invariants, rmse, rmse_by_region, cost, aic,
// bic, n_samples, iterations, seconds, converged, warnings; and also invariants_stderr,
// relative_error_by_region, n_by_region, free, correlation, covariance, rank_deficient,
// residual, loss, n_residuals, n_free, starts, termination, active_bounds.
// params/stderr map docs/models.md names (psi in degrees) to a number, or [r, g, b] for
// per-channel parameters of an RGB fit. Unknown values (not identifiable) are null.
// Each warning is an object {"code": "rank_deficient", "message": "...", ...its values}
// (codes and values: core/warning.h).
#pragma once

#include <nlohmann/json.hpp>

#include "fit/result.h"

namespace anisofit {

nlohmann::json fit_result_json(const FitResult& result);

// The file `anisofit fit --json` writes: "schema": "anisofit-fit" and "schema_version" first
// (docs/schemas/fit.schema.json), then fit_result_json plus "data" (the sample file as given)
// and "load_seconds" (the time taken to read it).
nlohmann::ordered_json fit_file_json(const FitResult& result, const std::string& data,
                                     double load_seconds);

// --free light-scale's scales, one object a light (the fit's "light_scales").
nlohmann::json light_scales_json(const std::vector<LightScale>& lights);

// One warning, and a list of them, in that form.
nlohmann::json warning_json(const Warning& warning);
nlohmann::json warnings_json(const std::vector<Warning>& warnings);

// The readable summary printed by `anisofit fit` (which says the warnings on standard error,
// kOmit) and by Python's FitResult.summary (kInclude: one "warning: ..." line each).
enum class SummaryWarnings { kInclude, kOmit };
std::string fit_result_summary(const FitResult& result,
                               SummaryWarnings warnings = SummaryWarnings::kInclude);

}  // namespace anisofit
