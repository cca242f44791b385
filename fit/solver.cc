#include "fit/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "brdf/params.h"
#include "core/angles.h"
#include "core/check.h"
#include "core/error.h"
#include "core/format.h"
#include "core/test_hooks.h"
#include "core/warning.h"
#include "fit/angle_offsets.h"
#include "fit/diagnostics.h"
#include "fit/held_tests.h"
#include "fit/light_scale.h"
#include "fit/polish.h"
#include "fit/problem.h"
#include "fit/robust.h"
#include "fit/saturation.h"
#include "fit/scaling.h"
#include "fit/starts.h"
#include "fit/uncertainty.h"

namespace anisofit {
namespace {

void validate(const Dataset& data, const FitOptions& options) {
  if (data.empty()) throw Error("cannot fit " + data.source + ": the dataset has no samples");
  if (data.channels != 1 && data.channels != 3)
    throw Error("the dataset must have 1 or 3 channels");
  if (options.starts < 1) throw Error("--starts must be at least 1");
  const std::string scale(member_scale_name(options.model));
  if (options.gauge.kind == Gauge::Kind::kShapeScale && options.init.count(scale)) {
    throw Error("--init " + scale + " conflicts with the gauge, which holds it at " +
                format_sig(options.gauge.value));
  }
}

// A polish that failed, or a solution where the residuals, their Jacobian or the sandwich's
// meat are not finite, ends the fit with the cause: nothing after it would mean anything.
void require_finite(const Polish& winner, const Accumulation& acc, bool user_start) {
  if (winner.failed || !std::isfinite(winner.cost)) {
    throw Error("the fit failed: the solver reports " + winner.termination +
                (user_start ? "; the initial values given may be too far from the data, or" : ";") +
                " the values (or sigmas) in the file may span too many orders of magnitude "
                "for a least-squares fit; check the file, or try --residual log");
  }
  if (!std::isfinite(acc.rtr) || !acc.jtj.allFinite() || !acc.meat.allFinite()) {
    throw Error(
        "the fit failed: the residuals or their Jacobian are not finite at the solution; the "
        "values (or sigmas) in the file may span too many orders of magnitude; check the file");
  }
}

// psi when it is held: 0 unless --init psi=... gives it.
double held_psi(const FitOptions& options) {
  const auto it = options.init.find("psi");
  return it != options.init.end() ? it->second[0] * kDegToRad : 0.0;
}

void require_enough_residuals(const ResidualData& rd, const Parametrization& p) {
  if (rd.n_used > static_cast<std::size_t>(p.n())) return;
  throw Error("cannot fit " + std::string(member_name(p.model)) + ": " + std::to_string(rd.n_used) +
              " usable residuals for " + std::to_string(p.n()) + " free parameters");
}

// The cost and errors in the file's units overflow when its values are near the largest
// double (their squares are not finite): say so rather than return them.
void require_finite_in_user_units(const Dataset& data, const FitResult& r) {
  if (std::isfinite(r.cost) && std::isfinite(r.rmse) && std::isfinite(r.bic)) return;
  double largest = 0.0;
  for (int c = 0; c < data.channels; ++c) {
    for (double v : data.brdf[c]) largest = std::max(largest, std::fabs(v));
  }
  throw Error(
      "the fit failed: its cost and errors in the file's units are not finite, as a "
      "sample value (the largest is " +
      format_sig(largest) + ") is too large to square; rescale the file");
}

// What a refit of the same data (the alternatives' tests) takes from the fit it tests: the
// scaling and the residual arrays, which depend only on the data, the residual space and
// the loss, all three the same.
struct Shared {
  FitScaling scaling;
  const ResidualData* rd = nullptr;
  const Dataset* data = nullptr;  // the samples with their angles corrected, as rd has them
};

// One fit of --free light-scale's rounds: the data's lights already divided by `scale`, the
// `reference` light held at 1; the test at the solution says whether the scales have settled.
struct LightScaleRound {
  const LightGroups* groups = nullptr;
  int reference = 0;
  bool last = false;  // no round after this one
  LightScaleTest test;
  bool settled = false;
};

// The light-scale test at a round's solution: whether the scales have settled, and the
// covariance the scales add to the model's errors where this round is the result (else empty).
Eigen::MatrixXd settle(const ResidualData& rd, const Parametrization& p,
                       const std::vector<double>& y, int threads, bool plain,
                       LightScaleRound* round) {
  round->test = light_scale_test(rd, p, y, *round->groups, threads, round->reference, plain);
  const ScoreTest& t = round->test.test;
  round->settled = true;
  for (int j = 0; j < t.step.size(); ++j) {
    if (std::fabs(t.step(j)) >= kLightScaleSettled * t.step_se(j)) round->settled = false;
  }
  return round->settled || round->last ? round->test.added_covariance : Eigen::MatrixXd();
}

// The freed offsets at a fit's solution (fit/angle_offsets.h): their step and errors in the
// result, and the model's normal matrix and meat with them profiled out (in *acc). The errors
// take the sandwich the model's do: HC4 for small samples without sigma, its leverages with the
// offsets' columns in each row, HC1 for large ones, the bread alone with the file's sigma.
constexpr const char* kWithOffsets =
    "; with the angle offsets' uncertainty (the joint sandwich over the model's variables and "
    "the offsets, its model block)";
struct FreedOffsets {
  ProfiledOffsets profiled;
  Eigen::MatrixXd joint_meat;  // HC4's, over [model variables, offsets]; empty otherwise
  LeverageMeatFn meat_for() const {
    if (joint_meat.size() == 0) return {};
    return [this](const Eigen::MatrixXd&) { return profiled.profile(joint_meat); };
  }
};

FreedOffsets free_offsets(const Dataset& recorded, const FitOptions& options,
                          const ResidualData& rd, const Parametrization& p,
                          const std::vector<double>& y, const OffsetSums& sums, Accumulation* acc,
                          FitResult* result) {
  FreedOffsets out;
  out.profiled = profile_angle_offsets(sums, p, y, rd.n_used, options.angles, acc, result);
  const std::size_t k = out.profiled.inside.size() + out.profiled.offsets.size();
  const bool sigma = rd.data->has_sigma;
  const bool hc4 = !sigma && rd.n_used <= kLeverageResiduals;
  if (hc4) {
    out.joint_meat =
        angle_offset_leverage_meat(recorded, options.angles.at, rd, p, y,
                                   out.profiled.joint_bread(sums), thread_count(options));
  }
  const double n = static_cast<double>(rd.n_used);
  const Eigen::MatrixXd& meat = hc4 ? out.joint_meat : sums.meat;
  angle_offset_errors(sums, out.profiled, sigma ? Eigen::MatrixXd() : meat,
                      hc4 ? 1.0 : n / std::max(n - static_cast<double>(k), 1.0), result);
  return out;
}

// The offsets' sums at a solution: over every sample where offsets are freed, over the test's
// subsample where the held ones are tested (*n_residuals the residuals summed), else none.
OffsetSums offsets_at_solution(const Dataset& recorded, const FitOptions& options,
                               const ResidualData& rd, const Parametrization& p,
                               const std::vector<double>& y, bool offsets_free,
                               std::size_t* n_residuals) {
  const int threads = thread_count(options);
  if (offsets_free) return angle_offset_sums(recorded, options.angles.at, rd, p, y, threads);
  if (!options.test_alternatives || options.essentials_only) return {};
  return angle_offset_test_sums(recorded, options.angles.at, rd, p, y, threads, n_residuals);
}

// The samples a fit fits: the refit's (`shared`), or `recorded` corrected for the angle offsets
// options.angles.at into *corrected where any are applied.
const Dataset& fitted_samples(const Dataset& recorded, const FitOptions& options,
                              const Shared* shared, Dataset* corrected) {
  if (shared != nullptr) return *shared->data;
  if (!options.angles.any_applied()) return recorded;
  *corrected = with_angle_offsets(recorded, options.angles.at);
  return *corrected;
}

// The warnings of the instrument's systematics at the solution: lights of unequal brightness
// (where `lights` asks for the test) and angle offsets.
void instrument_warnings(const ResidualData& rd, const Parametrization& p,
                         const std::vector<double>& y, const FitOptions& options, bool lights,
                         bool plain, const OffsetSums& offset_sums, std::size_t offset_residuals,
                         FitResult* result) {
  if (lights) light_scale_diagnostic(rd, p, y, thread_count(options), plain, result);
  if (options.test_alternatives) {
    angle_offset_warning(
        angle_offset_test(offset_sums, p, y, offset_residuals, {0, 1, 2}, options.angles), p,
        result);
  }
}

// The alternatives refitted where their tests ask (fit/diagnostics.h, fit/held_tests.h):
// lambert, psi free, ka free, each a stage.
template <class Stage>
void refit_alternatives(const Dataset& data, const ResidualData& rd, const FitOptions& options,
                        const HeldScores& scores, const RefitFn& refit, const Stage& stage,
                        FitResult* result) {
  lobe_significance(rd, data.has_sigma, options, refit, result);
  stage("lambert refit");
  held_psi_test(data, options, scores, refit, result);
  stage("psi-free refit");
  held_ka_test(options, scores, refit, result);
  stage("ka-free refit");
}

// `recorded` holds the file's angles; the fit is of its samples corrected for the angle
// offsets options.angles.at (fit/angle_offsets.h), the same samples where none are applied.
FitResult fit_with(const Dataset& recorded, const FitOptions& options, const Shared* shared,
                   LightScaleRound* round = nullptr) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto stage_start = t0;
  FitResult result;
  // Each stage ends by asking whether to stop (FitOptions::interrupted).
  auto stage = [&](const char* name) {
    const auto now = Clock::now();
    result.stage_seconds.emplace_back(name,
                                      std::chrono::duration<double>(now - stage_start).count());
    stage_start = now;
    stop_if_asked(options.interrupted);
    // The outer fit only: a refit's stages are not the steps a test names.
    if (shared == nullptr) test_signal_point((std::string("fit: after ") + name).c_str());
  };
  Dataset corrected;
  const Dataset& data = fitted_samples(recorded, options, shared, &corrected);
  validate(data, options);
  result.model = options.model;
  result.gauge = gauge_name(options.gauge, options.model);
  result.residual = residual_space_name(options.residual);
  result.loss = loss_name(options.loss);
  result.n_samples = data.size();

  // The problem in internal units: residuals of the usable samples, solver variables.
  const FitScaling scaling = shared ? shared->scaling : fit_scaling(data, options);
  stage("scaling");
  const FitOptions internal = internal_options(options, scaling, data.has_sigma);
  const std::unique_ptr<ceres::LossFunction> loss = shared ? nullptr : make_loss(internal.loss);
  std::size_t excluded = 0;
  ResidualData rd;
  if (shared) {
    rd = *shared->rd;  // the arrays are shared, not copied
    rd.has_lobe = member_has_lobe(options.model);
    rd.lobe = member_lobe(options.model);
  } else {
    rd = make_residual_data(data, options.model, options.residual, loss.get(), &excluded,
                            scaling.intensity, options.threads);
  }
  if (excluded > 0) {
    result.warnings.push_back(
        Warning(WarningCode::kSamplesExcluded, {{"count", static_cast<double>(excluded)}}));
  }
  if (!shared) {  // a refit shares the fit's censoring with its arrays
    std::vector<ChannelSaturation> saturation;
    rd.censor = find_saturation(data, options.ceiling, thread_count(options), &saturation);
    for (Warning& w : saturation_warnings(data, options.ceiling, saturation))
      result.warnings.push_back(std::move(w));
  }
  result.censoring = rd.censor;
  const Parametrization p(options.model, data.channels, internal, held_psi(options));
  require_enough_residuals(rd, p);
  stage("residuals");

  // Starts, polish, canonical form.
  const std::vector<Start> starts = find_starts(data, rd, p, internal);
  result.starts_tried = static_cast<int>(starts.size());
  stage("starts");
  // A refit from the solution of the fit it tests (the psi-free refit) starts near its own.
  const bool near_solution = shared != nullptr && !options.init.empty();
  const Polish winner = polish_starts(data, rd, p, starts, internal, rd.loss, near_solution);
  if (winner.subsample_seconds > 0.0) {
    stage_start += std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(winner.subsample_seconds));
    result.stage_seconds.emplace_back("polish on the subsample", winner.subsample_seconds);
  }
  stage("polish");
  const std::vector<double> y = canonical_form(p, winner.y);
  std::vector<double> x(num_full_params(data.channels));
  p.to_full(y.data(), x.data());
  result.params = ModelParams::from_full_vector(p.lobe, data.channels, x.data());
  result.params = member_params(options.model, result.params);
  result.iterations = winner.iterations;
  result.converged = winner.converged;
  result.termination = winner.termination;

  // Uncertainty from J^T J (and the sandwich's meat) at the solution.
  Accumulation acc;
  const bool need_meat = needs_meat(data, options);
  if (winner.has_accumulation && y == winner.y &&
      (!need_meat || winner.accumulation.meat.size() > 0)) {
    acc = winner.accumulation;  // the finish's last pass was at y
  } else {
    accumulate_all(rd, p, y.data(), true, need_meat, thread_count(options), &acc);
  }
  if (rd.loss != nullptr && need_meat) {
    acc.curvature = robust_curvature(rd, p, y.data(), thread_count(options));
  }
  require_finite(winner, acc, !options.init.empty());
  // The first-order conditions: a solver that stopped short of the optimum says so.
  const Optimality optimality = first_order_check(p, y, acc, rd.n_used);
  result.first_order_decrement = optimality.decrement;
  result.first_order_ok = optimality.ok;
  if (!optimality.ok) {
    result.converged = false;
    result.warnings.push_back(
        Warning(WarningCode::kNotOptimal, {{"decrement", optimality.decrement},
                                           {"threshold", kOptimalityTolerance},
                                           {"termination", result.termination}}));
  }
  result.cost = 0.5 * acc.rtr;
  result.n_residuals = rd.n_used;
  result.n_free = p.n();
  LeverageMeatFn meat_for = [&](const Eigen::MatrixXd& bread) {
    return leverage_meat(rd, p, y.data(), bread, thread_count(options));
  };
  // A file's sigma without a loss: the covariance is (J^T W J)^-1, not a sandwich.
  const bool plain = data.has_sigma && rd.loss == nullptr;
  const Eigen::MatrixXd added =
      round != nullptr ? settle(rd, p, y, thread_count(options), plain, round) : Eigen::MatrixXd();
  // The offsets' sums at the solution (the freed offsets' step, the held ones' test).
  const bool offsets_free = options.angles.any_free() && !options.essentials_only;
  std::size_t offset_residuals = rd.n_used;
  const OffsetSums offset_sums =
      offsets_at_solution(recorded, options, rd, p, y, offsets_free, &offset_residuals);
  FreedOffsets freed;
  if (offsets_free) freed = free_offsets(recorded, options, rd, p, y, offset_sums, &acc, &result);
  estimate_uncertainty(data, p, internal, y, acc, &result,
                       offsets_free ? freed.meat_for() : meat_for,
                       added.size() > 0 ? &added : nullptr);
  if (offsets_free) result.covariance_kind += kWithOffsets;
  to_user_units(scaling, data.has_sigma, &result);
  stage("uncertainty");

  // Diagnostics, in the user's units.
  information_criteria(data.has_sigma, &result);
  const bool next_round = round != nullptr && !round->settled && !round->last;
  if (options.essentials_only || next_round) {
    essential_rmse(data, rd, &result, thread_count(options));
    require_finite_in_user_units(data, result);
    result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return result;
  }
  const HeldScores scores = held_scores(rd, p, internal, y, thread_count(options));
  stage("score tests of held parameters");
  std::size_t shoulder = 0;
  region_errors(data, rd, &result, thread_count(options), &shoulder);
  solution_warnings(p, y, shoulder, &result);
  heavy_tail_test(data, options, &result);
  instrument_warnings(rd, p, y, options, round == nullptr && !options.free_light_scale, plain,
                      offset_sums, offset_residuals, &result);
  stage("diagnostics");
  const Shared mine{scaling, &rd, &data};
  const RefitFn refit = [&](const FitOptions& o) { return fit_with(recorded, o, &mine); };
  refit_alternatives(data, rd, options, scores, refit, stage, &result);
  require_finite_in_user_units(data, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

// --free light-scale (fit/light_scale.h): rounds of fits of the data with each light divided
// by its scale, the scales stepping by the test's estimate after each, the brightest held at 1.
FitResult fit_light_scales(const Dataset& data, const FitOptions& options) {
  const std::string refusal = light_scale_refusal(data, options);
  if (!refusal.empty()) throw Error(refusal);
  const LightGroups groups = light_groups(data);
  std::vector<double> scale(groups.size(), 1.0);
  FitOptions o = options;
  LightScaleRound round;
  round.groups = &groups;
  FitResult result;
  const int rounds = std::clamp(options.light_scale_rounds, 1, kLightScaleRounds);
  for (int r = 1;; ++r) {
    round.reference =
        options.light_scale_held >= 0
            ? options.light_scale_held
            : static_cast<int>(std::max_element(scale.begin(), scale.end()) - scale.begin());
    round.last = r == rounds;
    result = fit_with(scaled_by_light(data, groups, scale), o, nullptr, &round);
    result.light_scale_rounds = r;
    if (round.settled || round.last) break;
    for (int g = 0; g < groups.size(); ++g) scale[g] *= round.test.scale[g];
    const double brightest = *std::max_element(scale.begin(), scale.end());
    for (double& v : scale) v /= brightest;
    o.init = start_at(result, options);
  }
  for (int g = 0; g < groups.size(); ++g) {
    LightScale l;
    l.theta_i_deg = groups.theta_deg[g], l.phi_i_deg = groups.phi_deg[g];
    l.scale = scale[g], l.error = scale[g] * round.test.error[g];
    l.samples = groups.samples[g];
    l.held = g == round.reference;
    result.light_scales.push_back(l);
  }
  // The cost of the model with the scales, s_g I_model against the data as measured: with a
  // file's sigma the divided sigmas make the fit's residuals exactly those; without, each
  // light's residuals are 1 / s_g times them (linear residuals; log residuals are left as
  // fitted). The scales count as free parameters.
  if (!data.has_sigma && options.residual == ResidualSpace::kLinear) {
    double joint = 0.0, fitted = 0.0;
    for (int g = 0; g < groups.size(); ++g) {
      joint += scale[g] * scale[g] * round.test.rtr[g], fitted += round.test.rtr[g];
    }
    if (fitted > 0.0 && std::isfinite(joint)) result.cost *= joint / fitted;
  }
  result.n_free += groups.size() - 1;
  information_criteria(data.has_sigma, &result);
  return result;
}

}  // namespace

namespace {

FitResult fit_once(const Dataset& data, const FitOptions& options) {
  if (options.loss.kind != LossSpec::Kind::kNone && options.loss.auto_scale) {
    return fit_auto_scale(data, options, [](const Dataset& d, const FitOptions& o) {
      return fit_with(d, o, nullptr);
    });
  }
  return fit_with(data, options, nullptr);
}

// Variable projection of the freed angle offsets: the samples corrected by the offsets, the
// model refitted from the previous solution, the offsets' score step at its solution taken,
// until that step is within kAngleStepTolerance of its error (at most kAngleRounds fits).
FitResult fit_angle_offsets(const Dataset& data, const FitOptions& options) {
  if (options.loss.kind != LossSpec::Kind::kNone) {
    throw Error("--free " +
                std::string(angle_offset_name(options.angles.free[0]   ? 0
                                              : options.angles.free[1] ? 1
                                                                       : 2)) +
                " fits the offsets by least squares and takes the model's errors from its "
                "sandwich, which a robust loss would change; drop --loss, or hold the offsets");
  }
  FitOptions o = options;
  FitResult r;
  for (int round = 1;; ++round) {
    r = fit_once(data, o);
    AngleOffsetFit& a = r.angle_offsets;
    a.rounds = round;
    bool small = true;
    for (int j = 0; j < kAngleOffsetCount; ++j) {
      if (a.free[j])
        small = small && std::fabs(a.step_deg[j]) <= kAngleStepTolerance * a.step_se_deg[j];
    }
    if (small) return r;
    if (round == kAngleRounds) {
      a.converged = false;
      r.warnings.push_back(
          Warning(WarningCode::kNotConverged,
                  {{"termination", "the angle offsets still move by more than " +
                                       format_sig(kAngleStepTolerance) + " of their errors after " +
                                       std::to_string(kAngleRounds) + " refits"}}));
      return r;
    }
    for (int j = 0; j < kAngleOffsetCount; ++j) {
      if (a.free[j]) o.angles.at[j] += a.step_deg[j] * kDegToRad;
    }
    o.init = start_at(r, options);
  }
}

}  // namespace

FitResult fit(const Dataset& data, const FitOptions& options) {
  ANISOFIT_DCHECK(data.coherent());
  if (options.free_light_scale) {
    if (options.angles.any_free()) {
      throw Error(
          "--free light-scale and the angle offsets (--free dtheta-i, dtheta-o, dphi) are "
          "fitted by rounds of refits of their own and cannot yet be combined: free one of "
          "them");
    }
    return fit_light_scales(data, options);
  }
  if (options.angles.any_free()) return fit_angle_offsets(data, options);
  return fit_once(data, options);
}

}  // namespace anisofit
