// The nested family of models (docs/models.md, "The nested family"): the fitter chooses among
// them by evidence. Free parameters are listed for the default gauge (c = 1 or r = 1).
//
//   lambert       kd                      (no specular lobe)
//   takagi-iso    a (= b), ks, kd         (model T with a round lobe; psi meaningless)
//   takagi        a, b, ks, kd (+ psi)    (model T)
//   ohira         p, q, ks, kd (+ psi)    (model O)
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "brdf/model.h"
#include "core/error.h"

namespace anisofit {

enum class FamilyMember { kLambert, kTakagiIso, kTakagi, kOhira };

inline constexpr std::array<FamilyMember, 4> kFamily = {
    FamilyMember::kLambert, FamilyMember::kTakagiIso, FamilyMember::kTakagi, FamilyMember::kOhira};

inline std::string_view member_name(FamilyMember m) {
  switch (m) {
    case FamilyMember::kLambert:
      return "lambert";
    case FamilyMember::kTakagiIso:
      return "takagi-iso";
    case FamilyMember::kTakagi:
      return "takagi";
    case FamilyMember::kOhira:
      return "ohira";
  }
  return "?";
}

inline FamilyMember member_from_name(std::string_view name) {
  for (FamilyMember m : kFamily) {
    if (member_name(m) == name) return m;
  }
  throw Error("unknown model '" + std::string(name) +
              "' (expected one of: lambert, takagi-iso, takagi, ohira)");
}

// The lobe evaluated by a member (lambert evaluates none; its ks is held at 0).
inline Lobe member_lobe(FamilyMember m) {
  return m == FamilyMember::kOhira ? Lobe::kOhira : Lobe::kTakagi;
}

inline bool member_has_lobe(FamilyMember m) { return m != FamilyMember::kLambert; }

// Whether the member's lobe has a scratch direction (and so a psi to hold or free).
inline bool member_is_anisotropic(FamilyMember m) {
  return m == FamilyMember::kTakagi || m == FamilyMember::kOhira;
}

}  // namespace anisofit
