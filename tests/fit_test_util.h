// Shared helpers for the fitting tests: random true parameters and gauge-invariant errors.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "brdf/params.h"
#include "fit/result.h"
#include "samples/synthetic.h"

namespace anisofit::testing {

// Log-uniform draw in [lo, hi].
inline double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return lo * std::pow(hi / lo, u(rng));
}

// Random true parameters in the gauge s3 = 1: s1/s3 in [0.02, 1], s2/s3 in [s1/s3, 1] for
// takagi (any order for ohira, which has no swap symmetry), psi in (-90, 90], kd in [0, 1].
inline ModelParams random_truth(std::mt19937_64& rng, Lobe lobe, bool with_psi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ModelParams p = ModelParams::defaults(lobe);
  p.s3 = 1.0;
  p.s1 = log_uniform(rng, 0.02, 1.0);
  p.s2 = log_uniform(rng, lobe == Lobe::kTakagi ? p.s1 : 0.02, 1.0);
  p.psi = with_psi ? (90.0 - 180.0 * u(rng)) * kDegToRad : 0.0;
  p.ks[0] = log_uniform(rng, 0.2, 5.0);
  p.kd[0] = u(rng);
  return p;
}

// The reference surface of the stability map ("clean"): model T with a/c 0.05, b/c 0.25,
// ks 0.5, kd 0.1, psi 0, sampled by `count` random geometries under `noise`.
inline ModelParams reference_truth() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.05, t.s2 = 0.25, t.s3 = 1.0, t.ks[0] = 0.5, t.kd[0] = 0.1;
  return t;
}
inline Dataset reference_samples(std::size_t count, const Noise& noise, std::uint64_t seed) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = count;
  return synthesize(reference_truth(), d, noise, seed);
}

// Largest error of the gauge-invariant quantities s1/s3, s2/s3, ks*s3 (relative) and kd
// (absolute, kd is of order 1), over the channels. psi is compared separately (its
// error is meaningful only when the lobe is anisotropic).
struct InvariantErrors {
  double ratio1 = 0, ratio2 = 0, ks_scale = 0, kd = 0, psi_deg = 0;
  double max_shape() const { return std::max({ratio1, ratio2, ks_scale, kd}); }
};

inline double psi_difference_deg(double a, double b) {  // modulo 180 degrees
  double d = std::fmod(std::fabs(a - b) * kRadToDeg, 180.0);
  return std::min(d, 180.0 - d);
}

inline InvariantErrors invariant_errors(const ModelParams& fitted, const ModelParams& truth) {
  InvariantErrors e;
  auto rel = [](double x, double t) { return std::fabs(x / t - 1.0); };
  e.ratio1 = rel(fitted.s1 / fitted.s3, truth.s1 / truth.s3);
  e.ratio2 = rel(fitted.s2 / fitted.s3, truth.s2 / truth.s3);
  for (int c = 0; c < truth.channels; ++c) {
    e.ks_scale = std::max(e.ks_scale, rel(fitted.ks[c] * fitted.s3, truth.ks[c] * truth.s3));
    e.kd = std::max(e.kd, std::fabs(fitted.kd[c] - truth.kd[c]));
  }
  e.psi_deg = psi_difference_deg(fitted.psi, truth.psi);
  return e;
}

inline std::string describe(const ModelParams& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "s1/s3=%.5g s2/s3=%.5g ks*s3=%.5g kd=%.5g psi=%.4g deg",
                p.s1 / p.s3, p.s2 / p.s3, p.ks[0] * p.s3, p.kd[0], p.psi * kRadToDeg);
  return buf;
}

// Whether one of the result's warnings contains `text`.
inline bool has_warning(const FitResult& r, const std::string& text) {
  for (const Warning& w : r.warnings) {
    if (warning_message(w).find(text) != std::string::npos) return true;
  }
  return false;
}

// Whether the result carries a warning with this code.
inline bool has_warning(const FitResult& r, WarningCode code) {
  for (const Warning& w : r.warnings) {
    if (w.code == code) return true;
  }
  return false;
}

// The warnings as sentences, for failure messages.
inline std::string warning_list(const FitResult& r) {
  std::string out;
  for (const Warning& w : r.warnings) out += "[" + warning_message(w) + "] ";
  return out;
}

// The value of a region's relative error in a result.
inline double relative_error(const FitResult& r, Region region) {
  return r.by_region[static_cast<int>(region)].relative_error;
}

}  // namespace anisofit::testing
