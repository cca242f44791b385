#include "fit/selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>

#include "core/error.h"
#include "core/format.h"
#include "fit/problem.h"
#include "fit/solver.h"

namespace anisofit {
namespace {

std::string num(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Fold of each sample: a seeded permutation dealt round-robin, so folds are balanced.
std::vector<int> fold_of_samples(std::size_t n, int folds, std::uint64_t seed) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  std::vector<int> fold(n);
  for (std::size_t k = 0; k < n; ++k) fold[order[k]] = static_cast<int>(k % folds);
  return fold;
}

// The full-data solution as --init values, so each fold refits from it.
std::map<std::string, std::vector<double>> init_from(const FitResult& r, const FitOptions& o) {
  std::map<std::string, std::vector<double>> init;
  const std::string held = o.model == FamilyMember::kOhira ? "r" : "c";
  for (const NamedValue& v : r.values) {
    if (v.name == held && o.gauge.kind == Gauge::Kind::kShapeScale) continue;
    if (v.name == "b" && o.model == FamilyMember::kTakagiIso) continue;
    init[v.name] = v.values;
  }
  return init;
}

void heldout_error(const Dataset& data, const std::vector<int>& fold, int folds, Candidate* c) {
  std::vector<double> fold_rmse;
  double se_total = 0.0;
  std::size_t n_total = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<std::size_t> train, test;
    for (std::size_t i = 0; i < data.size(); ++i) (fold[i] == f ? test : train).push_back(i);
    const Dataset train_set = data.subset(train), test_set = data.subset(test);
    FitOptions o = c->options;
    o.init = init_from(c->fit, c->options);
    o.test_alternatives = false;  // only the parameters are used
    FitResult r;
    try {
      r = fit(train_set, o);
    } catch (const Error&) {
      // A fold the candidate cannot fit leaves its held-out error unknown.
      c->heldout_rmse = c->heldout_stderr = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    const auto pred = predict(test_set, o.model, r.params);
    double se = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < test_set.size(); ++i) {
      if (!test_set.usable(i)) continue;
      for (int ch = 0; ch < data.channels; ++ch) {
        const double e = pred[ch][i] - test_set.intensity(i, ch);
        se += e * e;
        ++n;
      }
    }
    fold_rmse.push_back(std::sqrt(se / std::max<std::size_t>(n, 1)));
    se_total += se, n_total += n;
  }
  c->heldout_rmse = std::sqrt(se_total / std::max<std::size_t>(n_total, 1));
  double mean = 0.0, var = 0.0;
  for (double v : fold_rmse) mean += v / folds;
  for (double v : fold_rmse) var += (v - mean) * (v - mean) / std::max(folds - 1, 1);
  c->heldout_stderr = std::sqrt(var / folds);
}

std::string heldout_text(const Candidate& c) {
  if (std::isnan(c.heldout_rmse)) return "";
  return num(c.heldout_rmse);
}

// sigma_I^2 = s0^2 + (s1 I)^2 by non-negative least squares of e^2 on (1, I^2), with I the
// model intensity of the best flexible fit and e its residual.
using Predictions = std::array<std::vector<double>, kMaxChannels>;

void estimate_noise(const Dataset& data, const Predictions& pred, double* s0, double* s1) {
  double s11 = 0, s1x = 0, sxx = 0, sy = 0, sxy = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (!data.usable(i)) continue;
    for (int c = 0; c < data.channels; ++c) {
      const double x = pred[c][i] * pred[c][i];
      const double e = pred[c][i] - data.intensity(i, c);
      s11 += 1, s1x += x, sxx += x * x, sy += e * e, sxy += x * e * e;
    }
  }
  const double det = s11 * sxx - s1x * s1x;
  double a = det > 0 ? (sxx * sy - s1x * sxy) / det : sy / s11;
  double b = det > 0 ? (s11 * sxy - s1x * sy) / det : 0.0;
  if (b < 0) b = 0, a = sy / s11;
  if (a < 0) a = 0, b = sxx > 0 ? sxy / sxx : 0.0;
  // A floor of zero would give infinite weight to samples the model predicts as 0.
  const double mean_e2 = sy / std::max(s11, 1.0);
  a = std::max(a, 1e-6 * mean_e2 + 1e-300);
  *s0 = std::sqrt(a), *s1 = std::sqrt(b);
}

Dataset with_estimated_sigma(const Dataset& data, const Predictions& pred, double s0, double s1) {
  Dataset out = data;
  out.has_sigma = true;
  out.sigma_estimated = true;  // so every output says where the weights came from
  for (int c = 0; c < data.channels; ++c) {
    out.sigma[c].resize(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      const double cos_i = data.cos_theta_i(i);
      const double sigma_i = std::sqrt(s0 * s0 + s1 * s1 * pred[c][i] * pred[c][i]);
      out.sigma[c][i] = data.usable(i) ? sigma_i / cos_i : 1.0;  // unused at theta_i = 90
    }
  }
  return out;
}

}  // namespace

Selection compare_models(const Dataset& data, const CompareOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<FamilyMember> members = options.members;
  if (members.empty()) members.assign(kFamily.begin(), kFamily.end());
  Selection sel;
  const Dataset* fitted = &data;
  Dataset weighted;
  if (data.has_sigma) {
    sel.noise_model = "sigma from the file";
  } else {
    // The most flexible candidates (psi free) carry the fewest lack-of-fit residuals.
    // A member that cannot be fitted is skipped here; the candidates below report it.
    FitResult flexible;
    bool have = false;
    std::string errors;
    for (FamilyMember m : {FamilyMember::kTakagi, FamilyMember::kOhira, FamilyMember::kTakagiIso,
                           FamilyMember::kLambert}) {
      if (have && !member_is_anisotropic(m)) break;
      FitOptions o;
      o.model = m;
      o.free_psi = member_is_anisotropic(m);
      o.threads = options.threads;
      o.test_alternatives = false;  // only the residuals are used
      o.interrupted = options.interrupted;
      try {
        FitResult r = fit(data, o);
        if (!have || r.cost < flexible.cost) flexible = std::move(r), have = true;
      } catch (const Interrupted&) {
        throw;
      } catch (const Error& e) {
        errors +=
            std::string(errors.empty() ? "" : "; ") + std::string(member_name(m)) + ": " + e.what();
      }
    }
    if (!have)
      throw Error("no model of the family could be fitted to " + data.source + ": " + errors);
    const Predictions pred = predict(data, flexible.model, flexible.params);
    estimate_noise(data, pred, &sel.noise_floor, &sel.noise_relative);
    weighted = with_estimated_sigma(data, pred, sel.noise_floor, sel.noise_relative);
    fitted = &weighted;
    sel.noise_model = "the file gives no sigma: estimated from the residuals of " +
                      std::string(member_name(flexible.model)) + " (psi free) as sigma_I = sqrt(" +
                      num(sel.noise_floor) + "^2 + (" + num(sel.noise_relative) +
                      " I)^2), and used as weights by every model";
  }
  for (FamilyMember m : members) {
    for (bool psi : {false, true}) {
      if (psi && (!member_is_anisotropic(m) || !options.with_psi_free)) continue;
      Candidate c;
      c.label = std::string(member_name(m)) + (psi ? " (psi free)" : "");
      c.options.model = m;
      c.options.free_psi = psi;
      c.options.residual = options.residual;
      c.options.loss = options.loss;
      c.options.threads = options.threads;
      // The comparison itself weighs the lobe against lambert and psi held against free.
      c.options.test_alternatives = false;
      c.options.interrupted = options.interrupted;
      try {
        c.fit = fit(*fitted, c.options);
      } catch (const Interrupted&) {
        throw;
      } catch (const Error& e) {
        sel.failed.push_back({c.label, e.what()});
        continue;
      }
      sel.candidates.push_back(std::move(c));
    }
  }
  if (sel.candidates.empty()) {
    std::string errors;
    for (const FailedCandidate& f : sel.failed) errors += "; " + f.label + ": " + f.error;
    throw Error("no candidate could be fitted to " + data.source + errors);
  }
  std::stable_sort(
      sel.candidates.begin(), sel.candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.fit.n_free < b.fit.n_free; });
  const std::vector<int> fold = options.folds >= 2
                                    ? fold_of_samples(data.size(), options.folds, options.seed)
                                    : std::vector<int>();
  double best_bic = std::numeric_limits<double>::infinity();
  for (Candidate& c : sel.candidates) {
    if (options.folds >= 2) {
      heldout_error(*fitted, fold, options.folds, &c);
    } else {
      c.heldout_rmse = c.heldout_stderr = std::numeric_limits<double>::quiet_NaN();
    }
    best_bic = std::min(best_bic, c.fit.bic);
  }
  // Only a candidate whose parameters the design identifies can be selected: a
  // rank-deficient fit's BIC says nothing about the parameters it cannot determine.
  int best = -1;
  double best_identifiable = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
    Candidate& c = sel.candidates[i];
    c.delta_bic = c.fit.bic - best_bic;
    if (!c.fit.rank_deficient && c.fit.bic < best_identifiable) {
      best_identifiable = c.fit.bic;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) {
    // Nothing to select: say why, and point the index at the lowest BIC for display only.
    std::string labels;
    for (const Candidate& c : sel.candidates) labels += (labels.empty() ? "" : ", ") + c.label;
    for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
      if (sel.candidates[i].delta_bic == 0.0) sel.selected = static_cast<int>(i);
    }
    sel.selected_model.clear();
    sel.reason =
        "no model is selected: the design cannot identify the parameters of any candidate (" +
        labels + " are all rank deficient); measure more geometries";
    sel.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sel;
  }
  // Prefer the simplest identifiable candidate within kBicIndifference of the best (candidates
  // are in order of complexity, so the first one found is the simplest).
  int chosen = best;
  for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
    const Candidate& c = sel.candidates[i];
    if (!c.fit.rank_deficient && c.fit.n_free < sel.candidates[best].fit.n_free &&
        c.fit.bic - best_identifiable <= kBicIndifference) {
      chosen = static_cast<int>(i);
      break;
    }
  }
  sel.selected = chosen;
  const Candidate& s = sel.candidates[chosen];
  sel.selected_model = std::string(member_name(s.options.model));

  // The sentence: against the best simpler candidate and the best rival of other form.
  const Candidate* simpler = nullptr;
  const Candidate* richer = nullptr;
  const Candidate* rival = nullptr;
  for (const Candidate& c : sel.candidates) {
    if (&c == &s) continue;
    if (c.fit.n_free < s.fit.n_free && (!simpler || c.fit.bic < simpler->fit.bic)) simpler = &c;
    if (c.fit.n_free > s.fit.n_free && (!richer || c.fit.bic < richer->fit.bic)) richer = &c;
    if (c.fit.n_free == s.fit.n_free && (!rival || c.fit.bic < rival->fit.bic)) rival = &c;
  }
  auto versus = [&](const Candidate& other) {
    std::string t =
        "BIC " + format_rounded(other.fit.bic - s.fit.bic, true) + " for " + other.label;
    if (!std::isnan(s.heldout_rmse)) {
      t += ", held-out RMSE " + heldout_text(s) + " vs " + heldout_text(other);
    }
    return t;
  };
  std::string reason;
  const FamilyMember m = s.options.model;
  if (m == FamilyMember::kLambert) {
    reason = "a diffuse surface suffices: no specular lobe is supported";
  } else if (m == FamilyMember::kTakagiIso) {
    reason = "the isotropic model suffices: a lobe is supported but not its anisotropy";
  } else {
    reason =
        std::string(m == FamilyMember::kTakagi ? "anisotropy supported, as microfacet "
                                                 "ellipsoid (takagi)"
                                               : "anisotropy supported, as intensity "
                                                 "ellipsoid around the mirror direction (ohira)") +
        (s.options.free_psi ? " with the scratch angle psi free" : "");
  }
  std::vector<std::string> parts;
  if (simpler) parts.push_back(versus(*simpler));
  if (richer)
    parts.push_back(versus(*richer) +
                    (richer->fit.bic - s.fit.bic <= kBicIndifference && richer->fit.bic < s.fit.bic
                         ? " (within " + num(kBicIndifference, "%.0f") +
                               ": not positive evidence for the extra parameters)"
                         : ""));
  if (rival) parts.push_back(versus(*rival));
  if (!parts.empty()) {
    reason += " (";
    for (std::size_t i = 0; i < parts.size(); ++i) reason += (i ? "; " : "") + parts[i];
    reason += ")";
  }
  // Held-out error disagreeing with BIC is worth a word.
  for (const Candidate& c : sel.candidates) {
    if (&c == &s || std::isnan(c.heldout_rmse)) continue;
    const double margin = 2.0 * std::hypot(c.heldout_stderr, s.heldout_stderr);
    if (c.heldout_rmse + margin < s.heldout_rmse) {
      reason += "; note: " + c.label + " has a lower held-out RMSE (" + heldout_text(c) + " vs " +
                heldout_text(s) + ")";
      break;
    }
  }
  std::string excluded;
  for (const Candidate& c : sel.candidates) {
    if (c.fit.rank_deficient) excluded += (excluded.empty() ? "" : ", ") + c.label;
  }
  if (!excluded.empty()) {
    reason += "; not considered, as the design cannot identify their parameters: " + excluded;
  }
  for (const FailedCandidate& f : sel.failed) reason += "; " + f.label + " failed: " + f.error;
  sel.reason = reason;
  sel.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sel;
}

}  // namespace anisofit
