#include "brdf/member_params.h"

#include <algorithm>

namespace anisofit {

ModelParams member_params_from_assignments(FamilyMember m,
                                           const std::vector<std::string>& assignments) {
  const Lobe lobe = member_lobe(m);
  const std::vector<std::string_view> names = member_param_names(m);
  for (const std::string& item : assignments) {
    const std::string name = item.substr(0, item.find('='));
    if (find_param(lobe, name) != nullptr &&
        std::find(names.begin(), names.end(), name) == names.end()) {
      throw Error(member_lacks_param(m, name));
    }
  }
  ModelParams p = params_from_assignments(lobe, assignments);
  if (m == FamilyMember::kTakagiIso) {
    p.s2 = p.s1;
    p.psi = 0.0;
  }
  p = member_params(m, p);
  validate(p);
  return p;
}

}  // namespace anisofit
