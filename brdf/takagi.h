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
// cosine and sine, computed once by the caller, so hot loops call no trig function. The
// arithmetic is takagi_kernel (lobe_kernel.h), shared with the vector pass and the shader.
#pragma once

#include "brdf/chord.h"
#include "brdf/frame.h"
#include "brdf/lobe_kernel.h"

namespace anisofit {

// d lobe_T / d (a, b, c, psi).
template <typename T>
struct TakagiGradient {
  T d_a, d_b, d_c, d_psi;
};

// lobe_T for a unit half vector h (local frame).
template <typename T>
T takagi_lobe(const Vec3<T>& h, const T& a, const T& b, const T& c, const T& cos_psi,
              const T& sin_psi) {
  return takagi_kernel<T, false>(h.x(), h.y(), h.z(), T(1) / a, T(1) / b, T(1) / c, cos_psi,
                                 sin_psi, nullptr);
}

// lobe_T and its gradient.
template <typename T>
T takagi_lobe(const Vec3<T>& h, const T& a, const T& b, const T& c, const T& cos_psi,
              const T& sin_psi, TakagiGradient<T>* g) {
  T grad[4];
  const T value = takagi_kernel<T, true>(h.x(), h.y(), h.z(), T(1) / a, T(1) / b, T(1) / c, cos_psi,
                                         sin_psi, grad);
  *g = {grad[0], grad[1], grad[2], grad[3]};
  return value;
}

// Model T for one set of parameters, evaluated over many half vectors (the fitter's hot
// loop): the reciprocals of the semi-axes and the cosine and sine of psi are formed once, so
// that each lobe costs one division; the values are takagi_lobe()'s exactly. The directions
// are those of every lobe type (l, v and the half vector h, unit, local frame); model T reads
// h alone.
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
    takagi_components(h.x(), h.y(), h.z(), cos_psi_, sin_psi_, x1, x2, x3);
  }

  T value(const Vec3<T>& /*l*/, const Vec3<T>& /*v*/, const Vec3<T>& h) const {
    return takagi_kernel<T, false>(h.x(), h.y(), h.z(), inv_a_, inv_b_, inv_c_, cos_psi_, sin_psi_,
                                   nullptr);
  }

  // The lobe and grad = d lobe / d (a, b, c, psi).
  T value_and_gradient(const Vec3<T>& /*l*/, const Vec3<T>& /*v*/, const Vec3<T>& h,
                       T grad[4]) const {
    return takagi_kernel<T, true>(h.x(), h.y(), h.z(), inv_a_, inv_b_, inv_c_, cos_psi_, sin_psi_,
                                  grad);
  }

 private:
  T inv_a_, inv_b_, inv_c_;
  T cos_psi_, sin_psi_;
};

}  // namespace anisofit
