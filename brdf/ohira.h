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
#pragma once

#include <cmath>

#include "brdf/chord.h"
#include "brdf/frame.h"

namespace anisofit {

inline constexpr double kOhiraSingularFrame = 1e-10;

// d lobe_O / d (p, q, r, psi).
template <typename T>
struct OhiraGradient {
  T d_p, d_q, d_r, d_psi;
};

// The frame (U, V_O, W) of model O for light direction l and M = (cos psi, sin psi, 0).
// Returns |m|; when it is below kOhiraSingularFrame the fallback frame is returned.
template <typename T>
T ohira_frame(const Vec3<T>& l, const T& cos_psi, const T& sin_psi, Vec3<T>* u, Vec3<T>* vo,
              Vec3<T>* w) {
  using std::sqrt;
  *w = mirror_direction(l);
  const Vec3<T> m_dir(cos_psi, sin_psi, T(0));
  const Vec3<T> m = m_dir - m_dir.dot(*w) * (*w);
  const T m_norm = sqrt(m.squaredNorm());
  if (m_norm < T(kOhiraSingularFrame)) {
    const Vec3<T> n(T(0), T(0), T(1));
    const Vec3<T> fallback = n - n.dot(*w) * (*w);
    *u = fallback / sqrt(fallback.squaredNorm());
  } else {
    *u = m / m_norm;
  }
  *vo = w->cross(*u);
  return m_norm;
}

template <typename T>
T ohira_lobe(const Vec3<T>& l, const Vec3<T>& v, const T& p, const T& q, const T& r,
             const T& cos_psi, const T& sin_psi) {
  Vec3<T> u, vo, w;
  ohira_frame(l, cos_psi, sin_psi, &u, &vo, &w);
  return chord(v.dot(u), v.dot(vo), v.dot(w), p, q, r);
}

// lobe_O and its gradient. The psi derivative follows the moving frame:
//   dM = (-sin psi, cos psi, 0), dm = dM - (dM.W) W, dU = (dm - U (U.dm)) / |m|,
//   dV_O = W x dU, and W does not depend on psi.
template <typename T>
T ohira_lobe(const Vec3<T>& l, const Vec3<T>& v, const T& p, const T& q, const T& r,
             const T& cos_psi, const T& sin_psi, OhiraGradient<T>* g) {
  Vec3<T> u, vo, w;
  const T m_norm = ohira_frame(l, cos_psi, sin_psi, &u, &vo, &w);
  const T x3 = v.dot(w);
  if (!(x3 > T(0))) {
    *g = {T(0), T(0), T(0), T(0)};
    return T(0);
  }
  ChordGradient<T> cg;
  const T value = chord(v.dot(u), v.dot(vo), x3, p, q, r, &cg);
  g->d_p = cg.d_s1;
  g->d_q = cg.d_s2;
  g->d_r = cg.d_s3;
  if (m_norm < T(kOhiraSingularFrame)) {
    g->d_psi = T(0);
  } else {
    const Vec3<T> dm_dir(-sin_psi, cos_psi, T(0));
    const Vec3<T> dm = dm_dir - dm_dir.dot(w) * w;
    const Vec3<T> du = (dm - u * u.dot(dm)) / m_norm;
    const Vec3<T> dvo = w.cross(du);
    g->d_psi = cg.d_x1 * v.dot(du) + cg.d_x2 * v.dot(dvo);
  }
  return value;
}

// Model O for one set of parameters, evaluated over many directions: the cosine and sine of
// psi formed once. The frame follows the light, so nothing else is shared between samples.
// The directions are those of every lobe type (l, v and the half vector h, unit, local
// frame); model O reads l and v.
template <typename T>
class OhiraLobe {
 public:
  OhiraLobe(const T& p, const T& q, const T& r, const T& psi) : p_(p), q_(q), r_(r) {
    using std::cos;
    using std::sin;
    cos_psi_ = cos(psi), sin_psi_ = sin(psi);
  }

  // The components of v in the frame (U, V_O, W), whose chord is the lobe.
  void chord_components(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/, T* x1, T* x2,
                        T* x3) const {
    Vec3<T> u, vo, w;
    ohira_frame(l, cos_psi_, sin_psi_, &u, &vo, &w);
    *x1 = v.dot(u), *x2 = v.dot(vo), *x3 = v.dot(w);
  }

  T value(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/) const {
    return ohira_lobe(l, v, p_, q_, r_, cos_psi_, sin_psi_);
  }

  // The lobe and grad = d lobe / d (p, q, r, psi).
  T value_and_gradient(const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& /*h*/, T grad[4]) const {
    OhiraGradient<T> g;
    const T value = ohira_lobe(l, v, p_, q_, r_, cos_psi_, sin_psi_, &g);
    grad[0] = g.d_p, grad[1] = g.d_q, grad[2] = g.d_r, grad[3] = g.d_psi;
    return value;
  }

 private:
  T p_, q_, r_;
  T cos_psi_, sin_psi_;
};

}  // namespace anisofit
