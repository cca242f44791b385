// The chord of an ellipsoid resting on the origin (docs/models.md, "The chord of an ellipsoid").
//
// Ellipsoid with semi-axes (s1, s2, s3) along orthonormal axes (e1, e2, e3), touching the
// origin: x1^2/s1^2 + x2^2/s2^2 + (x3 - s3)^2/s3^2 = 1. The chord from the origin along a
// unit direction with components (x1, x2, x3) in that frame is
//
//   chord = 2 (x3 / s3) / D,  D = (x1/s1)^2 + (x2/s2)^2 + (x3/s3)^2,  for x3 > 0,
//   chord = 0                                                          for x3 <= 0.
//
// Its maximum is 2 s3 (along e3). It is homogeneous of degree 1 in (s1, s2, s3).
// Semi-axes must be positive and finite; callers validate them (see params.h).
#pragma once

#include "brdf/lobe_kernel.h"

namespace anisofit {

// Partial derivatives of the chord: with respect to the semi-axes and the direction
// components (the latter let callers chain through a moving frame).
template <typename T>
struct ChordGradient {
  T d_s1, d_s2, d_s3;  // d chord / d s_k
  T d_x1, d_x2, d_x3;  // d chord / d x_k (x treated as free components)
};

// The chord (chord_kernel, lobe_kernel.h, of the reciprocal semi-axes).
template <typename T>
T chord(const T& x1, const T& x2, const T& x3, const T& s1, const T& s2, const T& s3) {
  return chord_kernel<T, false>(x1, x2, x3, T(1) / s1, T(1) / s2, T(1) / s3, nullptr, nullptr);
}

// Chord and its gradient. For x3 <= 0 the chord is identically 0 in a neighbourhood
// (x3 < 0) and every derivative is 0; at x3 = 0 exactly the one-sided value 0 is used.
template <typename T>
T chord(const T& x1, const T& x2, const T& x3, const T& s1, const T& s2, const T& s3,
        ChordGradient<T>* g) {
  T d_s[3], d_x[3];
  const T phi = chord_kernel<T, true>(x1, x2, x3, T(1) / s1, T(1) / s2, T(1) / s3, d_s, d_x);
  *g = {d_s[0], d_s[1], d_s[2], d_x[0], d_x[1], d_x[2]};
  return phi;
}

}  // namespace anisofit
