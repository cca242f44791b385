// Angle constants and wrapping, one home for each convention.
#pragma once

#include <cmath>
#include <numbers>

namespace anisofit {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// Degrees into [0, 360), with no negative zero.
inline double wrap_degrees_360(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0.0) r += 360.0;
  if (r >= 360.0) r -= 360.0;
  return r + 0.0;
}

// Degrees into (-180, 180]. remainder(deg, 360) is deg - 360 n, n the integer nearest deg / 360
// (ties to even); within a turn and a half either way n is 0 or +-1 and deg -+ 360 is exact
// (Sterbenz's lemma), so the common case (a difference of two azimuths in [0, 360)) gives the
// same number without the library call, which a pass over every sample would feel.
inline double wrap_degrees_180(double deg) {
  double d;
  if (std::fabs(deg) <= 180.0) {
    d = deg;
  } else if (deg > 180.0 && deg < 540.0) {
    d = deg - 360.0;
  } else if (deg < -180.0 && deg > -540.0) {
    d = -(-deg - 360.0);  // -0 at -360, as remainder gives
  } else {
    d = std::remainder(deg, 360.0);
  }
  return d <= -180.0 ? d + 360.0 : d;
}

// Radians into (-pi, pi].
inline double wrap_radians_pi(double rad) {
  const double a = std::remainder(rad, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// A scratch direction psi (radians) into (-pi/2, pi/2]: psi and psi + pi are the same line.
inline double wrap_psi(double psi) { return psi - kPi * std::ceil((psi - 0.5 * kPi) / kPi); }

// |phi_o - phi_i| folded into [0, 180] degrees.
inline double azimuth_difference_deg(double phi_i_deg, double phi_o_deg) {
  return std::fabs(wrap_degrees_180(phi_o_deg - phi_i_deg));
}

}  // namespace anisofit
