#include "fit/compare_schedule.h"

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <random>

#include "core/error.h"
#include "core/interrupt.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "fit/task_runner.h"

namespace anisofit {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The full-data solution as --init values, so each fold refits from it.
std::map<std::string, std::vector<double>> init_from(const FitResult& r, const FitOptions& o) {
  std::map<std::string, std::vector<double>> init;
  const std::string held(member_scale_name(o.model));
  for (const NamedValue& v : r.values) {
    if (v.name == held && o.gauge.kind == Gauge::Kind::kShapeScale) continue;
    if (v.name == "b" && o.model == FamilyMember::kTakagiIso) continue;
    init[v.name] = v.values;
  }
  return init;
}

// A fold's share of the held-out error: the squared errors of its samples under the refit
// without them (a sample censored by the refit's ceiling only below it), and their count. !ok
// when the refit failed.
struct FoldError {
  double se = 0.0;
  std::size_t n = 0;
  bool ok = false;
};

FoldError fold_error(const Dataset& data, const std::vector<int>& fold, int f, const Candidate& c,
                     bool warm, const CandidateFitter& fitter) {
  std::vector<std::size_t> train, test;
  for (std::size_t i = 0; i < data.size(); ++i) (fold[i] == f ? test : train).push_back(i);
  const Dataset train_set = data.subset(train), test_set = data.subset(test);
  FitOptions o = c.options;
  if (warm) o.init = init_from(c.fit, c.options);
  o.test_alternatives = false;  // only the parameters are used
  o.essentials_only = true;
  o.free_light_scale = false;  // the data are divided by the scales already
  FitResult r;
  try {
    r = fitter(train_set, o);
  } catch (const Interrupted&) {
    throw;
  } catch (const OutOfMemory&) {
    throw;  // the whole comparison, not this fold: it says so and ends
  } catch (const Error&) {
    return {};  // a fold the candidate cannot fit leaves its held-out error unknown
  }
  const auto pred = predict(test_set, o.model, r.params);
  FoldError e;
  for (std::size_t i = 0; i < test_set.size(); ++i) {
    if (!test_set.usable(i)) continue;
    for (int ch = 0; ch < data.channels; ++ch) {
      double d = pred[ch][i] - test_set.intensity(i, ch);
      if (test_set.brdf[ch][i] >= r.censoring.from[ch]) {
        const double ceiling = intensity_from_brdf(r.censoring.ceiling[ch], test_set.lz[i]);
        d = std::min(pred[ch][i] - std::min(test_set.intensity(i, ch), ceiling), 0.0);
      }
      e.se += d * d;
      ++e.n;
    }
  }
  e.ok = true;
  return e;
}

// The held-out RMSE over every fold's samples and the standard error of the mean of the
// folds' RMSEs; NaN when a fold could not be refitted. Summed in fold order, so the numbers
// do not depend on the order the folds ran in.
void set_heldout(const std::vector<FoldError>& folds, Candidate* c) {
  const int k = static_cast<int>(folds.size());
  std::vector<double> fold_rmse;
  double se_total = 0.0;
  std::size_t n_total = 0;
  for (const FoldError& e : folds) {
    if (!e.ok) {
      c->heldout_rmse = c->heldout_stderr = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    fold_rmse.push_back(std::sqrt(e.se / std::max<std::size_t>(e.n, 1)));
    se_total += e.se, n_total += e.n;
  }
  c->heldout_rmse = std::sqrt(se_total / std::max<std::size_t>(n_total, 1));
  double mean = 0.0, var = 0.0;
  for (double v : fold_rmse) mean += v / k;
  for (double v : fold_rmse) var += (v - mean) * (v - mean) / std::max(k - 1, 1);
  c->heldout_stderr = std::sqrt(var / k);
}

// sigma_I^2 = s0^2 + (s1 I)^2 by non-negative least squares of e^2 on (1, I^2), with I the
// model intensity of the best flexible fit and e its residual (the caller corrects for the
// degrees of freedom the fit took). Samples censored at a ceiling are left out: their
// residual, 0 wherever the model reaches the ceiling, tells nothing of the noise, and as the
// brightest samples they would pull the relative term down. Returns false when every residual
// is 0: there is no noise to estimate, and s0 is only the floor that keeps the weights finite.
using Predictions = std::array<std::vector<double>, kMaxChannels>;

bool estimate_noise(const Dataset& data, const Predictions& pred, const Censoring& censor,
                    double* s0, double* s1) {
  double s11 = 0, s1x = 0, sxx = 0, sy = 0, sxy = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (!data.usable(i)) continue;
    for (int c = 0; c < data.channels; ++c) {
      const double x = pred[c][i] * pred[c][i];
      if (data.brdf[c][i] >= censor.from[c]) continue;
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
  return sy > 0.0;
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

// Where the candidates' weights come from when the file gives no sigma.
struct NoiseModel {
  Dataset weighted;  // the samples with the model's sigma
  double floor = 0.0, relative = 0.0;
  std::string words;
};

// The noise model made from the residuals of `best`, a psi-free fit without weights.
NoiseModel noise_model_of(const Dataset& data, const FitResult& best) {
  NoiseModel nm;
  const Predictions pred = predict(data, best.model, best.params);
  const bool estimated = estimate_noise(data, pred, best.censoring, &nm.floor, &nm.relative);
  // Residuals of a fit are smaller than the noise: on average their squares sum to
  // (n - k)/n of it. Scaled back, the weights do not overstate what a small sample knows.
  const double n = static_cast<double>(best.n_residuals);
  const double dof_factor = std::sqrt(n / std::max(n - best.n_free, 1.0));
  nm.floor *= dof_factor, nm.relative *= dof_factor;
  nm.weighted = with_estimated_sigma(data, pred, nm.floor, nm.relative);
  if (!estimated) {
    nm.words = "the file gives no sigma, and the residuals of " +
               candidate_label(best.model, true) +
               " are all 0, so the noise cannot be estimated from them: every model is fitted "
               "with the same weights, sigma_I = " +
               num(nm.floor) + " (a floor that keeps them finite)";
    return nm;
  }
  nm.words = "the file gives no sigma: estimated from the residuals of " +
             candidate_label(best.model, true) + " as sigma_I = sqrt(" + num(nm.floor) + "^2 + (" +
             num(nm.relative) + " I)^2), and used as weights by every model";
  return nm;
}

// The order of the longest work first: ohira's fits take the most iterations, lambert's the
// fewest.
int cost_rank(const CandidateSpec& c) {
  switch (c.model) {
    case FamilyMember::kOhira:
      return c.free_psi ? 0 : 1;
    case FamilyMember::kTakagiIso:
      return 2;
    case FamilyMember::kTakagi:
      return c.free_psi ? 3 : 4;
    case FamilyMember::kLambert:
      return 5;
  }
  return 5;
}

// The tasks of one comparison and what they share (the header says what runs when).
class Schedule {
 public:
  Schedule(const Dataset& data, const std::vector<CandidateSpec>& specs,
           const CompareOptions& options, CandidateFitter fitter)
      : data_(data),
        specs_(specs),
        options_(options),
        fitter_(std::move(fitter)),
        folds_(options.folds >= 2 ? options.folds : 0),
        fold_(folds_ > 0 ? fold_of_samples(data.size(), folds_, options.seed) : std::vector<int>()),
        runner_(options.progress, options.interrupted),
        speculate_(!data.has_sigma),
        verdict_(speculate_ ? kUndecided : kDropped) {
    runner_.folds = folds_;
  }

  FittedCandidates run() {
    if (data_.has_sigma) {
      out_.noise_model = "sigma from the file";
    } else {
      add_noise_tasks();
    }
    make_slots();
    for (auto* set : {&guess_slots_, &final_slots_}) {
      for (auto& slot : *set) add_candidate_tasks(slot.get());
    }
    runner_.run(options_.threads);
    return collect();
  }

 private:
  // The verdict on the guessed weights (read and written under the runner's lock).
  enum Verdict { kUndecided, kKept, kDropped };

  // One candidate fitted with one set of weights: the guessed ones or the chosen ones.
  struct Slot {
    CandidateSpec spec;
    Candidate c;
    bool guess = false;
    bool failed = false;
    std::string error;
    std::vector<FoldError> folds;
    std::atomic<bool> fold_failed{false};
    int remaining = 0;  // its tasks not yet ended
  };

  // The members fitted for the noise model: takagi and ohira first, the isotropic ones as
  // fallbacks.
  static constexpr std::array<FamilyMember, 4> kNoiseMembers = {
      FamilyMember::kTakagi, FamilyMember::kOhira, FamilyMember::kTakagiIso,
      FamilyMember::kLambert};

  // Fits noise member k with psi free and without weights; a member that cannot be fitted is
  // skipped (its error kept): the candidates report it.
  void noise_fit(std::size_t k) {
    FitOptions o;
    o.model = kNoiseMembers[k];
    o.free_psi = member_is_anisotropic(o.model);
    o.threads = 1;
    o.test_alternatives = false;  // only the residuals are used
    o.essentials_only = true;
    o.ceiling = options_.ceiling;
    o.interrupted = options_.interrupted;
    try {
      noise_fits_[k] = fitter_(data_, o);
    } catch (const Interrupted&) {
      throw;
    } catch (const OutOfMemory&) {
      throw;
    } catch (const Error& e) {
      noise_errors_[k] = std::string(member_name(o.model)) + ": " + e.what();
    }
  }

  // Takagi's and ohira's noise fits, the guess made from takagi's, and the verdict once both
  // are known; the guessed candidates wait for the guess, the others for the verdict.
  void add_noise_tasks() {
    int fit_ids[2];
    for (std::size_t k = 0; k < 2; ++k) {
      TaskRunner::Task t;
      t.what = {CompareTask::Kind::kNoise, candidate_label(kNoiseMembers[k], true)};
      t.rank = k == 1 ? -3 : -2;  // ohira first: it takes longest
      t.body = [this, k] { noise_fit(k); };
      fit_ids[k] = runner_.add(std::move(t));
    }
    TaskRunner::Task guess;
    guess.what = {CompareTask::Kind::kWeights, candidate_label(kNoiseMembers[0], true)};
    guess.rank = -1;
    guess.body = [this] {
      if (noise_fits_[0]) {
        guessed_ = noise_model_of(data_, *noise_fits_[0]);
      } else {
        guess_dropped_ = true;
      }
    };
    const int guess_id = runner_.add(std::move(guess), {fit_ids[0]});
    TaskRunner::Task verdict;
    verdict.what = {CompareTask::Kind::kWeights, "the better of the two"};
    verdict.rank = -1;
    verdict.body = [this] { choose_weights(); };
    verdict.ended = [this] {
      verdict_ = guess_dropped_ ? kDropped : kKept;
      if (verdict_ == kKept) {
        for (Slot* slot : announce_if_kept_) announce(slot);
      }
      announce_if_kept_.clear();
    };
    const int verdict_id = runner_.add(std::move(verdict), {fit_ids[0], fit_ids[1], guess_id});
    guess_after_ = {guess_id};
    final_after_ = {verdict_id};
  }

  // Keeps the guess when takagi's fit is at least as good as ohira's; else makes the noise
  // model from the better fit (from the isotropic members when neither could be fitted).
  void choose_weights() {
    const bool keep =
        noise_fits_[0] && !(noise_fits_[1] && noise_fits_[1]->cost < noise_fits_[0]->cost);
    if (!keep) {
      guess_dropped_ = true;
      if (!noise_fits_[0] && !noise_fits_[1]) noise_fit(2);
      if (!noise_fits_[0] && !noise_fits_[1] && !noise_fits_[2]) noise_fit(3);
      const FitResult* best = nullptr;
      std::string errors;
      for (std::size_t k = 0; k < noise_fits_.size(); ++k) {
        if (noise_fits_[k] && (!best || noise_fits_[k]->cost < best->cost)) best = &*noise_fits_[k];
        if (!noise_errors_[k].empty())
          errors += std::string(errors.empty() ? "" : "; ") + noise_errors_[k];
      }
      if (!best)
        throw Error("no model of the family could be fitted to " + data_.source + ": " + errors);
      best_noise_ = noise_model_of(data_, *best);
      fitted_ = &best_noise_.weighted;
    }
    const NoiseModel& used = keep ? guessed_ : best_noise_;
    out_.noise_floor = used.floor, out_.noise_relative = used.relative;
    out_.noise_model = used.words;
  }

  // A slot for each candidate with the chosen weights and, without sigma, one with the
  // guessed weights.
  void make_slots() {
    for (const CandidateSpec& spec : specs_) {
      for (bool guess : {true, false}) {
        if (guess && !speculate_) continue;
        auto slot = std::make_unique<Slot>();
        slot->spec = spec;
        Candidate& c = slot->c;
        c.label = spec.label;
        c.options.model = spec.model;
        c.options.free_psi = spec.free_psi;
        c.options.residual = options_.residual;
        c.options.loss = options_.loss;
        c.options.ceiling = options_.ceiling;
        c.options.threads = 1;  // tasks run side by side instead
        // The comparison itself weighs the lobe against lambert and psi held against free.
        c.options.test_alternatives = false;
        c.options.test_held_ka = true;  // an offset is no candidate of the comparison
        // The data are divided by the scales already: one round at them, for the errors.
        c.options.free_light_scale = options_.free_light_scale;
        c.options.light_scale_rounds = 1;
        c.options.light_scale_held = options_.light_scale_held;
        c.options.interrupted = options_.interrupted;
        if (guess) {
          // A dropped guess stops its fits at once.
          c.options.interrupted = [this] {
            return guess_dropped_.load() || (options_.interrupted && options_.interrupted());
          };
        }
        slot->guess = guess;
        slot->folds.resize(folds_);
        slot->remaining = 1 + folds_;
        (guess ? guess_slots_ : final_slots_).push_back(std::move(slot));
      }
    }
    runner_.candidates = static_cast<int>(final_slots_.size());
  }

  const Dataset& data_of(const Slot* slot) const {
    return slot->guess ? guessed_.weighted : *fitted_;
  }

  // The guess's tasks stop once it is dropped; the others do not start while it stands.
  bool skip(const Slot* slot) const {
    return slot->guess ? guess_dropped_.load() : verdict_ == kKept;
  }

  // The candidate's fit to every sample and then its folds' refits.
  void add_candidate_tasks(Slot* slot) {
    const int rank = cost_rank(slot->spec) * (1 + folds_);
    TaskRunner::Task t;
    t.what = {CompareTask::Kind::kFit, slot->c.label};
    t.rank = rank;
    t.skip = [this, slot] { return skip(slot); };
    t.body = [this, slot] { fit_slot(slot); };
    // After a failed fit its folds have nothing to do.
    t.ended = [this, slot] {
      if (slot->failed) slot->remaining = 1;
      task_ended(slot);
    };
    const int full = runner_.add(std::move(t), slot->guess ? guess_after_ : final_after_);
    for (int f = 0; f < folds_; ++f) {
      TaskRunner::Task ft;
      ft.what = {CompareTask::Kind::kFold, slot->c.label, f};
      ft.rank = rank + 1 + f;
      ft.skip = [this, slot] { return skip(slot) || slot->failed; };
      ft.body = [this, slot, f] { fit_fold(slot, f); };
      ft.ended = [this, slot] { task_ended(slot); };
      runner_.add(std::move(ft), {full});
    }
  }

  void fit_slot(Slot* slot) {
    try {
      slot->c.fit = fitter_(data_of(slot), slot->c.options);
    } catch (const Interrupted&) {
      if (!slot->guess || !guess_dropped_) throw;
      slot->failed = true;  // dropped: nothing of it is kept or said
    } catch (const OutOfMemory&) {
      throw;
    } catch (const Error& e) {
      slot->failed = true;
      slot->error = e.what();
    }
  }

  void fit_fold(Slot* slot, int f) {
    if (slot->fold_failed) return;  // after one failed fold the others change nothing
    try {
      slot->folds[f] = fold_error(data_of(slot), fold_, f, slot->c, options_.warm_folds, fitter_);
    } catch (const Interrupted&) {
      if (!slot->guess || !guess_dropped_) throw;
      return;
    }
    if (!slot->folds[f].ok) slot->fold_failed = true;
  }

  // Called under the runner's lock as each of a slot's tasks ends: after the last one, the
  // held-out error, and the candidate announced (a guessed one once the guess is kept).
  void task_ended(Slot* slot) {
    if (--slot->remaining > 0) return;
    if (!slot->failed) {
      if (!slot->folds.empty()) {
        set_heldout(slot->folds, &slot->c);
      } else {
        slot->c.heldout_rmse = slot->c.heldout_stderr = std::numeric_limits<double>::quiet_NaN();
      }
    }
    if (!slot->guess || verdict_ == kKept) {
      announce(slot);
    } else if (verdict_ == kUndecided) {
      announce_if_kept_.push_back(slot);
    }
  }

  // Under the runner's lock.
  void announce(Slot* slot) {
    ++runner_.candidates_done;
    CompareEvent e;
    if (slot->failed) {
      const FailedCandidate f{slot->c.label, slot->error};
      e.kind = CompareEvent::Kind::kCandidateFailed;
      e.failed = &f;
      runner_.emit(e);
      return;
    }
    e.kind = CompareEvent::Kind::kCandidateDone;
    e.candidate = &slot->c;
    runner_.emit(e);
  }

  FittedCandidates collect() {
    std::vector<std::unique_ptr<Slot>>& slots = verdict_ == kKept ? guess_slots_ : final_slots_;
    for (auto& slot : slots) {
      if (slot->failed) {
        out_.failed.push_back({slot->c.label, slot->error});
      } else {
        slot->c.options.interrupted = options_.interrupted;  // not the guess's hook
        out_.candidates.push_back(std::move(slot->c));
      }
    }
    return std::move(out_);
  }

  const Dataset& data_;
  const std::vector<CandidateSpec>& specs_;
  const CompareOptions& options_;
  const CandidateFitter fitter_;
  const int folds_;              // 0: no held-out error
  const std::vector<int> fold_;  // each sample's fold
  TaskRunner runner_;
  const bool speculate_;   // no sigma in the file: the candidates start with the guessed weights
  NoiseModel guessed_;     // from takagi's noise fit
  NoiseModel best_noise_;  // from the better noise fit, when not takagi's
  std::atomic<bool> guess_dropped_{false};
  Verdict verdict_;
  const Dataset* fitted_ = &data_;              // the chosen weights
  std::vector<int> guess_after_, final_after_;  // the tasks each set of candidates waits for
  std::array<std::optional<FitResult>, 4> noise_fits_;  // kNoiseMembers
  std::array<std::string, 4> noise_errors_;
  std::vector<Slot*> announce_if_kept_;  // guessed candidates done before the verdict
  std::vector<std::unique_ptr<Slot>> guess_slots_, final_slots_;
  FittedCandidates out_;
};

}  // namespace

std::vector<int> fold_of_samples(std::size_t n, int folds, std::uint64_t seed) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  std::vector<int> fold(n);
  for (std::size_t k = 0; k < n; ++k) fold[order[k]] = static_cast<int>(k % folds);
  return fold;
}

FittedCandidates fit_candidates(const Dataset& data, const std::vector<CandidateSpec>& specs,
                                const CompareOptions& options, const CandidateFitter& fitter) {
  CandidateFitter use = fitter;
  if (!use) use = [](const Dataset& d, const FitOptions& o) { return fit(d, o); };
  Schedule schedule(data, specs, options, std::move(use));
  return schedule.run();
}

}  // namespace anisofit
