// One trial of the stability study: a condition's data for one seed, fitted by one method
// through the public fit() (or compare_models()), and the verdict on the result.
#pragma once

#include <cstdint>
#include <string>

#include "study/stability_conditions.h"
#include "study/stability_verdict.h"

namespace anisofit::study {

struct Trial {
  Outcome outcome = Outcome::kError;
  bool warned = false;
  double seconds = 0.0;
  std::string detail;  // what was fitted against the truth, and the warnings
};

// Synthesises `c` for `seed`, fits it by `m` on one thread and judges the result; a fit
// refused with an Error is Outcome::kError, its message in the detail.
Trial run_trial(const Condition& c, const Method& m, std::uint64_t seed);

}  // namespace anisofit::study
