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

#include <cmath>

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

// Model T for one set of parameters, evaluated over many half vectors (the fitter's hot
// loop): the reciprocals of the semi-axes and the cosine and sine of psi are formed once, so
// that each lobe costs one division. The same values as takagi_lobe() above to rounding
// (multiplications by reciprocals in place of divisions). The directions are those of every
// lobe type (l, v and the half vector h, unit, local frame); model T reads h alone.
template <typename T>
class TakagiLobe {
 public:
  TakagiLobe(const T& a, const T& b, const T& c, const T& psi) {
    using std::cos;
    using std::sin;
    inv_a_ = T(1) / a, inv_b_ = T(1) / b, inv_c_ = T(1) / c;
    cos_psi_ = cos(psi), sin_psi_ = sin(psi);
  }

  // The components of h in the ellipsoid's frame (u, v, w), whose chord is the lobe.
  void chord_components(const Vec3<T>& /*l*/, const Vec3<T>& /*v*/, const Vec3<T>& h, T* x1, T* x2,
                        T* x3) const {
    takagi_frame_components(h, cos_psi_, sin_psi_, x1, x2, x3);
  }

  T value(const Vec3<T>& /*l*/, const Vec3<T>& /*v*/, const Vec3<T>& h) const {
    T hu, hv, hw;
    takagi_frame_components(h, cos_psi_, sin_psi_, &hu, &hv, &hw);
    if (!(hw > T(0))) return T(0);
    const T q1 = hu * inv_a_, q2 = hv * inv_b_, q3 = hw * inv_c_;
    return T(2) * q3 / (q1 * q1 + q2 * q2 + q3 * q3);
  }

  // The lobe and grad = d lobe / d (a, b, c, psi).
  T value_and_gradient(const Vec3<T>& /*l*/, const Vec3<T>& /*v*/, const Vec3<T>& h,
                       T grad[4]) const {
    T hu, hv, hw;
    takagi_frame_components(h, cos_psi_, sin_psi_, &hu, &hv, &hw);
    if (!(hw > T(0))) {
      grad[0] = grad[1] = grad[2] = grad[3] = T(0);
      return T(0);
    }
    const T q1 = hu * inv_a_, q2 = hv * inv_b_, q3 = hw * inv_c_;
    const T inv_d = T(1) / (q1 * q1 + q2 * q2 + q3 * q3);
    const T phi = T(2) * q3 * inv_d;
    const T k = T(4) * q3 * inv_d * inv_d;  // as in chord(): 4 x3 / (s3 D^2)
    const T k1 = k * q1 * inv_a_, k2 = k * q2 * inv_b_;
    grad[0] = k1 * q1;
    grad[1] = k2 * q2;
    grad[2] = (k * q3 * q3 - phi) * inv_c_;
    grad[3] = k2 * hu - k1 * hv;  // d_x1 = -k1, d_x2 = -k2
    return phi;
  }

 private:
  T inv_a_, inv_b_, inv_c_;
  T cos_psi_, sin_psi_;
};

}  // namespace anisofit
