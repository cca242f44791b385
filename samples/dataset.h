// A loaded, validated set of gonioreflectometer samples, structure-of-arrays.
//
// Angles (degrees, as given by the instrument) become local unit vectors once, when a sample
// is added, so nothing downstream calls trig functions per sample. Every array has size().
// Values are BRDFs in 1/sr (units.h converts to model intensity, I = f cos theta_i).
// sigma, when present, is the standard deviation of the BRDF value, also in 1/sr.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "brdf/frame.h"
#include "brdf/model.h"
#include "brdf/units.h"

namespace anisofit {

struct Dataset {
  int channels = 1;        // 1 or 3
  bool has_sigma = false;  // sigma arrays are filled (all channels) when true
  // sigma was estimated from residuals (a noise model), not measured: outputs say so.
  bool sigma_estimated = false;
  std::string source;  // file name or description, for messages and reports
  // The file's parametrisation has no azimuth of its own (MERL, isotropic ALTA): phi_i is a
  // convention (0) and only phi_o - phi_i was measured, so the scratch direction and the
  // anisotropic models cannot be identified from these samples.
  bool isotropic = false;

  // Angles in degrees as given: theta in [0, 90], phi any (0 along the scratch direction).
  std::vector<double> theta_i, phi_i, theta_o, phi_o;
  // Local unit vectors: light L, view V, half vector H.
  std::vector<double> lx, ly, lz, vx, vy, vz, hx, hy, hz;
  std::array<std::vector<double>, kMaxChannels> brdf;   // 1/sr
  std::array<std::vector<double>, kMaxChannels> sigma;  // 1/sr, only when has_sigma

  std::size_t size() const { return lx.size(); }
  bool empty() const { return lx.empty(); }
  // Whether every array holds size() samples (the brdf and sigma arrays of the channels in
  // use): the invariant add_sample and the readers keep, checked where a fit starts.
  bool coherent() const {
    const std::size_t n = size();
    for (const auto* a :
         {&theta_i, &phi_i, &theta_o, &phi_o, &ly, &lz, &vx, &vy, &vz, &hx, &hy, &hz}) {
      if (a->size() != n) return false;
    }
    for (int c = 0; c < channels; ++c) {
      if (brdf[c].size() != n || (has_sigma && sigma[c].size() != n)) return false;
    }
    return channels >= 1 && channels <= kMaxChannels;
  }
  // Room for n samples in every array. Throws Error ("out of memory: could not allocate ...
  // for one of the 17 arrays of n samples") when the memory is not there.
  void reserve(std::size_t n);

  // Appends a sample. values and sigmas hold `channels` numbers; sigmas may be null only
  // when has_sigma is false.
  void add_sample(double theta_i_deg, double phi_i_deg, double theta_o_deg, double phi_o_deg,
                  const double* values, const double* sigmas = nullptr);
  // Writes sample i < size() in place, exactly as add_sample would have appended it (for a
  // reader that sizes the arrays first and fills disjoint ranges of them from several
  // threads).
  void set_sample(std::size_t i, double theta_i_deg, double phi_i_deg, double theta_o_deg,
                  double phi_o_deg, const double* values, const double* sigmas = nullptr);

  Vec3<double> light(std::size_t i) const { return {lx[i], ly[i], lz[i]}; }
  Vec3<double> view(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3<double> half(std::size_t i) const { return {hx[i], hy[i], hz[i]}; }
  double cos_theta_i(std::size_t i) const { return lz[i]; }
  // Whether sample i carries intensity (theta_i < 90 deg): I = f cos theta_i is 0 at 90 deg
  // whatever f, so such samples tell a fit nothing and are left out of it.
  bool usable(std::size_t i) const { return lz[i] > kMinUsableCos; }
  static constexpr double kMinUsableCos = 1e-12;

  // Measured intensity (model units) and its standard deviation.
  double intensity(std::size_t i, int ch) const { return intensity_from_brdf(brdf[ch][i], lz[i]); }
  double sigma_intensity(std::size_t i, int ch) const {
    return intensity_from_brdf(sigma[ch][i], lz[i]);
  }

  // The samples whose indices are listed, in that order (for held-out splits).
  Dataset subset(const std::vector<std::size_t>& indices) const;
};

}  // namespace anisofit
