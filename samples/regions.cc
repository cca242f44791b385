#include "samples/regions.h"

#include <cmath>

namespace anisofit {

std::string_view region_name(Region r) {
  switch (r) {
    case Region::kGrazingSameSide:
      return "grazing_same_side";
    case Region::kSpecular:
      return "specular";
    case Region::kRetro:
      return "retro";
    case Region::kOther:
      return "other";
  }
  return "?";
}

bool is_grazing_same_side(double theta_i_deg, double phi_i_deg, double theta_o_deg,
                          double phi_o_deg) {
  return theta_i_deg >= kGrazingThetaDeg && theta_o_deg >= kGrazingThetaDeg &&
         azimuth_difference_deg(phi_i_deg, phi_o_deg) <= kGrazingDeltaPhiDeg;
}

Region classify_sample(const Dataset& d, std::size_t i) {
  if (is_grazing_same_side(d.theta_i[i], d.phi_i[i], d.theta_o[i], d.phi_o[i])) {
    return Region::kGrazingSameSide;
  }
  // Cones by dot products of unit vectors: angle <= A exactly when cos(angle) >= cos(A).
  static const double cos_specular = std::cos(kSpecularConeDeg * kDegToRad);
  static const double cos_retro = std::cos(kRetroConeDeg * kDegToRad);
  const double lv = d.lx[i] * d.vx[i] + d.ly[i] * d.vy[i] + d.lz[i] * d.vz[i];
  const double wv = -d.lx[i] * d.vx[i] - d.ly[i] * d.vy[i] + d.lz[i] * d.vz[i];
  if (wv >= cos_specular) return Region::kSpecular;
  if (lv >= cos_retro) return Region::kRetro;
  return Region::kOther;
}

}  // namespace anisofit
