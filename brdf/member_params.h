// A member's parameters by name (brdf/family.h): the one way a front end (the Python
// module's eval, render, synth, export and tabulate; the fitter's starts) takes the parameters
// of a member of the family, with its rules.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "brdf/family.h"
#include "brdf/params.h"

namespace anisofit {

// Whether member m has a parameter of that name (member_param_names).
inline bool member_has_param(FamilyMember m, std::string_view name) {
  for (std::string_view n : member_param_names(m)) {
    if (n == name) return true;
  }
  return false;
}

// The sentence refusing a parameter `name` that member m lacks: "model takagi-iso has no
// parameter 'b' (its parameters: a c ks kd ka; takagi-iso has b = a and a round lobe, without
// psi)". Every front end that takes a member's parameters by name refuses with it.
inline std::string member_lacks_param(FamilyMember m, std::string_view name) {
  std::string list;
  for (std::string_view n : member_param_names(m))
    list += (list.empty() ? "" : " ") + std::string(n);
  const std::string_view note = member_params_note(m);
  return "model " + std::string(member_name(m)) + " has no parameter '" + std::string(name) +
         "' (its parameters: " + list + (note.empty() ? "" : "; " + std::string(note)) + ")";
}

// The parameters of member m from "name=value" assignments on its lobe's table defaults, as
// params_from_assignments reads them (a name of no model is refused as it refuses it), with
// the member's rules: a parameter of the lobe that m lacks is refused (member_lacks_param);
// takagi-iso's b is its a and its psi 0 (a round lobe has no scratch direction); lambert's ks
// is 0 (member_params). What eval, render and synth of a member evaluate. Throws Error.
ModelParams member_params_from_assignments(FamilyMember m,
                                           const std::vector<std::string>& assignments);

// A member's rules applied to parameters set one by one (a render's --vary): takagi-iso's b
// is its a and its psi 0, lambert's ks 0.
ModelParams tie_member_params(FamilyMember m, ModelParams params);

}  // namespace anisofit
