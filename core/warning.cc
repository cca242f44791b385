#include "core/warning.h"

#include <cmath>
#include <limits>

#include "core/format.h"

namespace anisofit {
namespace {

const WarningValue* find(const Warning& w, std::string_view key) {
  for (const auto& [k, v] : w.values) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string count(double v) { return format_fixed(v, 0); }

}  // namespace

bool Warning::has(std::string_view key) const { return find(*this, key) != nullptr; }

double Warning::number(std::string_view key) const {
  const WarningValue* v = find(*this, key);
  if (v != nullptr && std::holds_alternative<double>(*v)) return std::get<double>(*v);
  return std::numeric_limits<double>::quiet_NaN();
}

std::string Warning::text(std::string_view key) const {
  const WarningValue* v = find(*this, key);
  if (v != nullptr && std::holds_alternative<std::string>(*v)) return std::get<std::string>(*v);
  return {};
}

std::vector<std::string> Warning::names(std::string_view key) const {
  const WarningValue* v = find(*this, key);
  if (v != nullptr && std::holds_alternative<std::vector<std::string>>(*v))
    return std::get<std::vector<std::string>>(*v);
  return {};
}

void Warning::set(const std::string& key, WarningValue value) {
  for (auto& [k, v] : values) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  values.emplace_back(key, std::move(value));
}

std::string_view warning_code_name(WarningCode code) {
  switch (code) {
    case WarningCode::kSamplesExcluded:
      return "samples_excluded";
    case WarningCode::kNotConverged:
      return "not_converged";
    case WarningCode::kBoundActive:
      return "bound_active";
    case WarningCode::kRankDeficient:
      return "rank_deficient";
    case WarningCode::kLobeNotSignificant:
      return "lobe_not_significant";
    case WarningCode::kPsiHeldMisfits:
      return "psi_held_misfits";
    case WarningCode::kNothingSelected:
      return "nothing_selected";
    case WarningCode::kNotOptimal:
      return "not_optimal";
    case WarningCode::kHeavyTails:
      return "heavy_tails";
    case WarningCode::kResidualsConcentrated:
      return "residuals_concentrated";
    case WarningCode::kFewSamples:
      return "few_samples";
    case WarningCode::kNoSignal:
      return "no_signal";
    case WarningCode::kSigmaInconsistent:
      return "sigma_inconsistent";
    case WarningCode::kLobeUnresolved:
      return "lobe_unresolved";
    case WarningCode::kSaturated:
      return "saturated";
    case WarningCode::kKaHeldMisfits:
      return "ka_held_misfits";
    case WarningCode::kLightScaleDiffers:
      return "light_scale_differs";
    case WarningCode::kAngleOffset:
      return "angle_offset";
  }
  return "unknown";
}

namespace {

// The sentences of the instrument's systematics: an offset, unequal lights, angle offsets.
std::string instrument_message(const Warning& w) {
  switch (w.code) {
    case WarningCode::kKaHeldMisfits:
      return "the data have an offset the model holds at 0 (ka; score test p = " +
             format_sig(w.number("p_value"), 2) + ", below " +
             format_sig(w.number("threshold"), 2) +
             "): freeing it fits ka = " + format_sig(w.number("ka"), 3) + " +- " +
             format_sig(w.number("ka_error"), 2) + " and moves " + w.text("moved") + " from " +
             format_sig(w.number("held_value"), 4) + " to " +
             format_sig(w.number("free_value"), 4) + " (" + format_sig(w.number("shift"), 2) +
             " of its errors); a dark level or stray light not subtracted biases the fit: fit "
             "with --free ka (or subtract the offset from the data)";
    case WarningCode::kLightScaleDiffers: {
      std::string lights;
      for (const std::string& l : w.names("lights")) lights += (lights.empty() ? "" : "; ") + l;
      return "the " + count(w.number("count")) +
             " lights are not equally bright (score test of one scale per light: chi-square " +
             format_sig(w.number("statistic"), 3) + " with " + count(w.number("df")) +
             " degrees of freedom, p = " + format_sig(w.number("p_value"), 2) + " < " +
             format_sig(w.number("threshold"), 2) +
             "); their scales, the brightest held at 1: " + lights +
             "; held at one calibration they bias the lobe's shape by " +
             format_sig(w.number("bias_se"), 2) +
             " standard errors; --free light-scale fits one scale per light";
    }
    case WarningCode::kAngleOffset: {
      static constexpr std::pair<const char*, const char*> kOffsets[] = {
          {"dtheta_i", "dtheta-i"}, {"dtheta_o", "dtheta-o"}, {"dphi", "dphi"}};
      std::string offsets, options;
      for (const auto& [key, name] : kOffsets) {
        const double v = w.number(std::string(key) + "_deg");
        if (std::isnan(v)) continue;
        offsets += std::string(offsets.empty() ? "" : ", ") + name + " = " + format_sig(v, 2) +
                   " +- " + format_sig(w.number(std::string(key) + "_se_deg"), 2) + " deg";
      }
      for (const std::string& n : w.names("suggested")) options += " --free " + n;
      return "the residuals follow the model's change with the angles: the instrument's angles "
             "look offset (" +
             offsets + "; score test p = " + format_sig(w.number("p_value"), 2) +
             "), which would move " + w.text("parameter") + " by " +
             format_sig(w.number("bias"), 2) + " standard errors;" + options + " fits the offsets";
    }
    default:
      break;
  }
  return "unknown warning";
}

}  // namespace

std::string warning_message(const Warning& w) {
  switch (w.code) {
    case WarningCode::kSamplesExcluded:
      return count(w.number("count")) +
             " samples at theta_i = 90 deg carry no intensity (I = f cos theta_i = 0) and were "
             "left out of the fit";
    case WarningCode::kNotConverged:
      return "the solver stopped without converging (" + w.text("termination") +
             "); the parameters may not be at the optimum";
    case WarningCode::kBoundActive: {
      const std::string meaning = w.text("meaning");
      std::string why;
      if (meaning == "domain") {
        why = " (the paper's domain " + w.text("domain") + "; the data would like to leave it)";
      } else if (meaning == "no_specular") {
        why = " (no specular term: the lobe shape is then undetermined)";
      } else if (meaning == "no_diffuse") {
        why = " (no diffuse term)";
      }
      return "bound active at the solution: " + w.text("parameter") + " = " +
             format_sig(w.number("bound")) + why;
    }
    case WarningCode::kRankDeficient:
      return "rank deficient: the data cannot determine " + joined(w.names("parameters")) +
             " separately (smallest/largest eigenvalue of the scaled normal matrix " +
             format_sig(w.number("ratio"), 3) + "); their standard errors are reported as unknown";
    case WarningCode::kLobeNotSignificant:
      return "the lobe is not significant; its shape is not determined: the lambert fit (no "
             "lobe) of the same data is within " +
             format_sig(w.number("delta_bic"), 3) + " of its BIC (less than " +
             format_sig(w.number("threshold"), 3) + " is not strong evidence for a lobe)";
    case WarningCode::kSigmaInconsistent:
      return "the residuals are " + format_sig(w.number("ratio"), 3) + " times what " +
             (w.text("sigma_source") == "estimated" ? "the estimated noise model"
                                                    : "the sigma in the file") +
             " predicts (reduced chi^2 " + format_sig(w.number("reduced_chi2"), 3) +
             "): either the model misses the data or sigma is wrong, and the standard errors "
             "inherit that";
    case WarningCode::kLobeUnresolved:
      return "the lobe is narrower than the sampling: only " + count(w.number("shoulder")) +
             " samples lie on the fitted lobe's shoulder (20-80 % of its peak; half-widths "
             "about " +
             format_sig(w.number("width1_deg"), 3) + " and " +
             format_sig(w.number("width2_deg"), 3) + " deg " +
             (w.text("around") == "mirror" ? "around the mirror direction" : "in the half vector") +
             "), so the lobe's width is not reliably determined; sample more finely near the "
             "specular peak";
    case WarningCode::kPsiHeldMisfits:
      return "the scratch direction psi is held at " + format_sig(w.number("psi_held_deg"), 3) +
             " deg, but freeing it moves it to " + format_sig(w.number("psi_free_deg"), 3) +
             " deg and lowers BIC by " + format_sig(w.number("delta_bic"), 3) +
             (std::isnan(w.number("p_value"))
                  ? " (more than " + format_sig(w.number("threshold"), 3) + ")"
                  : " (score test of the held psi: p = " + format_sig(w.number("p_value"), 2) +
                        ", below " + format_sig(w.number("p_threshold"), 2) + ")") +
             ": the held psi biases the lobe's shape; fit with --free psi";
    case WarningCode::kNothingSelected:
      return "no model selected: " + w.text("reason");
    case WarningCode::kNotOptimal:
      return "the solver stopped (" + w.text("termination") +
             ") short of the optimum: the first-order conditions fail, one more Gauss-Newton "
             "step on the free parameters would lower the cost by " +
             format_sig(w.number("decrement"), 2) + " noise variances (more than " +
             format_sig(w.number("threshold"), 2) +
             "); the parameters may be off; try other starts (--init) or --residual log";
    case WarningCode::kFewSamples:
      return "only " + count(w.number("residuals")) + " residuals for " +
             count(w.number("parameters")) + " free parameters (fewer than " +
             count(w.number("per_parameter")) +
             " a parameter): the standard errors assume many more samples and may be much too "
             "small; measure more samples or free fewer parameters";
    case WarningCode::kNoSignal: {
      const std::vector<std::string> names = w.names("parameters");
      return "the data hold no signal this model can fit: the fitted model is zero everywhere (" +
             joined(names) + (names.size() > 1 ? " at their" : " at its") +
             " lower bound, 0), as for values that are zero, negative or noise around zero; no "
             "parameter is determined and none has a standard error";
    }
    case WarningCode::kResidualsConcentrated:
      return "the residuals are concentrated in the " + w.text("region") +
             " region: " + format_sig(100.0 * w.number("sample_share"), 2) +
             " % of the residuals carry " + format_sig(100.0 * w.number("error_share"), 2) +
             " % of the squared error (in noise levels; " + format_sig(w.number("ratio"), 2) +
             " times the rest's mean): the model misses something there (a peak it does not "
             "have, a lobe shape it cannot take); see the errors by region";
    case WarningCode::kHeavyTails:
      return "heavy residual tails: " + format_sig(100.0 * w.number("share"), 2) +
             " % of the residuals lie beyond " + format_sig(w.number("z"), 2) +
             " robust noise levels at their model intensity (Gaussian noise puts "
             "0.00006 % there; more than " +
             format_sig(100.0 * w.number("threshold"), 2) +
             " % is reported): outliers, or structure the model misses, weigh on the fit; "
             "check the file and the errors by region, and if they are outliers refit with "
             "--loss huber:auto (its scale is 1.345 times the robust noise level of the "
             "residuals, now " +
             format_sig(w.number("noise"), 2) + ", re-estimated after each robust fit)";
    case WarningCode::kSaturated: {
      const std::string channel =
          w.number("channels") > 1 ? " of channel " + count(w.number("channel")) : "";
      return count(w.number("count")) + " samples" + channel + " (" +
             format_sig(100.0 * w.number("share"), 2) + " %) sit at the ceiling " +
             format_sig(w.number("ceiling")) + " 1/sr" +
             (w.text("source") == "given" ? " given by --ceiling"
                                          : ", the data's largest value, shared by far more "
                                            "samples than a measurement gives its maximum") +
             ": the instrument saturated there; they are treated as censored (the model is only "
             "asked to reach the ceiling there, not to equal it); --ceiling none fits them as "
             "measured";
    }
    case WarningCode::kKaHeldMisfits:
    case WarningCode::kLightScaleDiffers:
    case WarningCode::kAngleOffset:
      return instrument_message(w);
  }
  return "unknown warning";
}

}  // namespace anisofit
