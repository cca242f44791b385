// Model O: Ohira's ellipsoid of reflected intensity around the mirror direction, as
// described in section 2 (eqs. 1-5) of Takagi et al., "A study of anisotropic reflection
// models" (docs/models.md, "Model O").
//
// The reflected intensity is the chord of an ellipsoid resting on the surface point whose
// long axis is the mirror direction of L:
//   W = 2 (N.L) N - L;  m = M - (M.W) W,  U = m / |m|;  V_O = W x U;
//   semi-axes (p, q, r) along (U, V_O, W), paper domain p != q, p, q < r;
//   lobe_O = chord(V.U, V.V_O, V.W) for the view direction V.
// lobe_O is exactly 0 whenever the eye is 90 degrees or more from the mirror direction.
//
// Singular frame: |m| -> 0 when W is parallel to the scratch direction M, which happens
// only at grazing incidence (theta_i -> 90 deg) with the light along +-M. There the frame
// (U, V_O) turns by up to 180 degrees for an arbitrarily small change of L: the model itself
// is discontinuous. Below kOhiraSingularFrame the frame is taken as U = N projected
// perpendicular to W (for W horizontal that is N itself) and d/d psi is reported as 0.
// Above it the formulas are used as they are; the psi derivative grows like 1/|m|.
//
// The arithmetic is ohira_kernel (lobe_kernel.h), shared with the vector pass and the shader.
#pragma once

#include <cmath>

#include "brdf/chord.h"
#include "brdf/frame.h"
#include "brdf/lobe_kernel.h"

namespace anisofit {

// d lobe_O / d (p, q, r, psi).
template <typename T>
struct OhiraGradient {
  T d_p, d_q, d_r, d_psi;
};

template <typename T>
T ohira_lobe(const Vec3<T>& l, const Vec3<T>& v, const T& p, const T& q, const T& r,
             const T& cos_psi, const T& sin_psi) {
  return ohira_kernel<T, false>(l.x(), l.y(), l.z(), v.x(), v.y(), v.z(), T(1) / p, T(1) / q,
                                T(1) / r, cos_psi, sin_psi, nullptr);
}

// lobe_O and its gradient (the psi derivative follows the moving frame; lobe_kernel.h).
template <typename T>
T ohira_lobe(const Vec3<T>& l, const Vec3<T>& v, const T& p, const T& q, const T& r,
             const T& cos_psi, const T& sin_psi, OhiraGradient<T>* g) {
  T grad[4];
  const T value = ohira_kernel<T, true>(l.x(), l.y(), l.z(), v.x(), v.y(), v.z(), T(1) / p,
                                        T(1) / q, T(1) / r, cos_psi, sin_psi, grad);
  *g = {grad[0], grad[1], grad[2], grad[3]};
  return value;
}

// Model O for one set of parameters, evaluated over many directions: the reciprocals of the
// semi-axes and the cosine and sine of psi formed once; the values are ohira_lobe()'s exactly.
// The frame follows the light, so nothing else is shared between samples. The directions are
// those of every lobe type (l, v and the half vector h, unit, local frame); model O reads l
// and v.
template <typename T>
class OhiraLobe {
 public:
  OhiraLobe(const T& p, const T& q, const T& r, const T& psi) {
    using std::cos;
    using std::sin;
    inv_p_ = T(1) / p, inv_q_ = T(1) / q, inv_r_ = T(1) / r;
    cos_psi_ = cos(psi), sin_psi_ = sin(psi);
  }

  // The components of v in the frame (U, V_O, W), whose chord is the lobe.
  void chord_components(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/, T* x1, T* x2,
                        T* x3) const {
    const OhiraFrameOf<T> f = ohira_frame_kernel(l.x(), l.y(), l.z(), cos_psi_, sin_psi_);
    *x1 = dot3(f.u, v.x(), v.y(), v.z());
    *x2 = dot3(f.o, v.x(), v.y(), v.z());
    *x3 = dot3(f.w, v.x(), v.y(), v.z());
  }

  T value(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/) const {
    return ohira_kernel<T, false>(l.x(), l.y(), l.z(), v.x(), v.y(), v.z(), inv_p_, inv_q_, inv_r_,
                                  cos_psi_, sin_psi_, nullptr);
  }

  // The lobe and grad = d lobe / d (p, q, r, psi).
  T value_and_gradient(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/, T grad[4]) const {
    return ohira_kernel<T, true>(l.x(), l.y(), l.z(), v.x(), v.y(), v.z(), inv_p_, inv_q_, inv_r_,
                                 cos_psi_, sin_psi_, grad);
  }

 private:
  T inv_p_, inv_q_, inv_r_;
  T cos_psi_, sin_psi_;
};

}  // namespace anisofit
