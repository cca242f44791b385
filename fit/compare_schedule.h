// The fits of a comparison (fit/selection.h says which and why) and the order they run in.
//
// Without sigma in the file, the noise model comes first: takagi and ohira with psi free,
// fitted without weights (ohira first: it takes longest), and the weights made from the
// residuals of whichever fits better (the isotropic members in turn when neither can be
// fitted). Meanwhile every candidate is fitted, speculatively, with the weights of takagi's
// fit, usually the better one: once both are known, those results are kept (takagi fits at
// least as well) or their tasks stop and every candidate is fitted again with the right
// weights. With sigma in the file, the candidates are fitted with it at once.
//
// Each candidate's fit to every sample is one task; each of its folds is a task that waits
// for it and starts from its solution (CompareOptions::warm_folds). Ohira's tasks go first,
// lambert's last (fit/task_runner.h runs the ready task of lowest rank), so that the last
// tasks to run are short. Every task's result depends on its data and weights alone, so the
// numbers are the same whatever the thread count and whichever way the guess went.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fit/selection.h"

namespace anisofit {

// Fits a dataset as fit() (fit/solver.h) does. Every fit of a comparison goes through one, so
// that a test can watch or fail them.
using CandidateFitter = std::function<FitResult(const Dataset&, const FitOptions&)>;

// What the fits of a comparison give, before the selection.
struct FittedCandidates {
  // Fitted candidates in the order of `specs`, their held-out errors set (NaN without folds,
  // or when a fold could not be refitted); delta_bic is 0.
  std::vector<Candidate> candidates;
  std::vector<FailedCandidate> failed;  // in the order of `specs`
  std::string noise_model;              // where the weights came from, in words
  double noise_floor = 0.0, noise_relative = 0.0;
};

// Fits every candidate of `specs` to `data`, and refits it without each fold of
// options.folds (when 2 or more) for its held-out error, on options.threads threads,
// reporting through options.progress. `fitter` empty: fit(). Throws Error when no member can
// be fitted for the noise model, Interrupted when options.interrupted asks, and whatever
// options.progress throws.
FittedCandidates fit_candidates(const Dataset& data, const std::vector<CandidateSpec>& specs,
                                const CompareOptions& options, const CandidateFitter& fitter = {});

// The fold (0 .. folds - 1) of each of n samples: a seeded permutation dealt round-robin, so
// that folds differ in size by one at most.
std::vector<int> fold_of_samples(std::size_t n, int folds, std::uint64_t seed);

}  // namespace anisofit
