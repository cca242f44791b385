// Angular regions of a measurement, used to report errors where they arise.
//
//   grazing_same_side  theta_i >= 70, theta_o >= 70 and |phi_o - phi_i| <= 60 degrees:
//                      light and eye low on the same side (docs/models.md claim 2). Model O is
//                      exactly 0 there; model T is not.
//   specular           eye within 10 degrees of the mirror direction of the light
//   retro              eye within 10 degrees of the light
//   other              everything else
// A sample belongs to the first region of this list that contains it.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "core/angles.h"
#include "samples/dataset.h"

namespace anisofit {

enum class Region { kGrazingSameSide = 0, kSpecular = 1, kRetro = 2, kOther = 3 };
inline constexpr int kNumRegions = 4;
inline constexpr std::array<Region, kNumRegions> kRegions = {
    Region::kGrazingSameSide, Region::kSpecular, Region::kRetro, Region::kOther};

inline constexpr double kGrazingThetaDeg = 70.0;
inline constexpr double kGrazingDeltaPhiDeg = 60.0;
inline constexpr double kSpecularConeDeg = 10.0;
inline constexpr double kRetroConeDeg = 10.0;

std::string_view region_name(Region r);

bool is_grazing_same_side(double theta_i_deg, double phi_i_deg, double theta_o_deg,
                          double phi_o_deg);

Region classify_sample(const Dataset& data, std::size_t i);

// classify_sample() of samples [begin, end) into out[0 ... end - begin - 1], the same
// arithmetic in loops a pass over many samples runs faster: the cones for every sample
// first, then the grazing test where both polar angles reach kGrazingThetaDeg.
void classify_samples(const Dataset& data, std::size_t begin, std::size_t end, Region* out);

}  // namespace anisofit
