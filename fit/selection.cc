#include "fit/selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/warning.h"
#include "fit/compare_schedule.h"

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

// Fits every candidate the data allow (plan_candidates), each with its folds, on a schedule
// (fit/compare_schedule.h), orders them by complexity and selects among them
// (select_candidate).
Selection compare_models(const Dataset& data, const CompareOptions& options) {
  validate_folds(options.folds, data.size());
  const auto t0 = std::chrono::steady_clock::now();
  const CandidatePlan plan = plan_candidates(data, options);
  FittedCandidates fitted = fit_candidates(data, plan.candidates, plan.options);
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
