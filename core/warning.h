// Warnings as data: a code and named values, turned into a sentence only when printed.
//
// A script (or the report) acts on `code` and the values; a person reads
// warning_message(). The code names are stable: they appear in the JSON outputs as
// {"code": "...", "message": "...", ...values}. Every code's sentence is written once, in
// core/warning.cc, from the values listed beside the code below.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace anisofit {

enum class WarningCode {
  kSamplesExcluded,        // count: samples at theta_i = 90 deg left out of the fit
  kNotConverged,           // termination: Ceres' termination type
  kBoundActive,            // parameter, side ("lower"|"upper"), bound, meaning ("domain"|
                           //   "no_specular"|"no_diffuse"|""), domain (text, for "domain")
  kRankDeficient,          // parameters (names), ratio: smallest/largest scaled eigenvalue
  kSigmaInconsistent,      // ratio, reduced_chi2, sigma_source ("file"|"estimated")
  kLobeUnresolved,         // shoulder (count), width1_deg, width2_deg, around ("mirror"|"half")
  kLobeNotSignificant,     // delta_bic: BIC of the lambert fit minus the member's, threshold
  kPsiHeldMisfits,         // psi_held_deg, psi_free_deg, delta_bic (held minus free), threshold,
                           //   p_value (score test; NaN with a robust loss), p_threshold
  kNothingSelected,        // reason: a model comparison that selects no candidate, and why
  kNotOptimal,             // decrement (noise variances), threshold, termination: the first-order
                           //   conditions fail at the solution
  kHeavyTails,             // share (of residuals beyond z local noise levels), z, threshold, noise
                           //   (robust noise level, residual units)
  kResidualsConcentrated,  // region, sample_share, error_share, ratio (its mean squared
                           //   residual over the rest's, in local noise levels)
  kFewSamples,             // residuals, parameters (free), per_parameter (the minimum asked)
  kNoSignal,               // parameters (names, at 0): the fitted model is zero everywhere
  kSaturated,              // count, share (of the channel's usable samples), ceiling (BRDF,
                           //   1/sr), channel (0-based), channels, source ("detected"|"given"):
                           //   samples censored at the instrument's ceiling
  kKaHeldMisfits,          // ka, ka_error (intensity units; from the refit with ka free),
                           //   channel, p_value (score test of ka = 0), threshold, moved (the
                           //   quantity freeing ka moves most), held_value, free_value, shift
                           //   (in its held errors)
  kLightScaleDiffers,      // lights (names: each light's direction, scale +- error, samples),
                           //   count (lights), statistic, df, p_value, largest_deviation (of a
                           //   scale from 1), bias_se (largest shape bias, standard errors),
                           //   threshold (of the p-value): one light brighter than the others
  kAngleOffset,            // dtheta_i_deg, dtheta_i_se_deg (and dtheta_o_, dphi_ of those
                           //   tested), tested, suggested (offset names), statistic, p_value,
                           //   threshold, parameter (the most biased), bias (its shift in
                           //   standard errors): the instrument's angles look offset
};

inline constexpr WarningCode kWarningCodes[] = {
    WarningCode::kSamplesExcluded,    WarningCode::kNotConverged,
    WarningCode::kBoundActive,        WarningCode::kRankDeficient,
    WarningCode::kSigmaInconsistent,  WarningCode::kLobeUnresolved,
    WarningCode::kLobeNotSignificant, WarningCode::kPsiHeldMisfits,
    WarningCode::kNothingSelected,    WarningCode::kNotOptimal,
    WarningCode::kHeavyTails,         WarningCode::kResidualsConcentrated,
    WarningCode::kFewSamples,         WarningCode::kNoSignal,
    WarningCode::kSaturated,          WarningCode::kKaHeldMisfits,
    WarningCode::kLightScaleDiffers,  WarningCode::kAngleOffset,
};

// A value: a number, a word or text, or a list of names (parameters, regions).
using WarningValue = std::variant<double, std::string, std::vector<std::string>>;

struct Warning {
  WarningCode code = WarningCode::kNotConverged;
  std::vector<std::pair<std::string, WarningValue>> values;

  Warning() = default;
  Warning(WarningCode c, std::initializer_list<std::pair<std::string, WarningValue>> v = {})
      : code(c), values(v) {}

  bool has(std::string_view key) const;
  // The value under `key`; NaN, "" or {} when absent or of another kind.
  double number(std::string_view key) const;
  std::string text(std::string_view key) const;
  std::vector<std::string> names(std::string_view key) const;
  // Sets (or replaces) a value.
  void set(const std::string& key, WarningValue value);
};

// "samples_excluded", "not_converged", ... (snake case, stable).
std::string_view warning_code_name(WarningCode code);
// The one sentence a person reads.
std::string warning_message(const Warning& w);

}  // namespace anisofit
