#include "fit/selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "core/error.h"
#include "core/interrupt.h"
#include "core/warning.h"
#include "fit/compare_schedule.h"
#include "fit/light_scale.h"
#include "fit/solver.h"

namespace anisofit {

std::string candidate_label(FamilyMember model, bool free_psi) {
  return std::string(member_name(model)) + (free_psi ? " (psi free)" : "");
}

std::vector<CandidateSpec> comparison_candidates(const CompareOptions& options) {
  std::vector<FamilyMember> members = options.members;
  if (members.empty()) members.assign(kFamily.begin(), kFamily.end());
  std::vector<CandidateSpec> out;
  for (FamilyMember m : members) {
    for (bool psi : {false, true}) {
      if (psi && (!member_is_anisotropic(m) || !options.with_psi_free)) continue;
      out.push_back({m, psi, candidate_label(m, psi)});
    }
  }
  return out;
}

CandidatePlan plan_candidates(const Dataset& data, const CompareOptions& options) {
  CandidatePlan plan;
  plan.options = options;
  if (data.isotropic && options.members.empty()) {
    plan.options.members = {FamilyMember::kLambert, FamilyMember::kTakagiIso};
    plan.notes.push_back(
        "anisotropic candidates (takagi, ohira) not offered: the file's parametrisation is "
        "isotropic, so only lambert and takagi-iso are compared");
  }
  plan.candidates = comparison_candidates(plan.options);
  return plan;
}

void validate_folds(int folds, std::size_t samples) {
  if (folds == 1) {
    throw Error("folds: 1 holds nothing out: give 0 (no held-out error) or at least 2");
  }
  if (folds < 0) {
    throw Error("folds: " + std::to_string(folds) + " must be 0 (no held-out error) or at least 2");
  }
  if (static_cast<std::size_t>(folds) > samples) {
    throw Error("folds: " + std::to_string(folds) + " is more than the " + std::to_string(samples) +
                " samples: each fold needs at least one sample");
  }
}

SelectionVerdict select_candidate(const std::vector<Candidate>& candidates) {
  SelectionVerdict v;
  // Only a candidate whose parameters the design identifies can be selected: a
  // rank-deficient fit's BIC says nothing about the parameters it cannot determine.
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (c.fit.rank_deficient) {
      v.rank_deficient.push_back(static_cast<int>(i));
    } else if (c.fit.bic < lowest) {
      lowest = c.fit.bic;
      v.lowest_bic = static_cast<int>(i);
    }
  }
  if (v.lowest_bic < 0) {
    // Nothing to select; the index points at the lowest BIC, for display only.
    v.kind = SelectionVerdict::Kind::kNoneIdentifiable;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i].delta_bic == 0.0) v.selected = static_cast<int>(i);
    }
    return v;
  }
  // The simplest identifiable candidate within kBicIndifference of the best (candidates are
  // in order of complexity, so the first one found is the simplest).
  v.selected = v.lowest_bic;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (!c.fit.rank_deficient && c.fit.n_free < candidates[v.lowest_bic].fit.n_free &&
        c.fit.bic - lowest <= kBicIndifference) {
      v.selected = static_cast<int>(i);
      break;
    }
  }
  const Candidate& s = candidates[v.selected];
  // The model the evidence supports is zero everywhere: the data hold nothing to select a
  // model by.
  for (const Warning& w : s.fit.warnings) {
    if (w.code != WarningCode::kNoSignal) continue;
    v.kind = SelectionVerdict::Kind::kNoSignal;
    v.zero_parameters = w.names("parameters");
    return v;
  }
  auto lower_bic = [&](int best, std::size_t i) {
    return best < 0 || candidates[i].fit.bic < candidates[best].fit.bic;
  };
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (static_cast<int>(i) == v.selected) continue;
    const int n = candidates[i].fit.n_free;
    if (n < s.fit.n_free && lower_bic(v.simpler, i)) v.simpler = static_cast<int>(i);
    if (n > s.fit.n_free && lower_bic(v.richer, i)) v.richer = static_cast<int>(i);
    if (n == s.fit.n_free && lower_bic(v.rival, i)) v.rival = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (static_cast<int>(i) == v.selected || std::isnan(c.heldout_rmse)) continue;
    const double margin = 2.0 * std::hypot(c.heldout_stderr, s.heldout_stderr);
    if (c.heldout_rmse + margin < s.heldout_rmse) {
      v.lower_heldout = static_cast<int>(i);
      break;
    }
  }
  return v;
}

namespace {

// CompareOptions::free_light_scale: the scales of the better (lower cost) of takagi and ohira
// with psi free and --free light-scale, as the noise model takes the better of the two: a
// scale per light also takes in the share of a model's misfit that is the same under a whole
// light, the less the better the model fits. Isotropic data: takagi-iso alone.
FitResult estimate_light_scales(const Dataset& data, const CompareOptions& options) {
  std::vector<FamilyMember> members = {FamilyMember::kTakagi, FamilyMember::kOhira};
  if (data.isotropic) members = {FamilyMember::kTakagiIso};
  std::optional<FitResult> best;
  std::string errors;
  for (FamilyMember m : members) {
    FitOptions o;
    o.model = m;
    o.free_psi = member_is_anisotropic(m);
    o.free_light_scale = true;
    o.residual = options.residual;
    o.loss = options.loss;
    o.ceiling = options.ceiling;
    o.threads = options.threads;
    o.test_alternatives = false;  // only the scales are used
    o.essentials_only = true;
    o.interrupted = options.interrupted;
    try {
      FitResult r = fit(data, o);
      if (!best || r.cost < best->cost) best = std::move(r);
    } catch (const Interrupted&) {
      throw;
    } catch (const OutOfMemory&) {
      throw;
    } catch (const Error& e) {
      errors +=
          std::string(errors.empty() ? "" : "; ") + std::string(member_name(m)) + ": " + e.what();
    }
  }
  if (!best) throw Error("the lights' scales (--free light-scale) could not be fitted: " + errors);
  return std::move(*best);
}

}  // namespace

// Fits every candidate the data allow (plan_candidates), each with its folds, on a schedule
// (fit/compare_schedule.h), orders them by complexity and selects among them
// (select_candidate). With free_light_scale, on the data divided by the lights' scales.
Selection compare_models(const Dataset& data, const CompareOptions& options) {
  validate_folds(options.folds, data.size());
  const auto t0 = std::chrono::steady_clock::now();
  CandidatePlan plan = plan_candidates(data, options);
  const Dataset* fitted_data = &data;
  Dataset divided;
  FitResult scales;
  if (options.free_light_scale) {
    FitOptions refused;  // the comparison's own options, as a fit of it would have them
    refused.loss = options.loss;
    const std::string refusal = light_scale_refusal(data, refused);
    if (!refusal.empty()) throw Error(refusal);
    scales = estimate_light_scales(data, options);
    const LightGroups groups = light_groups(data);
    std::vector<double> factor;
    for (const LightScale& l : scales.light_scales) {
      if (l.held) plan.options.light_scale_held = static_cast<int>(factor.size());
      factor.push_back(l.scale);
    }
    divided = scaled_by_light(data, groups, factor);
    fitted_data = &divided;
  }
  FittedCandidates fitted = fit_candidates(*fitted_data, plan.candidates, plan.options);
  if (fitted.candidates.empty()) {
    std::string errors;
    for (const FailedCandidate& f : fitted.failed) errors += "; " + f.label + ": " + f.error;
    throw Error("no candidate could be fitted to " + data.source + errors);
  }
  Selection sel;
  sel.candidates = std::move(fitted.candidates);
  sel.failed = std::move(fitted.failed);
  sel.notes = plan.notes;
  sel.noise_model = std::move(fitted.noise_model);
  sel.noise_floor = fitted.noise_floor;
  sel.noise_relative = fitted.noise_relative;
  if (options.free_light_scale) {
    sel.light_scales = scales.light_scales;
    sel.light_scale_label = candidate_label(scales.model, member_is_anisotropic(scales.model));
    sel.light_scale_rounds = scales.light_scale_rounds;
    // A candidate's one round was at the scales, on the divided data: its scales are the
    // estimate's, their errors its own (relative to them) in the data's units.
    for (Candidate& c : sel.candidates) {
      for (std::size_t g = 0; g < c.fit.light_scales.size() && g < sel.light_scales.size(); ++g) {
        c.fit.light_scales[g].scale = sel.light_scales[g].scale;
        c.fit.light_scales[g].error *= sel.light_scales[g].scale;
      }
      c.fit.light_scale_rounds = sel.light_scale_rounds;
    }
  }
  std::stable_sort(
      sel.candidates.begin(), sel.candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.fit.n_free < b.fit.n_free; });
  double lowest = std::numeric_limits<double>::infinity();
  for (const Candidate& c : sel.candidates) lowest = std::min(lowest, c.fit.bic);
  for (Candidate& c : sel.candidates) c.delta_bic = c.fit.bic - lowest;
  sel.verdict = select_candidate(sel.candidates);
  sel.selected = sel.verdict.selected;
  if (sel.verdict.kind == SelectionVerdict::Kind::kSelected) {
    sel.selected_model = member_name(sel.candidates[sel.selected].options.model);
  }
  sel.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sel;
}

}  // namespace anisofit
