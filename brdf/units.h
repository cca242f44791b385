// The one place where measured BRDF values and model intensities meet.
//
// A gonioreflectometer reports the BRDF f in 1/sr. The models compute the intensity I,
// reflected radiance per unit beam irradiance (the paper's colour C for a light of unit
// intensity). They are related by I = f cos(theta_i). At theta_i = 90 deg the intensity of
// every sample is 0 and the BRDF of a model is undefined (returned as infinity or NaN).
#pragma once

namespace anisofit {

inline double intensity_from_brdf(double brdf, double cos_theta_i) { return brdf * cos_theta_i; }

inline double brdf_from_intensity(double intensity, double cos_theta_i) {
  return intensity / cos_theta_i;
}

}  // namespace anisofit
