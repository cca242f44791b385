// Small helpers shared by the brdf/ test suites: a seeded random source, random directions
// and shapes in the ranges the tests draw from, rotations, and the separation |m| of the
// model-O frame (ohira.h) from its singular configuration.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "brdf/frame.h"

namespace anisofit::test {

// Deterministic random source (the same draws on every run and platform using libstdc++).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  // Log-uniform on [lo, hi], lo > 0.
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  double sign() { return chance(0.5) ? 1.0 : -1.0; }

 private:
  std::mt19937_64 engine_;
};

// Direction with polar angle uniform in [theta_min, theta_max] degrees, azimuth uniform.
inline Vec3<double> random_direction(Rng& rng, double theta_min_deg, double theta_max_deg) {
  return direction_from_degrees(rng.uniform(theta_min_deg, theta_max_deg),
                                rng.uniform(-180.0, 180.0));
}

// Uniform on the unit sphere.
inline Vec3<double> random_unit(Rng& rng) {
  const double z = rng.uniform(-1.0, 1.0);
  const double phi = rng.uniform(-kPi, kPi);
  const double s = std::sqrt(1.0 - z * z);
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// Rodrigues rotation of v about the unit axis k by angle t (radians).
inline Vec3<double> rotate(const Vec3<double>& v, const Vec3<double>& k, double t) {
  return v * std::cos(t) + k.cross(v) * std::sin(t) + k * (k.dot(v) * (1.0 - std::cos(t)));
}

// A unit vector perpendicular to the unit vector n, in a random direction.
inline Vec3<double> random_perpendicular(Rng& rng, const Vec3<double>& n) {
  while (true) {
    const Vec3<double> r = random_unit(rng);
    const Vec3<double> p = r - r.dot(n) * n;
    if (p.norm() > 1e-3) return p.normalized();
  }
}

// Semi-axes in the ranges of docs/models.md's use: s1/s3 and s2/s3 in [0.02, 1] (log-uniform, so
// narrow lobes are as common as round ones), s3 in [0.5, 50].
struct Shape {
  double s1, s2, s3;
};
inline Shape random_shape(Rng& rng) {
  const double s3 = rng.log_uniform(0.5, 50.0);
  return {s3 * rng.log_uniform(0.02, 1.0), s3 * rng.log_uniform(0.02, 1.0), s3};
}

// |m| = |M - (M.W) W| for the scratch direction M = (cos psi, sin psi, 0) and the mirror
// direction W of l: the sine of the angle between W and the scratches. Model O's frame is
// singular where it vanishes.
inline double scratch_mirror_separation(const Vec3<double>& l, double psi) {
  const Vec3<double> w = mirror_direction(l);
  const Vec3<double> m_dir(std::cos(psi), std::sin(psi), 0.0);
  return (m_dir - m_dir.dot(w) * w).norm();
}

// A light direction whose mirror direction W is at angle delta (radians, small) from
// sign * M, tilted out of the horizontal plane in a random direction that keeps the light
// above the surface. Returns the light direction.
inline Vec3<double> light_near_scratch_mirror(Rng& rng, double psi, double delta, double sign) {
  const Vec3<double> m_dir(sign * std::cos(psi), sign * std::sin(psi), 0.0);
  const Vec3<double> n(0.0, 0.0, 1.0);
  const Vec3<double> across = n.cross(m_dir);
  const double beta = rng.uniform(-0.49 * kPi, 0.49 * kPi);  // keeps W.z > 0
  const Vec3<double> e = std::cos(beta) * n + std::sin(beta) * across;
  const Vec3<double> w = std::cos(delta) * m_dir + std::sin(delta) * e;
  return mirror_direction(w);  // the mirror is its own inverse
}

}  // namespace anisofit::test
