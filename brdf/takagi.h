// Model T: the microfacet ellipsoid of Takagi, Yokoi, Tsuruoka, Kimura and Miyake,
// "A study of anisotropic reflection models" (eqs. 6-9; docs/models.md, "Model T").
//
// The share of microfacets whose normal points along a direction is the chord of an
// ellipsoid resting on the surface point, flattened along the scratches:
//   axes u = M (along the scratches), v = N x M (across them), w = N;
//   semi-axes (a, b, c), paper domain 0 < a <= b <= c.
// Only facets facing the half vector H reflect L into V, so lobe_T = chord(H.u, H.v, H.w).
// Near the peak a/c and b/c are the tangents of the lobe's half-width at half maximum
// along and across the scratches.
//
// Everything is in the local frame (frame.h). The scratch angle psi enters through its
// cosine and sine, computed once by the caller, so hot loops call no trig function.
#pragma once

#include "brdf/chord.h"
#include "brdf/frame.h"

namespace anisofit {

// d lobe_T / d (a, b, c, psi).
template <typename T>
struct TakagiGradient {
  T d_a, d_b, d_c, d_psi;
};

// Components of H in the facet-ellipsoid frame (u, v, w) for M = (cos psi, sin psi, 0).
template <typename T>
void takagi_frame_components(const Vec3<T>& h, const T& cos_psi, const T& sin_psi, T* hu, T* hv,
                             T* hw) {
  *hu = h.x() * cos_psi + h.y() * sin_psi;
  *hv = -h.x() * sin_psi + h.y() * cos_psi;
  *hw = h.z();
}

// lobe_T for a unit half vector h (local frame).
template <typename T>
T takagi_lobe(const Vec3<T>& h, const T& a, const T& b, const T& c, const T& cos_psi,
              const T& sin_psi) {
  T hu, hv, hw;
  takagi_frame_components(h, cos_psi, sin_psi, &hu, &hv, &hw);
  return chord(hu, hv, hw, a, b, c);
}

// lobe_T and its gradient. With hu = H.u, hv = H.v: d hu/d psi = hv, d hv/d psi = -hu.
template <typename T>
T takagi_lobe(const Vec3<T>& h, const T& a, const T& b, const T& c, const T& cos_psi,
              const T& sin_psi, TakagiGradient<T>* g) {
  T hu, hv, hw;
  takagi_frame_components(h, cos_psi, sin_psi, &hu, &hv, &hw);
  ChordGradient<T> cg;
  const T value = chord(hu, hv, hw, a, b, c, &cg);
  g->d_a = cg.d_s1;
  g->d_b = cg.d_s2;
  g->d_c = cg.d_s3;
  g->d_psi = cg.d_x1 * hv - cg.d_x2 * hu;
  return value;
}

// The semi-axes with their reciprocals, formed once for a pass over many half vectors, so
// that each lobe costs one division (the fitter's hot loop).
template <typename T>
struct TakagiAxes {
  T a, b, c;
  T inv_a, inv_b, inv_c;
  TakagiAxes(const T& a_in, const T& b_in, const T& c_in)
      : a(a_in), b(b_in), c(c_in), inv_a(T(1) / a_in), inv_b(T(1) / b_in), inv_c(T(1) / c_in) {}
};

// lobe_T and its gradient as above, with the reciprocals of the semi-axes precomputed: the
// same values to rounding (multiplications by reciprocals in place of divisions).
template <typename T>
inline T takagi_lobe(const Vec3<T>& h, const TakagiAxes<T>& axes, const T& cos_psi,
                     const T& sin_psi, TakagiGradient<T>* g) {
  T hu, hv, hw;
  takagi_frame_components(h, cos_psi, sin_psi, &hu, &hv, &hw);
  if (!(hw > T(0))) {
    *g = {T(0), T(0), T(0), T(0)};
    return T(0);
  }
  const T q1 = hu * axes.inv_a, q2 = hv * axes.inv_b, q3 = hw * axes.inv_c;
  const T inv_d = T(1) / (q1 * q1 + q2 * q2 + q3 * q3);
  const T phi = T(2) * q3 * inv_d;
  const T k = T(4) * q3 * inv_d * inv_d;  // as in chord(): 4 x3 / (s3 D^2)
  const T k1 = k * q1 * axes.inv_a, k2 = k * q2 * axes.inv_b;
  g->d_a = k1 * q1;
  g->d_b = k2 * q2;
  g->d_c = (k * q3 * q3 - phi) * axes.inv_c;
  g->d_psi = k2 * hu - k1 * hv;  // d_x1 = -k1, d_x2 = -k2
  return phi;
}

// lobe_T alone, with precomputed reciprocals.
template <typename T>
inline T takagi_lobe(const Vec3<T>& h, const TakagiAxes<T>& axes, const T& cos_psi,
                     const T& sin_psi) {
  T hu, hv, hw;
  takagi_frame_components(h, cos_psi, sin_psi, &hu, &hv, &hw);
  if (!(hw > T(0))) return T(0);
  const T q1 = hu * axes.inv_a, q2 = hv * axes.inv_b, q3 = hw * axes.inv_c;
  return T(2) * q3 / (q1 * q1 + q2 * q2 + q3 * q3);
}

}  // namespace anisofit
