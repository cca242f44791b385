#include "study/stability_verdict.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "brdf/family.h"
#include "core/angles.h"
#include "core/format.h"

namespace anisofit::study {

const char* const kRules =
    "A fit **reaches the truth** when every gauge-invariant quantity is within tolerance: "
    "a/c, b/c and ks·c (p/r, q/r, ks·r for model O) within 5 % relative, and psi within 2° "
    "(modulo 180°) when the true lobe is anisotropic (long over short axis at least 1.5; "
    "otherwise psi is not identifiable and not compared). Data made by Ward's or the GGX "
    "model have no T parameters: their truth is T's shape with the same half widths at half "
    "maximum in the half vector (`samples/reference_models.h`), a/c and b/c within 25 % and "
    "psi within 2°; ks·c is not compared. A fit that misses is **within its errors** when "
    "every miss is at most 4 of its own reported standard errors (an unknown, infinite or "
    "NaN error counts as saying so; a held psi has none); otherwise it is **warned** when "
    "the result carries at least one warning and **silent** when it carries none. "
    "**Error**: fit() refused the problem with a message.";

const char* const kOutcomeNames[kNumOutcomes] = {"right", "within errors", "warned", "error",
                                                 "silent"};

TruthInvariants truth_invariants(const Truth& t, FamilyMember fitted) {
  TruthInvariants out;
  const Lobe lobe = member_lobe(fitted);
  const std::string n1 = shape_ratio_name(lobe, 0), n2 = shape_ratio_name(lobe, 1);
  double r1 = 0, r2 = 0;
  if (t.kind == TruthKind::kModel) {
    r1 = t.model.s1 / t.model.s3, r2 = t.model.s2 / t.model.s3;
    out.values[lobe_scale_name(lobe)] = t.model.ks[0] * t.model.s3;
    out.psi_deg = t.model.psi * kRadToDeg;
  } else if (t.kind == TruthKind::kWard) {
    r1 = ward_half_width_tangent(t.ward.alpha_x), r2 = ward_half_width_tangent(t.ward.alpha_y);
    out.psi_deg = t.ward.psi * kRadToDeg;
    out.tolerance = kMismatchTolerance, out.mismatch = true;
  } else {
    r1 = ggx_half_width_tangent(t.ggx.alpha_x), r2 = ggx_half_width_tangent(t.ggx.alpha_y);
    out.psi_deg = t.ggx.psi * kRadToDeg;
    out.tolerance = kMismatchTolerance, out.mismatch = true;
  }
  out.values[n1] = r1, out.values[n2] = r2;
  out.psi_matters = std::max(r1, r2) >= kPsiMatters * std::min(r1, r2);
  return out;
}

double psi_miss_deg(double a_deg, double b_deg) {
  double d = std::fmod(std::fabs(a_deg - b_deg), 180.0);
  return std::min(d, 180.0 - d);
}

namespace {

double value_of(const std::vector<NamedValue>& list, const std::string& name) {
  for (const NamedValue& v : list) {
    if (v.name == name && !v.values.empty()) return v.values[0];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

bool has_named(const std::vector<NamedValue>& list, const std::string& name) {
  return std::any_of(list.begin(), list.end(), [&](const NamedValue& v) { return v.name == name; });
}

}  // namespace

Verdict judge(const TruthInvariants& truth, const FitResult& r) {
  bool right = true, within = true;
  std::ostringstream detail;
  for (const auto& [name, want] : truth.values) {
    if (truth.mismatch && name.rfind("ks", 0) == 0) continue;
    const double got = value_of(r.invariants, name);
    const double se = value_of(r.invariant_stderrs, name);
    const bool ok = std::isfinite(got) && std::fabs(got / want - 1.0) <= truth.tolerance;
    const bool honest =
        !truth.mismatch && has_named(r.invariants, name) &&
        (!std::isfinite(se) || (std::isfinite(got) && std::fabs(got - want) <= kSigmaFactor * se));
    right = right && ok;
    within = within && (ok || honest);
    detail << name << " " << format_sig(got, 4) << " +- " << format_sig(se, 2) << " (truth "
           << format_sig(want, 4) << ")  ";
  }
  if (truth.psi_matters) {
    const double got = value_of(r.values, "psi");
    const double miss = psi_miss_deg(got, truth.psi_deg);
    const bool ok = miss <= kPsiToleranceDeg;
    const bool free = has_named(r.stderrs, "psi");
    const double se = free ? value_of(r.stderrs, "psi") : 0.0;
    const bool honest =
        !truth.mismatch && free && (!std::isfinite(se) || miss <= kSigmaFactor * se);
    right = right && ok;
    within = within && (ok || honest);
    detail << "psi " << format_sig(got, 4) << " +- " << format_sig(se, 2) << " (truth "
           << format_sig(truth.psi_deg, 4) << ")  ";
  }
  Verdict v;
  if (right) {
    v.outcome = Outcome::kRight;
  } else if (within) {
    v.outcome = Outcome::kWithinErrors;
  } else {
    v.outcome = r.warnings.empty() ? Outcome::kSilent : Outcome::kWarned;
  }
  v.compared = detail.str();
  return v;
}

}  // namespace anisofit::study
