#include "brdf/member_params.h"

namespace anisofit {

ModelParams member_params_from_assignments(FamilyMember m,
                                           const std::vector<std::string>& assignments) {
  const Lobe lobe = member_lobe(m);
  for (const std::string& item : assignments) {
    const std::string name = item.substr(0, item.find('='));
    if (find_param(lobe, name) != nullptr && !member_has_param(m, name)) {
      throw Error(member_lacks_param(m, name));
    }
  }
  const ModelParams p = tie_member_params(m, params_from_assignments(lobe, assignments));
  validate(p);
  return p;
}

ModelParams tie_member_params(FamilyMember m, ModelParams params) {
  if (m == FamilyMember::kTakagiIso) {
    params.s2 = params.s1;
    params.psi = 0.0;
  }
  return member_params(m, params);
}

}  // namespace anisofit
