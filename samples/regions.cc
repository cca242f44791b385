#include "samples/regions.h"

#include <algorithm>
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

namespace {

// Cones by dot products of unit vectors: angle <= A exactly when cos(angle) >= cos(A).
const double kCosSpecular = std::cos(kSpecularConeDeg * kDegToRad);
const double kCosRetro = std::cos(kRetroConeDeg * kDegToRad);

inline Region cone_region(const Dataset& d, std::size_t i) {
  const double lv = d.lx[i] * d.vx[i] + d.ly[i] * d.vy[i] + d.lz[i] * d.vz[i];
  const double wv = -d.lx[i] * d.vx[i] - d.ly[i] * d.vy[i] + d.lz[i] * d.vz[i];
  if (wv >= kCosSpecular) return Region::kSpecular;
  if (lv >= kCosRetro) return Region::kRetro;
  return Region::kOther;
}

inline bool grazing_at(const Dataset& d, std::size_t i) {
  return is_grazing_same_side(d.theta_i[i], d.phi_i[i], d.theta_o[i], d.phi_o[i]);
}

}  // namespace

Region classify_sample(const Dataset& d, std::size_t i) {
  if (grazing_at(d, i)) return Region::kGrazingSameSide;
  return cone_region(d, i);
}

void classify_samples(const Dataset& d, std::size_t begin, std::size_t end, Region* out) {
  // Without branches a processor mispredicts: the cones by selection, and the samples where
  // both polar angles reach kGrazingThetaDeg (is_grazing_same_side's first test) listed for
  // the azimuth test after.
  const double *lx = d.lx.data(), *ly = d.ly.data(), *lz = d.lz.data();
  const double *vx = d.vx.data(), *vy = d.vy.data(), *vz = d.vz.data();
  const double *theta_i = d.theta_i.data(), *theta_o = d.theta_o.data();
  constexpr std::size_t kChunk = 256;
  std::size_t candidates[kChunk];
  for (std::size_t chunk = begin; chunk < end; chunk += kChunk) {
    const std::size_t chunk_end = std::min(end, chunk + kChunk);
    Region* o = out + (chunk - begin);
    for (std::size_t i = chunk; i < chunk_end; ++i) {
      const double lv = lx[i] * vx[i] + ly[i] * vy[i] + lz[i] * vz[i];
      const double wv = -lx[i] * vx[i] - ly[i] * vy[i] + lz[i] * vz[i];
      const Region r = lv >= kCosRetro ? Region::kRetro : Region::kOther;
      o[i - chunk] = wv >= kCosSpecular ? Region::kSpecular : r;
    }
    std::size_t m = 0;
    for (std::size_t i = chunk; i < chunk_end; ++i) {
      candidates[m] = i;
      m += static_cast<std::size_t>((theta_i[i] >= kGrazingThetaDeg) &
                                    (theta_o[i] >= kGrazingThetaDeg));
    }
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = candidates[k];
      if (grazing_at(d, i)) out[i - begin] = Region::kGrazingSameSide;
    }
  }
}

}  // namespace anisofit
