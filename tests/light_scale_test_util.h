// The samples the light-scale tests share: model T with a weak lobe (ks 2c = 0.2 against
// kd = 0.5) turned by psi = 20 deg, under four fixed lights (theta_i 30 and 50, phi_i 0 and
// 90), 1 % relative noise, the light at (30, 0) made `factor` times too bright.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/angles.h"
#include "samples/synthetic.h"

namespace anisofit::testing {

inline constexpr double kLightScaleTrueBc = 0.4, kLightScaleTruePsiDeg = 20.0;

inline ModelParams light_scale_truth() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.1, t.s2 = kLightScaleTrueBc, t.s3 = 1.0, t.ks[0] = 0.1, t.kd[0] = 0.5;
  t.psi = kLightScaleTruePsiDeg * kDegToRad;
  return t;
}

inline Design four_lights(std::size_t count = 400) {
  Design d;
  d.kind = DesignKind::kLights;
  d.light_theta = {30.0, 50.0};
  d.plane_phi_i = {0.0, 90.0};
  d.count = count;
  return d;
}

// `lights` false: the random design of as many samples instead (one light a sample).
inline Dataset four_light_samples(std::uint64_t seed, double factor, std::size_t count = 400,
                                  bool lights = true) {
  Design d = four_lights(count);
  if (!lights) d.kind = DesignKind::kRandom;
  Noise n;
  n.relative = 0.01;
  Dataset data = synthesize(light_scale_truth(), d, n, seed);
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data.theta_i[i] == 30.0 && data.phi_i[i] == 0.0) data.brdf[0][i] *= factor;
  }
  return data;
}

}  // namespace anisofit::testing
