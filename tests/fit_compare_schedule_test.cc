// The fits of a comparison (fit/compare_schedule.h), watched through the fitter they go
// through: which fits run, on which weights, after which, and what a failed one leaves.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/error.h"
#include "fit/compare_schedule.h"
#include "fit/solver.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

constexpr std::size_t kSamples = 400;

Dataset samples(Lobe lobe, bool sigma, std::uint64_t seed) {
  ModelParams t = ModelParams::defaults(lobe);
  t.s1 = 0.1, t.s2 = 0.35, t.s3 = 1.0, t.ks[0] = 1.0, t.kd[0] = 0.1;
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = kSamples;
  d.grazing = 40;
  Noise noise;
  noise.relative = 0.02;
  noise.record_sigma = sigma;
  return synthesize(t, d, noise, seed);
}

// One call of the fitter.
struct Call {
  std::string label;  // candidate_label of the options
  bool fold = false;  // on fewer samples than the data: a fold's refit
  bool weighted = false;
  double sigma0 = 0.0;  // the first sample's sigma: which weights
  bool noise = false;   // a noise-model fit (unweighted, essentials only, psi free)
};

// A fitter that logs every call (start and end) and fails the candidates named in `fail`.
struct Watch {
  std::mutex m;
  std::vector<std::string> order;  // "start L", "end L", "start L fold", ...
  std::vector<Call> calls;
  std::map<double, Dataset> weights;  // sigma0 -> the weighted data of that set of weights
  std::vector<std::string> fail;

  CandidateFitter fitter() {
    return [this](const Dataset& d, const FitOptions& o) {
      Call c;
      c.label = candidate_label(o.model, o.free_psi);
      c.fold = d.size() < kSamples;
      c.weighted = d.has_sigma;
      c.sigma0 = d.has_sigma ? d.sigma[0][0] : 0.0;
      c.noise = !d.has_sigma && o.essentials_only;
      const std::string name = c.label + (c.fold ? " fold" : "");
      {
        std::lock_guard<std::mutex> lock(m);
        calls.push_back(c);
        order.push_back("start " + name);
        if (d.has_sigma && !c.fold && !weights.count(c.sigma0)) weights.emplace(c.sigma0, d);
      }
      for (const std::string& f : fail) {
        if (f == c.label && !c.noise) throw Error("refused by the test");
      }
      FitResult r = fit(d, o);
      std::lock_guard<std::mutex> lock(m);
      order.push_back("end " + name);
      return r;
    };
  }
  int count(const std::string& label, bool fold) {
    int n = 0;
    for (const Call& c : calls) n += c.label == label && c.fold == fold && !c.noise;
    return n;
  }
};

CompareOptions two_folds(int threads) {
  CompareOptions o;
  o.folds = 2;
  o.threads = threads;
  return o;
}

// Property: with sigma in the file, every candidate is fitted once to every sample and once
// for each fold, nothing else is fitted, and each fold's refit starts after its candidate's
// fit to every sample has ended (on two threads).
TEST(CompareSchedule, WithSigmaEachCandidateOnceAndEachFoldOnceAfterIt) {
  const Dataset data = samples(Lobe::kTakagi, true, 3);
  const CompareOptions o = two_folds(2);
  const std::vector<CandidateSpec> specs = comparison_candidates(o);
  Watch w;
  const FittedCandidates out = fit_candidates(data, specs, o, w.fitter());
  ASSERT_EQ(out.candidates.size(), specs.size());
  EXPECT_EQ(out.noise_model, "sigma from the file");
  EXPECT_EQ(w.calls.size(), specs.size() * 3);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(out.candidates[i].label, specs[i].label);  // in the order of the specs
    EXPECT_EQ(w.count(specs[i].label, false), 1) << specs[i].label;
    EXPECT_EQ(w.count(specs[i].label, true), 2) << specs[i].label;
    EXPECT_TRUE(std::isfinite(out.candidates[i].heldout_rmse)) << specs[i].label;
    int full_end = -1;
    for (std::size_t k = 0; k < w.order.size(); ++k) {
      if (w.order[k] == "end " + specs[i].label) full_end = static_cast<int>(k);
      if (w.order[k] == "start " + specs[i].label + " fold") {
        EXPECT_GE(full_end, 0) << specs[i].label << " fold started before its fit ended";
      }
    }
  }
}

// Property: without sigma, on T data (takagi's noise fit at least as good as ohira's), the
// candidates fitted with takagi's weights are kept: each candidate is fitted once to every
// sample, with takagi's weights, and the noise model says so.
TEST(CompareSchedule, AKeptGuessFitsEachCandidateOnce) {
  const Dataset data = samples(Lobe::kTakagi, false, 4);
  CompareOptions o = two_folds(2);
  o.folds = 0;
  const std::vector<CandidateSpec> specs = comparison_candidates(o);
  Watch w;
  const FittedCandidates out = fit_candidates(data, specs, o, w.fitter());
  ASSERT_EQ(out.candidates.size(), specs.size());
  EXPECT_NE(out.noise_model.find("residuals of takagi (psi free)"), std::string::npos)
      << out.noise_model;
  int noise = 0;
  for (const Call& c : w.calls) noise += c.noise;
  EXPECT_EQ(noise, 2);  // takagi and ohira with psi free
  for (const CandidateSpec& s : specs) EXPECT_EQ(w.count(s.label, false), 1) << s.label;
  EXPECT_EQ(w.weights.size(), 1u);  // one set of weights used
}

// Property: without sigma, on O data (ohira's noise fit the better), the candidates are given
// ohira's weights: every kept result is the fit of its candidate to the data with those
// weights (the same cost as a fit made here), whatever was fitted with takagi's meanwhile.
TEST(CompareSchedule, ADroppedGuessRefitsWithTheBetterWeights) {
  const Dataset data = samples(Lobe::kOhira, false, 5);
  CompareOptions o = two_folds(2);
  o.folds = 0;
  const std::vector<CandidateSpec> specs = comparison_candidates(o);
  Watch w;
  const FittedCandidates out = fit_candidates(data, specs, o, w.fitter());
  ASSERT_EQ(out.candidates.size(), specs.size());
  ASSERT_NE(out.noise_model.find("residuals of ohira (psi free)"), std::string::npos)
      << out.noise_model;
  // The weights the kept candidates were fitted with: the last set seen.
  double ohira_sigma0 = 0.0;
  for (const Call& c : w.calls) {
    if (!c.noise && !c.fold) ohira_sigma0 = c.sigma0;
  }
  ASSERT_TRUE(w.weights.count(ohira_sigma0));
  const Dataset& weighted = w.weights.at(ohira_sigma0);
  for (const Candidate& c : out.candidates) {
    const FitResult direct = fit(weighted, c.options);
    EXPECT_EQ(c.fit.cost, direct.cost) << c.label;
  }
}

// Property: a candidate whose fit fails is reported with its message and no fold of it is
// refitted; the others are fitted as usual.
TEST(CompareSchedule, AFailedCandidateIsReportedAndItsFoldsAreNotRun) {
  const Dataset data = samples(Lobe::kTakagi, true, 6);
  const CompareOptions o = two_folds(1);
  const std::vector<CandidateSpec> specs = comparison_candidates(o);
  Watch w;
  w.fail = {"ohira"};
  const FittedCandidates out = fit_candidates(data, specs, o, w.fitter());
  ASSERT_EQ(out.failed.size(), 1u);
  EXPECT_EQ(out.failed[0].label, "ohira");
  EXPECT_EQ(out.failed[0].error, "refused by the test");
  EXPECT_EQ(out.candidates.size(), specs.size() - 1);
  EXPECT_EQ(w.count("ohira", true), 0);
  EXPECT_EQ(w.count("ohira (psi free)", true), 2);
}

// Property: the numbers do not depend on the thread count.
TEST(CompareSchedule, TheSameNumbersOnOneThreadAndOnTwo) {
  const Dataset data = samples(Lobe::kOhira, false, 7);
  const CompareOptions one = two_folds(1), two = two_folds(2);
  const std::vector<CandidateSpec> specs = comparison_candidates(one);
  const FittedCandidates a = fit_candidates(data, specs, one);
  const FittedCandidates b = fit_candidates(data, specs, two);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  EXPECT_EQ(a.noise_model, b.noise_model);
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].fit.cost, b.candidates[i].fit.cost) << a.candidates[i].label;
    EXPECT_EQ(a.candidates[i].heldout_rmse, b.candidates[i].heldout_rmse) << a.candidates[i].label;
  }
}

}  // namespace
}  // namespace anisofit
