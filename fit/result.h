// The outcome of one fit: plain data from which every output (summary, JSON, report,
// charts, renders) is made.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "brdf/family.h"
#include "brdf/params.h"
#include "core/warning.h"
#include "fit/options.h"
#include "samples/regions.h"

namespace anisofit {

// A named value: one number for shape parameters, one per channel for ks, kd, ka.
struct NamedValue {
  std::string name;
  std::vector<double> values;  // NaN where unknown (e.g. not identifiable)
};

struct RegionError {
  std::size_t count = 0;
  double rmse = 0.0;  // sqrt(mean((I_model - I_data)^2)), intensity units
  // |I_model - I_data| / max(|I_data|, floor) (2-norms over the region). The floor is
  // kRelativeErrorFloor of the RMS of the whole dataset per sample (sqrt(count) times it),
  // so a region where the data are (nearly) zero gets a finite, comparable number.
  double relative_error = 0.0;
  bool floored = false;  // the floor was used: the region's data are below it
};

inline constexpr double kRelativeErrorFloor = 1e-3;

// A solver variable (docs/models.md name, e.g. "kd", "a/b", "ks[1]") at a bound of its
// domain at the solution: it has no symmetric standard error, and the others' errors are
// conditional on it staying there.
struct BoundAt {
  std::string parameter;
  std::string side;  // "lower" or "upper"
  double bound = 0.0;
};

// The Newton decrement, in noise variances, below which a solution meets the first-order
// conditions (fit/polish.h first_order_check).
inline constexpr double kOptimalityTolerance = 1e-4;

// Samples censored at the instrument's ceiling (fit/saturation.h), per channel: a value at
// or above `from` says only that the true BRDF is at least `ceiling` (1/sr); +inf: none.
struct Censoring {
  std::array<double, kMaxChannels> from{kNoCeiling, kNoCeiling, kNoCeiling};
  std::array<double, kMaxChannels> ceiling{kNoCeiling, kNoCeiling, kNoCeiling};
  static constexpr double kNoCeiling = std::numeric_limits<double>::infinity();
  bool any() const {
    for (double f : from) {
      if (f < kNoCeiling) return true;
    }
    return false;
  }
};

// With --free light-scale (fit/light_scale.h): a light's direction, its fitted scale
// (measured / true, the brightest light held at 1) and standard error, and its samples.
struct LightScale {
  double theta_i_deg = 0.0, phi_i_deg = 0.0;
  double scale = 1.0, error = 0.0;  // error 0 for the light held at 1
  std::size_t samples = 0;
  bool held = false;
};

// The angle offsets of a fit that freed them (fit/angle_offsets.h), in degrees.
struct AngleOffsetFit {
  std::array<bool, kAngleOffsetCount> free{};
  std::array<double, kAngleOffsetCount> deg{};  // the offsets applied (0 where held)
  std::array<double, kAngleOffsetCount> se_deg{kNaNValue, kNaNValue, kNaNValue};
  // The last score step from `deg` (what one more round would add) and the rounds made.
  std::array<double, kAngleOffsetCount> step_deg{};
  std::array<double, kAngleOffsetCount> step_se_deg{};  // the step's own (HC1) error
  int rounds = 0;
  bool converged = true;  // the last step below kAngleStepTolerance of its error
  static constexpr double kNaNValue = std::numeric_limits<double>::quiet_NaN();
};

struct FitResult {
  FamilyMember model = FamilyMember::kTakagi;
  std::string gauge;                   // e.g. "c=1"
  std::string residual;                // "linear" or "log"
  std::string loss;                    // "none", "huber:0.1", ...
  ModelParams params;                  // the fitted model (canonical form), psi in radians
  std::vector<NamedValue> values;      // every parameter of the member (psi in degrees)
  std::vector<NamedValue> stderrs;     // free parameters only
  std::vector<NamedValue> invariants;  // a/c, b/c, ks*c (p/r, q/r, ks*r)
  std::vector<NamedValue> invariant_stderrs;
  std::vector<std::string> free_names;           // rows/columns of `correlation`
  std::vector<std::vector<double>> correlation;  // NaN where undefined
  std::string covariance_kind;                   // what the standard errors assume, in words
  bool rank_deficient = false;

  double rmse = 0.0;  // intensity units, unweighted, whatever space was fitted
  std::array<RegionError, kNumRegions> by_region;
  double cost = 0.0;  // 1/2 sum of squared (weighted, robustified) residuals at the solution
  double aic = 0.0, bic = 0.0;
  std::size_t n_samples = 0;    // rows of the dataset
  std::size_t n_residuals = 0;  // residuals used (channels x samples with theta_i < 90)
  int n_free = 0;
  int iterations = 0;  // iterations (Ceres, or Gauss-Newton steps) of the polish that won
  int starts_tried = 0;
  double seconds = 0.0;  // wall time from loaded dataset to result
  // Wall time of each stage of the fit, in order (fit/solver.cc names them), summing to
  // about `seconds`; the alternatives' refits are one stage each.
  std::vector<std::pair<std::string, double>> stage_seconds;
  bool converged = false;
  std::string termination;
  std::vector<std::string> active_bounds;
  std::vector<BoundAt> at_bound;
  // The first-order conditions at the solution (fit/polish.h first_order_check): the decrease
  // of the cost one more step on the free variables would bring, in noise variances.
  double first_order_decrement = 0.0;
  bool first_order_ok = true;
  // The residuals' robust noise level (1.4826 MAD, residual units) and the share of them
  // beyond 5 local noise levels (fit/robust.h); NaN when not computed.
  double noise_level = std::numeric_limits<double>::quiet_NaN();
  double tail_share = std::numeric_limits<double>::quiet_NaN();
  Censoring censoring;                   // the samples fitted as censored at a ceiling
  std::vector<LightScale> light_scales;  // --free light-scale only: one per light
  int light_scale_rounds = 0;            // the fits --free light-scale took
  AngleOffsetFit angle_offsets;          // with --free dtheta-i, dtheta-o or dphi
  std::vector<Warning> warnings;         // in the order they arose; words only at output
};

}  // namespace anisofit
