#include "fit/selection.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <random>

#include "core/error.h"
#include "core/format.h"
#include "core/parallel.h"
#include "core/warning.h"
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

// A fold's share of the held-out error: the squared errors of its samples under the refit
// without them, and their count. !ok when the refit failed.
struct FoldError {
  double se = 0.0;
  std::size_t n = 0;
  bool ok = false;
};

FoldError fold_error(const Dataset& data, const std::vector<int>& fold, int f, const Candidate& c,
                     bool warm) {
  std::vector<std::size_t> train, test;
  for (std::size_t i = 0; i < data.size(); ++i) (fold[i] == f ? test : train).push_back(i);
  const Dataset train_set = data.subset(train), test_set = data.subset(test);
  FitOptions o = c.options;
  if (warm) o.init = init_from(c.fit, c.options);
  o.test_alternatives = false;  // only the parameters are used
  o.essentials_only = true;
  FitResult r;
  try {
    r = fit(train_set, o);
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
      const double d = pred[ch][i] - test_set.intensity(i, ch);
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

// Tasks and the threads that run them. A task is ready once every task it waits for has
// ended; a free thread takes the ready task of lowest rank. The threads are parts of one
// parallel_for, so a call from inside another parallel_for runs every task on the calling
// thread. The first exception a task (or the progress callback) throws stops the handing out
// of tasks and is rethrown by run() once the running ones have ended.
class TaskRunner {
 public:
  struct Task {
    CompareTask what;
    int rank = 0;
    std::function<void()> body;
    // Called under the runner's lock once the body has returned, before any task waiting for
    // this one can start; may report events through emit().
    std::function<void()> ended;
    // Asked under the runner's lock when the task is ready: true ends it at once, without
    // running its body or `ended` and without events.
    std::function<bool()> skip;
    std::vector<int> dependents;
    int waiting = 0;
    bool started = false;
  };

  // `interrupted` (may be empty) is also asked, every 50 ms, by a thread that waits for a task
  // to become ready: on a thread that waits, as on one that fits, a request to stop is seen
  // at once (the Python module's hook reads signals on the calling thread only).
  TaskRunner(const std::function<void(const CompareEvent&)>& progress,
             const std::function<bool()>& interrupted)
      : progress_(progress), interrupted_(interrupted) {}

  // `after`: tasks this one waits for (already added).
  int add(Task task, const std::vector<int>& after = {}) {
    const int id = static_cast<int>(tasks_.size());
    task.waiting = static_cast<int>(after.size());
    for (int a : after) tasks_[a].dependents.push_back(id);
    tasks_.push_back(std::move(task));
    return id;
  }

  // Reports an event with the current running tasks and counts (under the lock).
  void emit(CompareEvent e) {
    if (!progress_) return;
    e.running.clear();
    for (int id : running_) e.running.push_back(tasks_[id].what);
    e.candidates = candidates;
    e.candidates_done = candidates_done;
    e.folds = folds;
    try {
      progress_(e);
    } catch (...) {
      fail(std::current_exception());
    }
  }

  void run(int threads) {
    if (threads <= 0) threads = hardware_threads();
    threads = std::max(1, std::min<int>(threads, static_cast<int>(tasks_.size())));
    parallel_for(threads, threads, [&](int) { work(); });
    if (error_) std::rethrow_exception(error_);
  }

  int candidates = 0, candidates_done = 0, folds = 0;  // for the events

 private:
  void fail(std::exception_ptr e) {
    if (!error_) error_ = e;
  }

  static CompareEvent task_event(CompareEvent::Kind kind, const CompareTask& task) {
    CompareEvent e;
    e.kind = kind;
    e.task = task;
    return e;
  }

  int next_ready() const {
    int best = -1;
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      const Task& t = tasks_[i];
      if (t.started || t.waiting > 0) continue;
      if (best < 0 || t.rank < tasks_[best].rank) best = static_cast<int>(i);
    }
    return best;
  }

  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      const int id = error_ ? -1 : next_ready();
      if (id < 0) {
        if (running_.empty()) return;  // every task has ended, or none more will start
        if (!interrupted_) {
          wake_.wait(lock);
          continue;
        }
        wake_.wait_for(lock, std::chrono::milliseconds(50));
        lock.unlock();
        const bool stop = interrupted_();
        lock.lock();
        if (stop) fail(std::make_exception_ptr(Interrupted()));
        continue;
      }
      Task& t = tasks_[id];
      t.started = true;
      if (t.skip && t.skip()) {
        for (int d : t.dependents) --tasks_[d].waiting;
        continue;
      }
      running_.push_back(id);
      emit(task_event(CompareEvent::Kind::kStarted, t.what));
      lock.unlock();
      std::exception_ptr error;
      try {
        t.body();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      running_.erase(std::find(running_.begin(), running_.end(), id));
      emit(task_event(CompareEvent::Kind::kFinished, t.what));
      if (error) {
        fail(error);
      } else {
        if (t.ended) t.ended();
        for (int d : t.dependents) --tasks_[d].waiting;
      }
      wake_.notify_all();
    }
  }

  const std::function<void(const CompareEvent&)>& progress_;
  const std::function<bool()>& interrupted_;
  std::vector<Task> tasks_;
  std::vector<int> running_;  // oldest first
  std::exception_ptr error_;
  std::mutex mutex_;
  std::condition_variable wake_;
};

std::string heldout_text(const Candidate& c) {
  if (std::isnan(c.heldout_rmse)) return "";
  return num(c.heldout_rmse);
}

// sigma_I^2 = s0^2 + (s1 I)^2 by non-negative least squares of e^2 on (1, I^2), with I the
// model intensity of the best flexible fit and e its residual (the caller corrects for the
// degrees of freedom the fit took). Returns false when every residual is 0: there is no noise
// to estimate, and s0 is only the floor that keeps the weights finite.
using Predictions = std::array<std::vector<double>, kMaxChannels>;

bool estimate_noise(const Dataset& data, const Predictions& pred, double* s0, double* s1) {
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

}  // namespace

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

Selection compare_models(const Dataset& data, const CompareOptions& options) {
  validate_folds(options.folds, data.size());
  const auto t0 = std::chrono::steady_clock::now();
  Selection sel;
  const bool with_folds = options.folds >= 2;
  const std::vector<int> fold =
      with_folds ? fold_of_samples(data.size(), options.folds, options.seed) : std::vector<int>();

  TaskRunner runner(options.progress, options.interrupted);
  runner.folds = with_folds ? options.folds : 0;

  // The weights the candidates are fitted with: the file's sigma, or the noise model, which
  // is estimated from the residuals of the most flexible candidates (psi free; they carry the
  // fewest lack-of-fit residuals), without weights, whichever of takagi and ohira fits better.
  // A member that cannot be fitted is skipped here; the candidates below report it.
  //
  // The noise model waits for both fits, and ohira's takes longest. Meanwhile the candidates
  // are fitted, speculatively, with the weights of takagi's fit, which is usually the better
  // one: once both are known, either those results are kept (takagi fits at least as well)
  // or the speculative tasks stop and the candidates are fitted again with the right weights.
  // Every task's result depends on its weights alone, so the numbers are the same either way.
  struct NoiseModel {
    Dataset weighted;
    double floor = 0.0, relative = 0.0;
    std::string words;
  };
  auto noise_model = [&](const FitResult& best) {
    NoiseModel nm;
    const Predictions pred = predict(data, best.model, best.params);
    const bool estimated = estimate_noise(data, pred, &nm.floor, &nm.relative);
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
               candidate_label(best.model, true) + " as sigma_I = sqrt(" + num(nm.floor) +
               "^2 + (" + num(nm.relative) + " I)^2), and used as weights by every model";
    return nm;
  };
  const bool speculate = !data.has_sigma;
  NoiseModel guessed, best_noise;  // from takagi's fit; from the best fit, when not takagi's
  std::atomic<bool> guess_dropped{false};
  int verdict = speculate ? 0 : 2;  // 0 undecided, 1 guess kept, 2 guess dropped (runner lock)
  const Dataset* fitted = &data;
  std::vector<int> guess_after, final_after;  // the tasks each set of candidates waits for
  std::vector<std::optional<FitResult>> noise_fits(4);  // takagi, ohira, takagi-iso, lambert
  std::vector<std::string> noise_errors(4);
  const std::array<FamilyMember, 4> noise_members = {FamilyMember::kTakagi, FamilyMember::kOhira,
                                                     FamilyMember::kTakagiIso,
                                                     FamilyMember::kLambert};
  auto noise_fit = [&](std::size_t k) {
    FitOptions o;
    o.model = noise_members[k];
    o.free_psi = member_is_anisotropic(o.model);
    o.threads = 1;
    o.test_alternatives = false;  // only the residuals are used
    o.essentials_only = true;
    o.interrupted = options.interrupted;
    try {
      noise_fits[k] = fit(data, o);
    } catch (const Interrupted&) {
      throw;
    } catch (const OutOfMemory&) {
      throw;
    } catch (const Error& e) {
      noise_errors[k] = std::string(member_name(o.model)) + ": " + e.what();
    }
  };
  // Candidates whose end (done or failed) waits for the verdict on the guess.
  std::vector<std::function<void()>> announce_if_kept;
  if (data.has_sigma) {
    sel.noise_model = "sigma from the file";
  } else {
    int fit_ids[2];
    for (std::size_t k = 0; k < 2; ++k) {
      TaskRunner::Task t;
      t.what = {CompareTask::Kind::kNoise, candidate_label(noise_members[k], true)};
      t.rank = k == 1 ? -3 : -2;  // ohira first: it takes longest
      t.body = [&, k] { noise_fit(k); };
      fit_ids[k] = runner.add(std::move(t));
    }
    TaskRunner::Task guess;
    guess.what = {CompareTask::Kind::kWeights, candidate_label(noise_members[0], true)};
    guess.rank = -1;
    guess.body = [&] {
      if (noise_fits[0]) {
        guessed = noise_model(*noise_fits[0]);
      } else {
        guess_dropped = true;
      }
    };
    const int guess_id = runner.add(std::move(guess), {fit_ids[0]});
    TaskRunner::Task verdict_task;
    verdict_task.what = {CompareTask::Kind::kWeights, "the better of the two"};
    verdict_task.rank = -1;
    verdict_task.body = [&] {
      const bool keep =
          noise_fits[0] && !(noise_fits[1] && noise_fits[1]->cost < noise_fits[0]->cost);
      if (!keep) {
        guess_dropped = true;
        // Without an anisotropic fit, the isotropic members in turn, as the simplest
        // fallbacks.
        if (!noise_fits[0] && !noise_fits[1]) noise_fit(2);
        if (!noise_fits[0] && !noise_fits[1] && !noise_fits[2]) noise_fit(3);
        const FitResult* best = nullptr;
        std::string errors;
        for (std::size_t k = 0; k < noise_fits.size(); ++k) {
          if (noise_fits[k] && (!best || noise_fits[k]->cost < best->cost)) best = &*noise_fits[k];
          if (!noise_errors[k].empty())
            errors += std::string(errors.empty() ? "" : "; ") + noise_errors[k];
        }
        if (!best)
          throw Error("no model of the family could be fitted to " + data.source + ": " + errors);
        best_noise = noise_model(*best);
        fitted = &best_noise.weighted;
      }
      const NoiseModel& used = keep ? guessed : best_noise;
      sel.noise_floor = used.floor, sel.noise_relative = used.relative;
      sel.noise_model = used.words;
    };
    verdict_task.ended = [&] {
      verdict = guess_dropped ? 2 : 1;
      if (verdict == 1) {
        for (const auto& announce : announce_if_kept) announce();
      }
      announce_if_kept.clear();
    };
    const int verdict_id = runner.add(std::move(verdict_task), {fit_ids[0], fit_ids[1], guess_id});
    guess_after = {guess_id};
    final_after = {verdict_id};
  }

  // The candidates, in the order of the family, once with the guessed weights (without sigma)
  // and once with the chosen ones; slots filled by the tasks.
  struct Slot {
    Candidate c;
    bool guess = false;  // fitted with the guessed weights
    bool failed = false;
    std::string error;
    std::vector<FoldError> folds;
    std::atomic<bool> fold_failed{false};
    int remaining = 0;  // its tasks not yet ended
  };
  std::vector<std::unique_ptr<Slot>> guess_slots, final_slots;
  for (const CandidateSpec& spec : comparison_candidates(options)) {
    for (bool guess : {true, false}) {
      if (guess && !speculate) continue;
      auto slot = std::make_unique<Slot>();
      Candidate& c = slot->c;
      c.label = spec.label;
      c.options.model = spec.model;
      c.options.free_psi = spec.free_psi;
      c.options.residual = options.residual;
      c.options.loss = options.loss;
      c.options.threads = 1;  // tasks run side by side instead
      // The comparison itself weighs the lobe against lambert and psi held against free.
      c.options.test_alternatives = false;
      c.options.interrupted = options.interrupted;
      if (guess) {
        // A dropped guess stops its fits at once.
        c.options.interrupted = [&guess_dropped, &options] {
          return guess_dropped.load() || (options.interrupted && options.interrupted());
        };
      }
      slot->guess = guess;
      slot->folds.resize(with_folds ? options.folds : 0);
      slot->remaining = 1 + (with_folds ? options.folds : 0);
      (guess ? guess_slots : final_slots).push_back(std::move(slot));
    }
  }
  runner.candidates = static_cast<int>(final_slots.size());

  // Each candidate, and each of its folds once it is fitted. The longest work goes first
  // (ohira's fits take the most iterations, lambert's the fewest), so that the last tasks to
  // run are short ones.
  auto cost_rank = [](const Candidate& c) {
    switch (c.options.model) {
      case FamilyMember::kOhira:
        return c.options.free_psi ? 0 : 1;
      case FamilyMember::kTakagiIso:
        return 2;
      case FamilyMember::kTakagi:
        return c.options.free_psi ? 3 : 4;
      case FamilyMember::kLambert:
        return 5;
    }
    return 5;
  };
  // Called under the runner's lock once a slot's last task has ended.
  auto announce = [&runner](Slot* slot) {
    ++runner.candidates_done;
    CompareEvent e;
    if (slot->failed) {
      const FailedCandidate f{slot->c.label, slot->error};
      e.kind = CompareEvent::Kind::kCandidateFailed;
      e.failed = &f;
      runner.emit(e);
      return;
    }
    e.kind = CompareEvent::Kind::kCandidateDone;
    e.candidate = &slot->c;
    runner.emit(e);
  };
  for (auto* set : {&guess_slots, &final_slots}) {
    for (auto& owned : *set) {
      Slot* slot = owned.get();
      // The guess's tasks stop once it is dropped; the others do not start while it stands.
      auto skip = [&, slot] { return slot->guess ? guess_dropped.load() : verdict == 1; };
      auto done = [&, slot] {
        if (--slot->remaining > 0) return;
        if (!slot->failed) {
          if (!slot->folds.empty()) {
            set_heldout(slot->folds, &slot->c);
          } else {
            slot->c.heldout_rmse = slot->c.heldout_stderr =
                std::numeric_limits<double>::quiet_NaN();
          }
        }
        if (!slot->guess) {
          announce(slot);
        } else if (verdict == 1) {
          announce(slot);
        } else if (verdict == 0) {
          announce_if_kept.push_back([&announce, slot] { announce(slot); });
        }
      };
      auto data_of = [&, slot]() -> const Dataset& {
        return slot->guess ? guessed.weighted : *fitted;
      };
      const int rank = cost_rank(slot->c) * (1 + runner.folds);
      TaskRunner::Task t;
      t.what = {CompareTask::Kind::kFit, slot->c.label};
      t.rank = rank;
      t.skip = skip;
      t.body = [&, slot, data_of] {
        try {
          slot->c.fit = fit(data_of(), slot->c.options);
        } catch (const Interrupted&) {
          if (!slot->guess || !guess_dropped) throw;
          slot->failed = true;  // dropped: nothing of it is kept or said
        } catch (const OutOfMemory&) {
          throw;
        } catch (const Error& e) {
          slot->failed = true;
          slot->error = e.what();
        }
      };
      // After a failed fit its folds have nothing to do.
      t.ended = [slot, done] {
        if (slot->failed) slot->remaining = 1;
        done();
      };
      const int full = runner.add(std::move(t), slot->guess ? guess_after : final_after);
      for (int f = 0; f < runner.folds; ++f) {
        TaskRunner::Task ft;
        ft.what = {CompareTask::Kind::kFold, slot->c.label, f};
        ft.rank = rank + 1 + f;
        ft.skip = [slot, skip] { return skip() || slot->failed; };
        ft.body = [&, slot, f, data_of] {
          // After one failed fold the others change nothing.
          if (slot->fold_failed) return;
          try {
            slot->folds[f] = fold_error(data_of(), fold, f, slot->c, options.warm_folds);
          } catch (const Interrupted&) {
            if (!slot->guess || !guess_dropped) throw;
            return;
          }
          if (!slot->folds[f].ok) slot->fold_failed = true;
        };
        ft.ended = done;
        runner.add(std::move(ft), {full});
      }
    }
  }
  runner.run(options.threads);
  std::vector<std::unique_ptr<Slot>>& slots = verdict == 1 ? guess_slots : final_slots;

  for (auto& slot : slots) {
    if (slot->failed) {
      sel.failed.push_back({slot->c.label, slot->error});
    } else {
      slot->c.options.interrupted = options.interrupted;  // not the guess's hook
      sel.candidates.push_back(std::move(slot->c));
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
  double best_bic = std::numeric_limits<double>::infinity();
  for (const Candidate& c : sel.candidates) best_bic = std::min(best_bic, c.fit.bic);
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
  // The model the evidence supports is zero everywhere: the data hold nothing to select a
  // model by. Say so rather than name a model (the index stays, for display only).
  for (const Warning& w : s.fit.warnings) {
    if (w.code != WarningCode::kNoSignal) continue;
    std::string zero;
    for (const std::string& name : w.names("parameters")) zero += (zero.empty() ? "" : ", ") + name;
    sel.selected_model.clear();
    sel.reason =
        "no model is selected: the data hold no signal any model can fit; the simplest model "
        "the evidence supports, " +
        s.label + ", is zero everywhere (" + zero +
        " at 0), as for values that are zero, negative or noise around zero";
    sel.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sel;
  }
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
