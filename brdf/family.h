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
#include <vector>

#include "brdf/model.h"
#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"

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
  throw Error("unknown model " + quoted_excerpt(name) +
              " (expected one of: lambert, takagi-iso, takagi, ohira)");
}

// The lobe evaluated by a member (lambert evaluates none; its ks is held at 0).
inline Lobe member_lobe(FamilyMember m) {
  return m == FamilyMember::kOhira ? Lobe::kOhira : Lobe::kTakagi;
}

inline bool member_has_lobe(FamilyMember m) { return m != FamilyMember::kLambert; }

// The parameters as member m holds them: a member without a lobe (lambert) has ks = 0 in
// every channel, whatever the set held before, so that no evaluation can add a lobe to it
// (its shape fields are then read by nothing). The one place the rule is applied.
inline ModelParams member_params(FamilyMember m, ModelParams p) {
  if (!member_has_lobe(m)) p.ks = {0.0, 0.0, 0.0};
  return p;
}

// The names of a lobe's semi-axes (s1, s2, s3), as docs/models.md writes them: a, b, c for
// model T, p, q, r for model O. Every message, table, file and slider spells them from here.
inline std::string_view shape_param_name(Lobe lobe, int axis) {
  static constexpr std::string_view kTakagiNames[3] = {"a", "b", "c"};
  static constexpr std::string_view kOhiraNames[3] = {"p", "q", "r"};
  return (lobe == Lobe::kOhira ? kOhiraNames : kTakagiNames)[axis];
}

// The names of the gauge invariants (docs/models.md, "Gauge"): the ratio of semi-axes
// `axis`/`over` ("a/c", "q/r", "a/b") and the lobe's scale ks s3 ("ks*c", "ks*r").
inline std::string shape_ratio_name(Lobe lobe, int axis, int over = 2) {
  return std::string(shape_param_name(lobe, axis)) + "/" +
         std::string(shape_param_name(lobe, over));
}
inline std::string lobe_scale_name(Lobe lobe) {
  return "ks*" + std::string(shape_param_name(lobe, 2));
}

// The name of a member's shape scale s3 (the default gauge holds it at 1): c, or r for ohira.
inline std::string_view member_scale_name(FamilyMember m) {
  return shape_param_name(member_lobe(m), 2);
}

// Whether the member's lobe has a scratch direction (and so a psi to hold or free).
inline bool member_is_anisotropic(FamilyMember m) {
  return m == FamilyMember::kTakagi || m == FamilyMember::kOhira;
}

// The parameters a member has, by docs/models.md name in table order (brdf/params.h): the
// names a start (--init) may give. Those of its lobe's table that it lacks:
//   lambert      kd ka                (no lobe: no a b c, no ks, no psi)
//   takagi-iso   a c ks kd ka         (b is a, and a round lobe has no psi)
//   takagi       a b c ks kd ka psi
//   ohira        p q r ks kd ka psi
inline std::vector<std::string_view> member_param_names(FamilyMember m) {
  switch (m) {
    case FamilyMember::kLambert:
      return {"kd", "ka"};
    case FamilyMember::kTakagiIso:
      return {"a", "c", "ks", "kd", "ka"};
    case FamilyMember::kTakagi:
      return {"a", "b", "c", "ks", "kd", "ka", "psi"};
    case FamilyMember::kOhira:
      return {"p", "q", "r", "ks", "kd", "ka", "psi"};
  }
  return {};
}

// Why a member lacks parameters its lobe's table has ("" when it lacks none), for messages.
inline std::string_view member_params_note(FamilyMember m) {
  switch (m) {
    case FamilyMember::kLambert:
      return "lambert has no specular lobe";
    case FamilyMember::kTakagiIso:
      return "takagi-iso has b = a and a round lobe, without psi";
    default:
      return "";
  }
}

}  // namespace anisofit
