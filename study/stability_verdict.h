// What "reaching the truth" means in the stability study (docs/stability.md): the truths a
// condition's data are made by, their gauge-invariant quantities, and the verdict on one
// fit against them (rules in kRules, printed into the doc):
//   right           every gauge-invariant quantity within tolerance of the truth;
//   within errors   not right, but every miss within kSigmaFactor of its own standard error
//                   (or that error unknown): the fit said how little it knows;
//   warned          wrong beyond its errors, and at least one warning;
//   error           fit() refused with an Error (a loud failure);
//   silent          wrong beyond its errors and no warning at all: never acceptable.
#pragma once

#include <map>
#include <string>

#include "brdf/family.h"
#include "brdf/params.h"
#include "fit/result.h"
#include "samples/reference_models.h"

namespace anisofit::study {

constexpr double kShapeTolerance = 0.05;     // relative, a/c, b/c, ks*c (p/r, q/r, ks*r)
constexpr double kPsiToleranceDeg = 2.0;     // scratch direction, modulo 180 deg
constexpr double kMismatchTolerance = 0.25;  // relative, a/c and b/c against another model
constexpr double kSigmaFactor = 4.0;         // a miss within 4 standard errors is honest
constexpr double kPsiMatters = 1.5;          // psi is compared when the long/short axis ratio
                                             // of the truth is at least this

// The rules above in the doc's words.
extern const char* const kRules;

// ---- Truths ------------------------------------------------------------------------------

enum class TruthKind { kModel, kWard, kGgx };

struct Truth {
  TruthKind kind = TruthKind::kModel;
  ModelParams model;  // kModel: lobe, shape, coefficients (gauge s3 = 1)
  WardParams ward;
  GgxParams ggx;
};

// Gauge-invariant quantities of the truth, in the fit's names ("a/c", ...), psi in degrees.
struct TruthInvariants {
  std::map<std::string, double> values;
  double psi_deg = 0.0;
  bool psi_matters = false;
  double tolerance = kShapeTolerance;
  bool mismatch = false;  // made by another model: no error bars apply
};

// The truth's quantities as a fit of member `fitted` names them: Ward's and GGX's by T's
// shape of the same half widths at half maximum in the half vector, without ks.
TruthInvariants truth_invariants(const Truth& t, FamilyMember fitted);

// The angle between two scratch directions, in degrees, modulo 180: in [0, 90].
double psi_miss_deg(double a_deg, double b_deg);

// ---- The verdict -------------------------------------------------------------------------

enum class Outcome { kRight, kWithinErrors, kWarned, kError, kSilent };
constexpr int kNumOutcomes = 5;
extern const char* const kOutcomeNames[kNumOutcomes];  // by Outcome: "right", ...

struct Verdict {
  Outcome outcome = Outcome::kError;
  // Each quantity compared: "a/c 0.051 +- 0.001 (truth 0.05)  ", ...
  std::string compared;
};

// The verdict on a fit that returned `r` (a refused fit is Outcome::kError, given by the
// caller): right, within its errors, warned or silent.
Verdict judge(const TruthInvariants& truth, const FitResult& r);

}  // namespace anisofit::study
