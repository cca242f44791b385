// Model selection picks the simplest model the evidence supports.
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "fit/selection.h"
#include "samples/synthetic.h"
#include "tests/fit_test_util.h"

namespace anisofit {
namespace {

Design selection_design() {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 2000;
  d.grazing = 100;
  return d;
}

// Rate at which `expected` is selected over `seeds` noisy datasets of `truth`.
double selection_rate(const ModelParams& truth, const std::string& expected, int seeds,
                      std::uint64_t seed0, bool lobe) {
  Noise noise;
  noise.relative = 0.02;
  noise.floor = 0.002;
  std::map<std::string, int> chosen;
  for (int s = 0; s < seeds; ++s) {
    ModelParams t = truth;
    if (!lobe) t.ks = {0.0, 0.0, 0.0};
    const Dataset data = synthesize(t, selection_design(), noise, seed0 + s);
    CompareOptions o;
    o.folds = 0;  // selection is by BIC; held-out errors are tested below
    ++chosen[compare_models(data, o).selected_model];
  }
  std::printf("truth %-10s selected:", expected.c_str());
  for (const auto& [name, count] : chosen) std::printf(" %s %d/%d", name.c_str(), count, seeds);
  std::printf("\n");
  return chosen[expected] / double(seeds);
}

// Property: noisy data from an isotropic surface selects takagi-iso, not the anisotropic
// takagi (which fits at least as well, with more parameters), in at least 95 of 100 seeds.
TEST(FitSelection, IsotropicDataSelectsTakagiIso) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = t.s2 = 0.2, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.3;
  EXPECT_GE(selection_rate(t, "takagi-iso", 100, 100, true), 0.95);
}

// Property: anisotropic T data selects takagi.
TEST(FitSelection, AnisotropicTakagiDataSelectsTakagi) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.08, t.s2 = 0.3, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  EXPECT_GE(selection_rate(t, "takagi", 20, 300, true), 0.95);
}

// Property: O data selects ohira.
TEST(FitSelection, OhiraDataSelectsOhira) {
  ModelParams t = ModelParams::defaults(Lobe::kOhira);
  t.s1 = 0.1, t.s2 = 0.35, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  EXPECT_GE(selection_rate(t, "ohira", 20, 400, true), 0.95);
}

// Property: diffuse-only data selects lambert.
TEST(FitSelection, DiffuseDataSelectsLambert) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.kd[0] = 0.5;
  EXPECT_GE(selection_rate(t, "lambert", 20, 500, false), 0.95);
}

// Property: with folds, every candidate gets a held-out error; on anisotropic data the
// selected takagi has a lower held-out error than takagi-iso, and the reason quotes the
// numbers (a Delta BIC and held-out RMSEs).
TEST(FitSelection, HeldOutErrorsAndReason) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.08, t.s2 = 0.3, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Noise noise;
  noise.relative = 0.02;
  const Dataset data = synthesize(t, selection_design(), noise, 7);
  CompareOptions o;
  o.folds = 5;
  const Selection sel = compare_models(data, o);
  EXPECT_EQ(sel.selected_model, "takagi");
  const Candidate* iso = nullptr;
  for (const Candidate& c : sel.candidates) {
    EXPECT_TRUE(std::isfinite(c.heldout_rmse)) << c.label;
    if (c.label == "takagi-iso") iso = &c;
  }
  ASSERT_NE(iso, nullptr);
  EXPECT_LT(sel.candidates[sel.selected].heldout_rmse, iso->heldout_rmse);
  // Selected on the evidence, weighed against a simpler candidate.
  EXPECT_EQ(sel.verdict.kind, SelectionVerdict::Kind::kSelected);
  EXPECT_GE(sel.verdict.simpler, 0);
}

// The anisotropic T data of the held-out test above (2000 samples unless told, 5 % of them
// same-side grazing, 2 % noise, no sigma).
Dataset takagi_data(std::uint64_t seed, std::size_t count = 2000) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.08, t.s2 = 0.3, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Noise noise;
  noise.relative = 0.02;
  Design d = selection_design();
  d.count = count, d.grazing = count / 20;
  return synthesize(t, d, noise, seed);
}

// The events of one comparison, as the progress callback saw them.
struct Recorded {
  std::vector<CompareEvent> events;     // candidate and failed cleared: valid only in the call
  std::vector<std::string> done;        // label of each kCandidateDone, in order
  std::vector<double> heldout_at_done;  // its heldout_rmse
  std::size_t most_running = 0;
};

Selection compare_recording(const Dataset& data, int threads, Recorded* rec) {
  CompareOptions o;
  o.folds = 5;
  o.threads = threads;
  o.progress = [rec](const CompareEvent& e) {
    rec->most_running = std::max(rec->most_running, e.running.size());
    if (e.kind == CompareEvent::Kind::kCandidateDone) {
      rec->done.push_back(e.candidate->label);
      rec->heldout_at_done.push_back(e.candidate->heldout_rmse);
    }
    if (e.kind == CompareEvent::Kind::kCandidateFailed) rec->done.push_back(e.failed->error);
    rec->events.push_back(e);
    rec->events.back().candidate = nullptr;
    rec->events.back().failed = nullptr;
  };
  return compare_models(data, o);
}

std::string task_name(const CompareTask& t) {
  switch (t.kind) {
    case CompareTask::Kind::kNoise:
      return t.label + " (noise)";
    case CompareTask::Kind::kWeights:
      return t.label + " (weights)";
    case CompareTask::Kind::kFit:
      return t.label;
    case CompareTask::Kind::kFold:
      return t.label + " fold " + std::to_string(t.fold);
  }
  return t.label;
}

// Property: the progress events describe the work as it happens. Every task that starts
// ends; no candidate is fitted before takagi's noise fit and the weights made from it (on T
// data they are the noise model's: nothing is fitted twice), and no fold starts before its
// candidate's fit on every sample has ended (it starts from that solution); each candidate is
// reported done exactly once, after all six of its tasks, with the held-out error it ends up
// with; and never more tasks run at once than there are threads.
TEST(FitSelection, ProgressEventsFollowTheWork) {
  const Dataset data = takagi_data(7);
  Recorded rec;
  const Selection sel = compare_recording(data, 2, &rec);
  EXPECT_NE(sel.noise_model.find("residuals of takagi"), std::string::npos) << sel.noise_model;
  std::set<std::string> started, ended, done;
  std::size_t noise_tasks = 0, done_events = 0;
  for (const CompareEvent& e : rec.events) {
    const std::string name = task_name(e.task);
    switch (e.kind) {
      case CompareEvent::Kind::kStarted:
        EXPECT_TRUE(started.insert(name).second) << name << " started twice";
        if (e.task.kind == CompareTask::Kind::kNoise ||
            e.task.kind == CompareTask::Kind::kWeights) {
          ++noise_tasks;
        } else {
          EXPECT_TRUE(ended.count("takagi (psi free) (noise)") &&
                      ended.count("takagi (psi free) (weights)"))
              << name << " started before takagi's weights";
        }
        if (e.task.kind == CompareTask::Kind::kFold) {
          EXPECT_TRUE(ended.count(e.task.label)) << name << " started before its candidate's fit";
        }
        break;
      case CompareEvent::Kind::kFinished:
        EXPECT_TRUE(started.count(name)) << name << " ended without starting";
        ended.insert(name);
        break;
      case CompareEvent::Kind::kCandidateDone: {
        ASSERT_LT(done_events, rec.done.size());
        const std::string& label = rec.done[done_events++];
        EXPECT_TRUE(done.insert(label).second) << label << " reported twice";
        EXPECT_TRUE(ended.count(label)) << label;
        for (int f = 0; f < 5; ++f) {
          EXPECT_TRUE(ended.count(label + " fold " + std::to_string(f))) << label << " fold " << f;
        }
        // The noise model is known before a candidate is said to be done.
        EXPECT_TRUE(ended.count("ohira (psi free) (noise)")) << label;
        EXPECT_EQ(e.candidates, 6);
        EXPECT_EQ(e.candidates_done, static_cast<int>(done.size()));
        break;
      }
      case CompareEvent::Kind::kCandidateFailed:
        ADD_FAILURE() << "a candidate failed: " << rec.done[done_events++];
        break;
    }
  }
  // takagi's and ohira's fits with psi free, the weights from takagi's, the choice of the two
  EXPECT_EQ(noise_tasks, 4u);
  EXPECT_EQ(started, ended);
  EXPECT_EQ(started.size(), 4u + 6u * 6u);
  EXPECT_EQ(done.size(), sel.candidates.size());
  EXPECT_LE(rec.most_running, 2u);
  EXPECT_EQ(rec.most_running, 2u);  // the two threads were used
  // The held-out error said at kCandidateDone is the one the selection keeps.
  std::multiset<double> kept, said(rec.heldout_at_done.begin(), rec.heldout_at_done.end());
  for (const Candidate& c : sel.candidates) kept.insert(c.heldout_rmse);
  EXPECT_EQ(kept, said);
}

// O data (2000 samples, 2 % noise, no sigma): ohira's noise fit is the better one.
Dataset ohira_data(std::uint64_t seed) {
  ModelParams t = ModelParams::defaults(Lobe::kOhira);
  t.s1 = 0.1, t.s2 = 0.35, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Noise noise;
  noise.relative = 0.02;
  return synthesize(t, selection_design(), noise, seed);
}

// Property: when ohira's noise fit turns out the better one, the candidates fitted meanwhile
// with takagi's weights are dropped and fitted again with the noise model's: on two threads
// (ohira's noise fit held back until a candidate has started with takagi's weights) the
// numbers are those of one thread (where the noise model is known before any candidate
// starts), bit for bit, and each candidate is said to be done once, with the held-out error it
// ends up with.
TEST(FitSelection, CandidatesFittedWithTheWrongWeightsAreFittedAgain) {
  const Dataset data = ohira_data(3);
  Recorded one_rec;
  const Selection one = compare_recording(data, 1, &one_rec);
  EXPECT_NE(one.noise_model.find("residuals of ohira"), std::string::npos) << one.noise_model;

  std::mutex m;
  std::thread::id ohira_noise;
  bool candidate_started = false;
  std::vector<std::string> done;
  std::map<std::string, int> starts;
  CompareOptions o;
  o.folds = 5;
  o.threads = 2;
  o.progress = [&](const CompareEvent& e) {
    std::lock_guard<std::mutex> lock(m);
    if (e.kind == CompareEvent::Kind::kStarted && e.task.kind == CompareTask::Kind::kNoise &&
        e.task.label == "ohira (psi free)")
      ohira_noise = std::this_thread::get_id();
    if (e.kind == CompareEvent::Kind::kStarted && e.task.kind == CompareTask::Kind::kFit) {
      candidate_started = true;
      ++starts[e.task.label];
    }
    if (e.kind == CompareEvent::Kind::kCandidateDone) done.push_back(e.candidate->label);
  };
  // Asked at every iteration of every fit: ohira's noise fit waits (up to 10 s) for a
  // candidate to start.
  o.interrupted = [&] {
    for (int i = 0; i < 1000; ++i) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (candidate_started || std::this_thread::get_id() != ohira_noise) return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  const Selection two = compare_models(data, o);
  EXPECT_EQ(one.noise_model, two.noise_model);
  EXPECT_EQ(one.noise_floor, two.noise_floor);
  EXPECT_EQ(one.verdict, two.verdict);
  ASSERT_EQ(one.candidates.size(), 6u);
  ASSERT_EQ(two.candidates.size(), 6u);
  std::multiset<std::string> labels;
  for (std::size_t i = 0; i < one.candidates.size(); ++i) {
    const Candidate &a = one.candidates[i], &b = two.candidates[i];
    EXPECT_EQ(a.fit.cost, b.fit.cost) << a.label;
    EXPECT_EQ(a.fit.params.full_vector(), b.fit.params.full_vector()) << a.label;
    EXPECT_EQ(a.heldout_rmse, b.heldout_rmse) << a.label;
    labels.insert(a.label);
  }
  EXPECT_EQ(std::multiset<std::string>(done.begin(), done.end()), labels);
  EXPECT_EQ(std::multiset<std::string>(one_rec.done.begin(), one_rec.done.end()), labels);
  // A candidate started with takagi's weights, then again with ohira's.
  int twice = 0;
  for (const auto& [label, n] : starts) twice += n == 2;
  EXPECT_GE(twice, 1);
}

// Property: a candidate is reported as soon as it is done, not when the comparison ends: on
// one thread the first candidate is done before the tasks of the last ones have started.
TEST(FitSelection, CandidatesAreReportedAsTheyFinish) {
  Recorded rec;
  compare_recording(takagi_data(7), 1, &rec);
  std::size_t first_done = 0, last_start = 0;
  for (std::size_t i = 0; i < rec.events.size(); ++i) {
    if (rec.events[i].kind == CompareEvent::Kind::kCandidateDone && first_done == 0) first_done = i;
    if (rec.events[i].kind == CompareEvent::Kind::kStarted) last_start = i;
  }
  ASSERT_GT(first_done, 0u);
  EXPECT_LT(first_done, last_start);
  EXPECT_EQ(rec.most_running, 1u);
}

// Threads of this process now (Linux).
std::size_t process_threads() {
  std::size_t n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (const dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

// Property: a comparison on N threads uses N threads in all: the fits run side by side, each
// on one thread, and start no threads of their own (Ceres's included). Counted at every
// event, while the other thread is in the middle of a fit.
TEST(FitSelection, UsesNoMoreThreadsThanAskedFor) {
  const Dataset data = takagi_data(9);
  const std::size_t before = process_threads();  // this one and the pool's idle workers
  std::size_t most = 0;
  CompareOptions o;
  o.folds = 5;
  o.threads = 2;
  o.progress = [&](const CompareEvent&) { most = std::max(most, process_threads()); };
  compare_models(data, o);
  EXPECT_LE(most, std::max<std::size_t>(before, 2));
}

// Property: the numbers do not depend on the thread count: candidates and folds fitted on one
// thread or side by side on two give the same parameters, costs, BICs and held-out errors, bit
// for bit. (20000 samples: enough that a fit's own thread count would change how it splits
// the samples into blocks, and so its rounding.)
TEST(FitSelection, SameNumbersOnOneAndTwoThreads) {
  const Dataset data = takagi_data(11, 20000);
  CompareOptions o;
  o.folds = 5;
  o.threads = 1;
  const Selection one = compare_models(data, o);
  o.threads = 2;
  const Selection two = compare_models(data, o);
  ASSERT_EQ(one.candidates.size(), two.candidates.size());
  EXPECT_EQ(one.selected, two.selected);
  EXPECT_EQ(one.verdict, two.verdict);
  EXPECT_EQ(one.noise_floor, two.noise_floor);
  EXPECT_EQ(one.noise_relative, two.noise_relative);
  for (std::size_t i = 0; i < one.candidates.size(); ++i) {
    const Candidate &a = one.candidates[i], &b = two.candidates[i];
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.fit.cost, b.fit.cost) << a.label;
    EXPECT_EQ(a.fit.bic, b.fit.bic) << a.label;
    EXPECT_EQ(a.fit.params.full_vector(), b.fit.params.full_vector()) << a.label;
    EXPECT_EQ(a.heldout_rmse, b.heldout_rmse) << a.label;
    EXPECT_EQ(a.heldout_stderr, b.heldout_stderr) << a.label;
  }
}

// Property: starting each fold's refit from the candidate's solution on every sample instead
// of its own grid search does not change the held-out errors where the fold's minimum is
// unique: lambert (linear) and the takagi family on T data, whose two starts reach the same
// minimum to the solver's tolerances (at 1600 samples a fold is polished by Levenberg-Marquardt
// to a relative cost change of 1e-15, which leaves the parameters within about 1e-6 of a
// standard error of the minimum), so that the held-out RMSEs agree to 1e-7 of their value
// (they agree to about 2e-9 here). Model O is left out: on T data it has two
// mirror minima (psi near +13 and -16 degrees here), and a grid search on a fold may pick the
// other one than the full fit did, while the warm start keeps the fold in the full fit's.
TEST(FitSelection, WarmFoldsGiveTheHeldOutErrorsOfColdOnes) {
  const Dataset data = takagi_data(7);
  CompareOptions o;
  o.folds = 5;
  const Selection warm = compare_models(data, o);
  o.warm_folds = false;
  const Selection cold = compare_models(data, o);
  ASSERT_EQ(warm.candidates.size(), cold.candidates.size());
  int compared = 0;
  for (std::size_t i = 0; i < warm.candidates.size(); ++i) {
    const Candidate &w = warm.candidates[i], &c = cold.candidates[i];
    ASSERT_EQ(w.label, c.label);
    std::printf("%-18s held-out RMSE warm %.12g cold %.12g (stderr %.3g)\n", w.label.c_str(),
                w.heldout_rmse, c.heldout_rmse, c.heldout_stderr);
    ASSERT_TRUE(std::isfinite(w.heldout_rmse) && std::isfinite(c.heldout_rmse)) << w.label;
    if (w.options.model == FamilyMember::kOhira) continue;
    EXPECT_NEAR(w.heldout_rmse, c.heldout_rmse, 1e-7 * c.heldout_rmse) << w.label;
    EXPECT_NEAR(w.heldout_stderr, c.heldout_stderr, 1e-6 * c.heldout_stderr) << w.label;
    ++compared;
  }
  EXPECT_EQ(compared, 4);
}

// Property: an interruption while the folds are refitted ends the comparison with
// Interrupted; it is not taken for a fold that failed (which would leave the held-out error
// unknown and go on). Asked once every candidate is fitted, so that only folds can see it.
TEST(FitSelection, InterruptionDuringTheFoldsEndsTheComparison) {
  const Dataset data = takagi_data(7);
  std::atomic<bool> stop{false};
  int fitted = 0;
  CompareOptions o;
  o.folds = 5;
  o.threads = 2;
  o.interrupted = [&] { return stop.load(); };
  o.progress = [&](const CompareEvent& e) {
    if (e.kind == CompareEvent::Kind::kFinished && e.task.kind == CompareTask::Kind::kFit) ++fitted;
    if (e.kind == CompareEvent::Kind::kStarted && e.task.kind == CompareTask::Kind::kFold &&
        fitted == 6)
      stop = true;
  };
  EXPECT_THROW(compare_models(data, o), Interrupted);
  EXPECT_TRUE(stop);
}

// Folds the samples cannot make are refused before anything is fitted: 1 (it holds nothing
// out), a negative count, more folds than samples (each fold needs one; 10^6 folds of a few
// hundred samples were 10^6 refits, for hours). As many folds as samples is a comparison.
TEST(FitSelection, FoldsAreRefusedUnlessEachCanHoldASample) {
  EXPECT_NO_THROW(validate_folds(0, 1));
  EXPECT_NO_THROW(validate_folds(5, 5));
  const auto refusal = [](int folds, std::size_t samples) {
    try {
      validate_folds(folds, samples);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal(1, 100),
            "folds: 1 holds nothing out: give 0 (no held-out error) or at least 2");
  EXPECT_EQ(refusal(-3, 100), "folds: -3 must be 0 (no held-out error) or at least 2");
  EXPECT_EQ(refusal(101, 100),
            "folds: 101 is more than the 100 samples: each fold needs at least one sample");

  const Dataset data = takagi_data(1, 300);
  CompareOptions o;
  o.folds = 1000000;
  int events = 0;
  o.progress = [&](const CompareEvent&) { ++events; };
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(compare_models(data, o), Error);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(events, 0);
}

}  // namespace
}  // namespace anisofit

namespace anisofit {
namespace {

// Property: data whose parametrisation is isotropic, compared without a member list, are
// fitted by lambert and takagi-iso only, and the selection says why; a member list given
// explicitly is fitted as given. Every front end goes through plan_candidates, so this holds
// for the command line and Python alike.
TEST(FitSelection, IsotropicDataAreOfferedOnlyTheIsotropicMembers) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = t.s2 = 0.2, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Design d = selection_design();
  d.count = 400;
  Noise noise;
  noise.relative = 0.02;
  Dataset data = synthesize(t, d, noise, 11);
  data.isotropic = true;
  CompareOptions o;
  o.folds = 0;
  const CandidatePlan plan = plan_candidates(data, o);
  ASSERT_EQ(plan.candidates.size(), 2u);
  EXPECT_EQ(plan.candidates[0].label, "lambert");
  EXPECT_EQ(plan.candidates[1].label, "takagi-iso");
  ASSERT_EQ(plan.notes.size(), 1u);
  const Selection sel = compare_models(data, o);
  ASSERT_EQ(sel.candidates.size(), 2u);
  EXPECT_EQ(sel.candidates[1].label, "takagi-iso");
  EXPECT_EQ(sel.notes, plan.notes);
  o.members = {FamilyMember::kLambert, FamilyMember::kTakagi};
  EXPECT_EQ(plan_candidates(data, o).candidates.size(), 3u);  // takagi with psi held and free
  EXPECT_TRUE(plan_candidates(data, o).notes.empty());
}

}  // namespace
}  // namespace anisofit
