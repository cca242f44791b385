// Model selection: "model no more than the data needs".
//
// Every member of the family the data allow (plan_candidates) is fitted (lambert, takagi-iso,
// takagi with psi held and with psi free, ohira with psi held and with psi free), compared by
// BIC and by k-fold held-out error, and the simplest model the evidence supports is named,
// with the facts of why (SelectionVerdict; report/verdict.h says them in a sentence with
// numbers).
//
// Noise: BIC needs a likelihood. When the file gives sigma it is used. When it does not, a
// noise model sigma_I^2 = s0^2 + (s1 I)^2 (an additive floor plus relative noise, the two
// terms instruments have) is estimated from the residuals of the most flexible candidates,
// and every candidate is then fitted with those weights, so that the comparison does not
// assume that bright and dark samples are equally noisy. The estimate is reported.
//
// Rule: among the candidates whose parameters the design identifies (not rank deficient),
// the one with the lowest BIC wins, except that a simpler candidate (fewer free
// parameters) whose BIC is within kBicIndifference of the winner's is preferred: a BIC
// difference that small is not positive evidence for the extra parameters. Held-out errors
// are computed for every candidate (folds refit from the full-data solution) and reported
// beside BIC; when they disagree with the choice, the reason says so.
//
// Work: the noise model's fits, every candidate's fit and every fold's refit are tasks run
// side by side on CompareOptions::threads threads of the pool (core/parallel.h), each fit on
// one thread, on the schedule of fit/compare_schedule.h. The numbers do not depend on the
// thread count or on the order the tasks ran in.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

inline constexpr double kBicIndifference = 2.0;

struct Candidate;
struct FailedCandidate;

// One task of a comparison, for a progress display.
struct CompareTask {
  enum class Kind {
    kNoise,    // a psi-free member fitted without weights, for the noise model
    kWeights,  // weights made from the residuals of a kNoise fit
    kFit,      // a candidate fitted to every sample
    kFold,     // a candidate refitted without one fold, for its held-out error
  };
  Kind kind = Kind::kFit;
  std::string label;  // the candidate's label; kNoise, kWeights: the member fitted
  int fold = -1;      // kFold: 0 .. folds - 1
};

// What compare_models reports while it works (CompareOptions::progress).
struct CompareEvent {
  enum class Kind {
    kStarted,          // `task` started
    kFinished,         // `task` ended (done, failed, interrupted, or stopped because the
                       // weights it was given turned out not to be the noise model's; the
                       // same task then starts again, with the right ones)
    kCandidateDone,    // `candidate` is fitted and its held-out error known (its delta_bic
                       // is not: it is 0 until every candidate is done)
    kCandidateFailed,  // `failed` could not be fitted
  };
  Kind kind = Kind::kStarted;
  CompareTask task;
  const Candidate* candidate = nullptr;     // valid during the call only
  const FailedCandidate* failed = nullptr;  // valid during the call only
  std::vector<CompareTask> running;         // the tasks running after this event, oldest first
  int candidates = 0;                       // candidates to fit
  int candidates_done = 0;                  // fitted or failed so far, this one included
  int folds = 0;                            // folds of the held-out error (0: none)
};

struct CompareOptions {
  int folds = 5;           // 0: no held-out error
  std::uint64_t seed = 1;  // fold assignment
  ResidualSpace residual = ResidualSpace::kLinear;
  LossSpec loss;
  Ceiling ceiling;  // every candidate's (FitOptions::ceiling)
  // Threads of the whole comparison (0: every hardware thread). Tasks run side by side, each
  // fit on one thread, so the numbers are the same whatever the count.
  int threads = 0;
  bool with_psi_free = true;  // also try psi free for the anisotropic members
  // One scale per fixed light (fit/light_scale.h): estimated once, the better of takagi and
  // ohira with psi free fitted with --free light-scale (takagi-iso for isotropic data), and
  // every candidate, fold and noise fit then sees the data with each light divided by its
  // scale. The candidates' errors take in the scales' uncertainty at those values (each is
  // fitted with the scales free for one round, FitOptions::light_scale_rounds); BIC counts
  // the scales in every candidate alike.
  bool free_light_scale = false;
  // Set by compare_models from its estimate: the light held at 1.
  int light_scale_held = -1;
  // Members to try; empty means the whole family.
  std::vector<FamilyMember> members;
  // A fold's refit starts from its candidate's solution on every sample (FitOptions::init);
  // false gives each fold its own grid search, as a fit without an initial guess does
  // (slower; for checking that the start does not change the held-out errors).
  bool warm_folds = true;
  // Given to every fit (FitOptions::interrupted).
  std::function<bool()> interrupted;
  // Called when a task starts or ends and when a candidate is complete, one call at a time,
  // from whichever thread did the work, never after compare_models returns. Empty: nothing is
  // reported. An exception it throws ends the comparison: compare_models rethrows it.
  std::function<void(const CompareEvent&)> progress;
};

// One candidate of a comparison before it is fitted: a member, psi held or free, and its label.
struct CandidateSpec {
  FamilyMember model = FamilyMember::kTakagi;
  bool free_psi = false;
  std::string label;  // "takagi", "takagi (psi free)", ...
};

// "takagi" or "takagi (psi free)": how a candidate is named everywhere.
std::string candidate_label(FamilyMember model, bool free_psi);

// The candidates compare_models fits, in order of complexity: each of options.members (the
// whole family when empty) with psi held and, for the anisotropic members when
// options.with_psi_free, with psi free.
std::vector<CandidateSpec> comparison_candidates(const CompareOptions& options);

// The candidates a comparison of `data` fits, and why the list is shorter than asked, if it
// is: for data whose parametrisation is isotropic (Dataset::isotropic) and no explicit member
// list, only lambert and takagi-iso are offered (the anisotropic members would fit an
// orientation the file does not hold). Every front end fits this list (compare_models does).
struct CandidatePlan {
  CompareOptions options;  // the options with the members that are fitted
  std::vector<CandidateSpec> candidates;
  std::vector<std::string> notes;  // one sentence for each rule that limited the list
};
CandidatePlan plan_candidates(const Dataset& data, const CompareOptions& options);

struct Candidate {
  std::string label;  // candidate_label()
  FitOptions options;
  FitResult fit;
  double heldout_rmse = 0.0;    // intensity units, NaN without folds
  double heldout_stderr = 0.0;  // standard error of the mean over folds
  double delta_bic = 0.0;       // BIC - lowest BIC
};

// A candidate whose fit ended with an Error (a failed solve, non-finite residuals): the
// comparison goes on without it and says so.
struct FailedCandidate {
  std::string label;
  std::string error;  // the fit's message
};

// Why the selection came out as it did, as facts (report/verdict.h puts them in words).
// Indices are into Selection::candidates.
struct SelectionVerdict {
  enum class Kind {
    kSelected,          // `selected` is the model the evidence supports
    kNoneIdentifiable,  // every candidate is rank deficient: nothing is selected
    kNoSignal,          // the candidate the evidence supports is zero everywhere: nothing is
                        // selected (zero_parameters says which are at 0)
  };
  Kind kind = Kind::kSelected;
  // The simplest identifiable candidate whose BIC is within kBicIndifference of the lowest
  // identifiable BIC; with nothing selected, the one shown for reference (the lowest BIC).
  int selected = 0;
  int lowest_bic = -1;  // the identifiable candidate with the lowest BIC; -1 when none is
  // The candidates the selected one is weighed against: of those with fewer, more and as many
  // free parameters, the one with the lowest BIC; -1 when there is none.
  int simpler = -1, richer = -1, rival = -1;
  // The first candidate whose held-out RMSE is lower than the selected one's by more than
  // twice the standard error of the difference (BIC and held-out error disagree); -1: none.
  int lower_heldout = -1;
  std::vector<int> rank_deficient;           // not considered: the design cannot identify them
  std::vector<std::string> zero_parameters;  // kNoSignal: the parameters at 0

  bool operator==(const SelectionVerdict&) const = default;
};

// The selection rule (fit/selection.h's header) on fitted candidates in order of complexity
// (ascending free parameters) with delta_bic set: a pure function of their fits and held-out
// errors.
SelectionVerdict select_candidate(const std::vector<Candidate>& candidates);

struct Selection {
  std::vector<Candidate> candidates;  // fitted ones, in order of complexity
  std::vector<FailedCandidate> failed;
  SelectionVerdict verdict;
  int selected = 0;            // verdict.selected
  std::string selected_model;  // member name of the selected candidate; empty when nothing is
                               // selected (verdict.kind says why)
  // What limited the candidates before any fit (CandidatePlan::notes), for the report.
  std::vector<std::string> notes;
  std::string noise_model;      // where the weights came from, in words
  double noise_floor = 0.0;     // s0 (intensity units), when estimated
  double noise_relative = 0.0;  // s1, when estimated
  // CompareOptions::free_light_scale: the scales the data were divided by (the brightest held
  // at 1), their errors from the fit that estimated them, its label and its fits.
  std::vector<LightScale> light_scales;
  std::string light_scale_label;
  int light_scale_rounds = 0;
  double seconds = 0.0;
};

// Refuses folds of the held-out error that `samples` samples cannot make: below 0, exactly 1
// (it holds nothing out), or more than the samples (each fold needs one). Throws Error
// beginning "folds: ", to which a front end may add its spelling of the option.
void validate_folds(int folds, std::size_t samples);

// Throws Error when no candidate can be fitted at all (every message is in the error), for
// folds validate_folds refuses, where options.free_light_scale cannot apply to `data`
// (light_scale_refusal's sentence) or its estimate cannot be fitted, and Interrupted when
// options.interrupted asks it to stop.
Selection compare_models(const Dataset& data, const CompareOptions& options);

}  // namespace anisofit
