#include "fit/diagnostics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "brdf/family.h"
#include "brdf/model.h"
#include "brdf/params.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"
#include "core/parallel.h"
#include "core/warning.h"
#include "fit/held_tests.h"
#include "fit/polish.h"
#include "fit/solver.h"
#include "fit/vector_pass.h"
#include "samples/regions.h"

namespace anisofit {
namespace {

// vector_region_sums() of data with censored samples (fit/saturation.h), one sample at a time:
// a censored value's error counts only where the model is below the ceiling.
void censored_region_sums(const ResidualData& rd, const ModelParams& mp, const double* x,
                          bool has_lobe, std::size_t begin, std::size_t end,
                          RegionErrorSums* sums) {
  const Dataset& data = *rd.data;
  const int channels = data.channels;
  with_lobe(mp.lobe, mp.s1, mp.s2, mp.s3, mp.psi, [&](const auto& lobe_type) {
    for (std::size_t i = begin; i < end; ++i) {
      if (rd.weight_at(0, i) == 0.0) continue;
      const int region = static_cast<int>(classify_sample(data, i));
      double lobe = 0.0;
      if (has_lobe) {
        lobe = lobe_type.value(data.light(i), data.view(i), data.half(i));
        sums->shoulder += lobe >= kShoulderLow * mp.s3 && lobe <= kShoulderHigh * mp.s3;
      }
      const double cos_i = diffuse_cosine(data.lz[i]);
      for (int c = 0; c < channels; ++c) {
        const double model = channel_intensity(x, channels, c, cos_i, lobe);
        const double measured = data.intensity(i, c);
        double e = model - measured;
        if (rd.censored_at(c, i)) {  // below the ceiling only
          const double ceiling = intensity_from_brdf(rd.censor.ceiling[c], data.lz[i]);
          e = std::min(model - std::min(measured, ceiling), 0.0);
        }
        sums->se[region] += e * e, sums->sd[region] += measured * measured;
        sums->se_all += e * e;
        ++sums->count[region];
        ++sums->used;
      }
    }
  });
}

}  // namespace

void region_errors(const Dataset& data, const ResidualData& rd, FitResult* result, int threads,
                   std::size_t* shoulder) {
  // The model's intensities (predict()'s, to rounding), computed where they are used: four
  // samples at a time (fit/vector_pass.h), the regions exactly classify_sample()'s.
  ModelParams mp = in_unit_gauge(result->params);
  mp.channels = data.channels;
  const bool has_lobe = member_has_lobe(result->model);
  mp = member_params(result->model, mp);
  const std::vector<double> x = mp.full_vector();
  RegionErrorModel model;
  model.x = x.data();
  model.has_lobe = has_lobe;
  model.lobe = mp.lobe;
  model.shoulder_low = kShoulderLow * mp.s3, model.shoulder_high = kShoulderHigh * mp.s3;
  const std::size_t n = data.size();
  // Sums over a part of the samples, added in part order: the same whatever the threads.
  std::vector<RegionErrorSums> parts(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    // Summed here and stored once: parts side by side in memory, written by two threads
    // sample by sample, would share cache lines.
    RegionErrorSums sums;
    if (rd.censor.any()) {
      censored_region_sums(rd, mp, x.data(), has_lobe, begin, end, &sums);
    } else {
      vector_region_sums(rd, model, begin, end, &sums);
    }
    parts[part] = sums;
  });
  std::array<double, kNumRegions> se{}, sd{};
  double se_all = 0.0;
  std::size_t used = 0;
  if (shoulder != nullptr) *shoulder = 0;
  for (const RegionErrorSums& part : parts) {
    if (shoulder != nullptr) *shoulder += part.shoulder;
    for (int r = 0; r < kNumRegions; ++r) {
      se[r] += part.se[r], sd[r] += part.sd[r];
      result->by_region[r].count += part.count[r];
    }
    se_all += part.se_all, used += part.used;
  }
  result->rmse = std::sqrt(se_all / std::max<std::size_t>(used, 1));
  double sd_all = 0.0;
  for (double v : sd) sd_all += v;
  const double floor_per_value = kRelativeErrorFloor * kRelativeErrorFloor * sd_all /
                                 static_cast<double>(std::max<std::size_t>(used, 1));
  for (int r = 0; r < kNumRegions; ++r) {
    RegionError& re = result->by_region[r];
    re.rmse = re.count ? std::sqrt(se[r] / re.count) : 0.0;
    const double floor = floor_per_value * static_cast<double>(re.count);
    re.floored = re.count > 0 && !(sd[r] >= floor);
    const double denominator = std::max(sd[r], floor);
    re.relative_error = denominator > 0.0 ? std::sqrt(se[r] / denominator) : 0.0;
    re.count /= data.channels;
  }
}

void essential_rmse(const Dataset& data, const ResidualData& rd, FitResult* result, int threads) {
  if (!data.has_sigma && rd.space == ResidualSpace::kLinear && rd.loss == nullptr) {
    // Unit weights: the cost (in the file's units) is half the squared intensity errors.
    result->rmse = std::sqrt(2.0 * result->cost /
                             static_cast<double>(std::max<std::size_t>(result->n_residuals, 1)));
    return;
  }
  region_errors(data, rd, result, threads);
}

void information_criteria(bool has_sigma, FitResult* result) {
  const double n = static_cast<double>(result->n_residuals);
  const double rss = std::max(2.0 * result->cost, 1e-300);
  double m2loglik;
  int kk = result->n_free;
  if (has_sigma) {
    m2loglik = rss;  // + sum log(2 pi sigma^2), the same for every model of this data
  } else {
    m2loglik = n * (std::log(2.0 * kPi * rss / n) + 1.0);
    kk += 1;  // the noise variance
  }
  result->aic = m2loglik + 2.0 * kk;
  result->bic = m2loglik + kk * std::log(n);
}

void solution_warnings(const Parametrization& p, const std::vector<double>& y, std::size_t shoulder,
                       FitResult* result) {
  if (!result->converged && result->first_order_ok) {
    result->warnings.push_back(
        Warning(WarningCode::kNotConverged, {{"termination", result->termination}}));
  }
  if (result->n_residuals < kResidualsPerParameter * static_cast<std::size_t>(p.n())) {
    result->warnings.push_back(
        Warning(WarningCode::kFewSamples,
                {{"residuals", static_cast<double>(result->n_residuals)},
                 {"parameters", static_cast<double>(p.n())},
                 {"per_parameter", static_cast<double>(kResidualsPerParameter)}}));
  }
  const std::vector<int> sides = bound_sides(p, y);
  // The amplitudes of the model (ks and kd of every channel) all at their lower bound 0, and
  // no ka: the model is zero everywhere, and the data hold nothing it can fit.
  const bool has_lobe = member_has_lobe(p.model);
  bool lobe_absent = has_lobe, zero_model = true;
  std::vector<std::string> at_zero;
  for (int c = 0; c < p.channels; ++c) {
    if (p.i_ka[c] >= 0 || (has_lobe && p.i_ks[c] < 0)) zero_model = false;
    if (has_lobe && !(p.i_ks[c] >= 0 && sides[p.i_ks[c]] < 0)) lobe_absent = false;
    for (const int j : {p.i_ks[c], p.i_kd[c]}) {
      if (j < 0) continue;
      if (sides[j] < 0) {
        at_zero.push_back(p.names[j]);
      } else {
        zero_model = false;
      }
    }
  }
  if (zero_model) {
    result->warnings.push_back(Warning(WarningCode::kNoSignal, {{"parameters", at_zero}}));
  }
  for (int j = 0; j < p.n(); ++j) {
    if (sides[j] == 0) continue;
    const std::string side = sides[j] > 0 ? "upper" : "lower";
    const double bound = side == "upper" ? p.upper[j] : p.lower[j];
    const std::string& name = p.names[j];
    result->active_bounds.push_back(name + " at its " + side + " bound " + format_sig(bound));
    std::string meaning;
    if (side == "upper" && (j == p.i_r1 || j == p.i_r2)) {  // a shape ratio at the paper's domain
      meaning = "domain";
    } else if (side == "lower" && name.rfind("ks", 0) == 0) {
      meaning = "no_specular";
    } else if (side == "lower" && name.rfind("kd", 0) == 0) {
      meaning = "no_diffuse";
    }
    Warning w(WarningCode::kBoundActive,
              {{"parameter", name}, {"side", side}, {"bound", bound}, {"meaning", meaning}});
    if (meaning == "domain")
      w.set("domain", p.model == FamilyMember::kOhira ? "p, q < r" : "a <= b <= c");
    result->warnings.push_back(std::move(w));
  }
  // Without a lobe (none in the member, or ks at 0) it has no width to resolve.
  if (!has_lobe || lobe_absent) return;
  // The samples on the lobe's shoulder (counted by region_errors) carry its shape.
  const ModelParams mp = in_unit_gauge(result->params);
  // Few samples on the shoulder matter only when the width is then poorly known: a fit
  // whose shape ratios have standard errors within kWidthKnown of their values is resolved
  // by the samples it has (an exact fit, or a design that brackets the peak).
  bool width_known = true;
  for (std::size_t q = 0; q < result->invariants.size() && q < 2; ++q) {
    const NamedValue& v = result->invariants[q];
    if (v.name.find('/') == std::string::npos) continue;
    const double se = result->invariant_stderrs[q].values[0];
    width_known = width_known && se <= kWidthKnown * std::fabs(v.values[0]);
  }
  const std::size_t needed = std::max<std::size_t>(10, 2 * p.n());
  if (shoulder < needed && !width_known) {
    result->warnings.push_back(
        Warning(WarningCode::kLobeUnresolved,
                {{"shoulder", static_cast<double>(shoulder)},
                 {"width1_deg", std::atan(mp.s1 / mp.s3) * kRadToDeg},
                 {"width2_deg", std::atan(mp.s2 / mp.s3) * kRadToDeg},
                 {"around", p.model == FamilyMember::kOhira ? "mirror" : "half"}}));
  }
}

}  // namespace anisofit

namespace anisofit {

double lambert_bic(const ResidualData& rd, bool has_sigma, bool free_ka, int threads) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Censored samples make the lambert fit's cost piecewise (refitted instead).
  if (rd.space != ResidualSpace::kLinear || rd.loss != nullptr || rd.n_used == 0 || rd.censor.any())
    return nan;
  const Dataset& d = *rd.data;
  const int channels = rd.channels;
  const std::size_t n = d.size();
  const int parts = range_parts(n);
  // Per part and channel: sums of w^2 times cos^2, cos, 1, cos t, t (t the target).
  struct Sums {
    double cc = 0, c1 = 0, w1 = 0, ct = 0, t1 = 0;
  };
  std::vector<std::array<Sums, kMaxChannels>> sums(parts);
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    for (int c = 0; c < channels; ++c) {
      Sums s;
      for (std::size_t i = begin; i < end; ++i) {
        const double w = rd.weight_at(c, i);
        if (w == 0.0) continue;
        const double w2 = w * w, cos_i = diffuse_cosine(d.lz[i]), t = rd.target_at(c, i);
        s.cc += w2 * cos_i * cos_i, s.c1 += w2 * cos_i, s.w1 += w2;
        s.ct += w2 * cos_i * t, s.t1 += w2 * t;
      }
      sums[part][c] = s;
    }
  });
  std::array<double, kMaxChannels> kd{}, ka{};
  for (int c = 0; c < channels; ++c) {
    Sums s;
    for (const auto& part : sums) {
      s.cc += part[c].cc, s.c1 += part[c].c1, s.w1 += part[c].w1;
      s.ct += part[c].ct, s.t1 += part[c].t1;
    }
    const double det = s.cc * s.w1 - s.c1 * s.c1;
    if (free_ka && det > 1e-12 * s.cc * s.w1) {
      kd[c] = (s.ct * s.w1 - s.c1 * s.t1) / det, ka[c] = (s.cc * s.t1 - s.c1 * s.ct) / det;
      if (kd[c] < 0.0) kd[c] = 0.0, ka[c] = s.t1 / s.w1;  // kd at its bound: ka alone
    } else if (free_ka) {
      kd[c] = 0.0, ka[c] = s.w1 > 0 ? s.t1 / s.w1 : 0.0;  // every cosine alike: ka alone
    } else {
      kd[c] = s.cc > 0 ? std::max(0.0, s.ct / s.cc) : 0.0;
    }
  }
  // The cost at that solution, summed directly (no cancellation).
  std::vector<double> rss_of(parts, 0.0);
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    double rss = 0.0;
    for (int c = 0; c < channels; ++c) {
      for (std::size_t i = begin; i < end; ++i) {
        const double w = rd.weight_at(c, i);
        if (w == 0.0) continue;
        const double r = w * (kd[c] * diffuse_cosine(d.lz[i]) + ka[c] - rd.target_at(c, i));
        rss += r * r;
      }
    }
    rss_of[part] = rss;
  });
  double rss = 0.0;
  for (double r : rss_of) rss += r;
  if (!std::isfinite(rss)) return nan;
  FitResult lambert;
  const double f = rd.intensity_scale;
  lambert.cost = 0.5 * rss * (has_sigma ? 1.0 : f * f);
  lambert.n_residuals = rd.n_used;
  lambert.n_free = channels * (free_ka ? 2 : 1);
  information_criteria(has_sigma, &lambert);
  return lambert.bic;
}

std::optional<FitResult> refit_alternative(const RefitFn& refit, const FitOptions& options) {
  try {
    return refit(options);
  } catch (const Interrupted&) {
    throw;  // a request to stop the fit, not a failure of the alternative
  } catch (const OutOfMemory&) {
    throw;
  } catch (const Error&) {
    return std::nullopt;
  }
}

void lobe_significance(const ResidualData& rd, bool has_sigma, const FitOptions& options,
                       const RefitFn& refit, FitResult* result) {
  if (!member_has_lobe(options.model) || !options.test_alternatives) return;
  FitResult lambert;
  lambert.bic = lambert_bic(rd, has_sigma, options.free_ka, thread_count(options));
  if (std::isnan(lambert.bic)) {
    FitOptions o;
    o.model = FamilyMember::kLambert;
    o.residual = options.residual;
    o.loss = options.loss;
    o.free_ka = options.free_ka;
    o.threads = options.threads;
    o.essentials_only = true;  // only its BIC is read
    o.interrupted = options.interrupted;
    std::optional<FitResult> fitted = refit_alternative(refit, o);
    if (!fitted) return;  // nothing to compare with
    lambert = std::move(*fitted);
  }
  const double delta = lambert.bic - result->bic;
  if (delta < kLobeEvidence) {
    result->warnings.push_back(Warning(WarningCode::kLobeNotSignificant,
                                       {{"delta_bic", delta}, {"threshold", kLobeEvidence}}));
  }
}

void held_psi_test(const Dataset& data, const FitOptions& options, const HeldScores& scores,
                   const RefitFn& refit, FitResult* result) {
  const bool anisotropic =
      options.model == FamilyMember::kTakagi || options.model == FamilyMember::kOhira;
  if (!anisotropic || options.free_psi || !options.test_alternatives) return;
  // Where the score test applies, no evidence against the held psi means no refit.
  if (scores.psi_tested && !(scores.psi.p_value < kHeldTestAlpha)) return;
  FitOptions o = options;
  o.free_psi = true;
  o.test_alternatives = false;
  o.essentials_only = true;  // only its psi, rmse and BIC are read
  o.init.clear();
  const std::string held(member_scale_name(options.model));
  for (const NamedValue& v : result->values) {
    if (v.name == held && options.gauge.kind == Gauge::Kind::kShapeScale) continue;
    o.init[v.name] = v.values;  // psi is in degrees here, as --init takes it
  }
  const std::optional<FitResult> fitted = refit_alternative(refit, o);
  if (!fitted) return;
  const FitResult& freed = *fitted;
  // An improvement at the level of rounding (noise-free data, where both fits are exact)
  // is no evidence, however large its ratio: ask the rmse to drop by more than 1e-9 of the
  // data's RMS intensity.
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (!data.usable(i)) continue;
    for (int c = 0; c < data.channels; ++c, ++n) sum += std::pow(data.intensity(i, c), 2);
  }
  const double rms = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(n, 1)));
  const double delta = result->bic - freed.bic;
  // The score test's evidence where it applies (its level holds under unequal noise); the
  // BIC's otherwise (a robust loss).
  const bool evidence = scores.psi_tested || delta > kLobeEvidence;
  // A turn too small to matter (a narrow lobe can make 0.02 deg significant) is not a
  // misalignment worth a warning.
  const double turn_deg = std::fabs(wrap_psi(freed.params.psi - result->params.psi)) * kRadToDeg;
  if (evidence && turn_deg >= kPsiMaterialDeg && result->rmse - freed.rmse > 1e-9 * rms) {
    result->warnings.push_back(
        Warning(WarningCode::kPsiHeldMisfits,
                {{"psi_held_deg", result->params.psi * kRadToDeg},
                 {"psi_free_deg", freed.params.psi * kRadToDeg},
                 {"delta_bic", delta},
                 {"threshold", kLobeEvidence},
                 {"p_value", scores.psi_tested ? scores.psi.p_value
                                               : std::numeric_limits<double>::quiet_NaN()},
                 {"p_threshold", kHeldTestAlpha}}));
  }
}

}  // namespace anisofit
