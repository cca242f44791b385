// The grid of the stability study (docs/stability.md): hard conditions (ill-posed designs,
// weak or dirty data, bad starts, data made by other models), each synthesised from a seed,
// and the fitting methods run on each (residual space, loss, psi free or held, a user start
// or none, or compare_models()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "brdf/family.h"
#include "fit/options.h"
#include "samples/dataset.h"
#include "samples/synthetic.h"
#include "study/stability_verdict.h"

namespace anisofit::study {

// ---- Conditions --------------------------------------------------------------------------

enum class Start { kNearTruth, kFarOff, kAtBound };

struct Condition {
  std::string name;  // short, for tables and --conditions
  std::string what;  // one sentence for the doc
  FamilyMember fitted = FamilyMember::kTakagi;
  Truth truth;
  Design design;
  Noise noise;
  std::function<bool(const Dataset&, std::size_t)> keep;  // null: every sample
  Start start = Start::kNearTruth;                        // the start of methods that give one
  bool force_free_psi = false;                            // every method fits psi
  bool free_everything = false;                           // ask for a, b, c and ks all free
  // > 0: the values clipped at this share of the lobe's peak kd + 2 ks c (model truths), then
  // quantised to 8 bits of that ceiling: an exposure that saturated.
  double saturate_at = 0.0;
  // > 0: the samples of the design's first light (theta_i light_theta[0], phi_i
  // plane_phi_i[0]; the lights design) this much brighter (x (1 + bright_light)).
  double bright_light = 0.0;
  // != 0: every sample's theta_i recorded this much above the truth (deg; an encoder's zero
  // error), the samples it takes to 89.9 deg or beyond left out.
  double theta_i_offset_deg = 0.0;
};

// Every condition, in the doc's order (the reference "clean" first).
std::vector<Condition> conditions();

// The condition's data for one seed: its truth synthesised over its design and noise, then
// the samples it keeps.
Dataset make_data(const Condition& c, std::uint64_t seed);

// ---- Methods -----------------------------------------------------------------------------

struct Method {
  std::string name;
  ResidualSpace residual = ResidualSpace::kLinear;
  LossSpec::Kind loss = LossSpec::Kind::kNone;
  bool free_psi = false;
  bool user_start = false;
  bool compare = false;  // compare_models() instead of fit(): the selected candidate is judged
};

// Every method, in the doc's order (the default fit first).
std::vector<Method> methods();

// Whether a method applies to a condition: compare_models() has no gauge to break.
bool applies(const Condition& c, const Method& m);

// The user start of a condition, by name; c (r) is the gauge's, 1. psi only when it is
// free: a held psi given with --init is not a start but the value the fit keeps.
std::map<std::string, std::vector<double>> start_values(const Condition& c, bool free_psi);

}  // namespace anisofit::study
