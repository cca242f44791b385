// The lobes of models T and O written once, for every evaluator: the scalar functions of
// takagi.h, ohira.h and chord.h (double, and ceres::Jet in the gradient tests), the vector
// pass's lanes (fit/vector_pass.cc: four samples at a time) and the exported shader
// (export/explorer.cc: the same arithmetic recorded as a GLSL program). As in Mitsuba 3's
// microfacet code, one templated body serves scalar and SIMD types.
//
// The bodies are branch-free: where a formula has cases (the chord below the horizon, model
// O's singular frame) both sides are computed and one is kept by selection, so that four lanes
// or a shader take the same path. Every number type S comes with LobeMath<S>: how to make a
// constant, select between two values by a mask (the type a comparison of two S gives), and
// take a square root. The primary template serves scalars, whose masks are bool; the vector
// pass and the shader specialise it.
//
// The semi-axes enter as their reciprocals, formed once by the caller for many samples, so
// that a lobe costs one division. Directions are given by their components in the local frame
// (frame.h); psi by its cosine and sine.
#pragma once

#include <cmath>

namespace anisofit {

#if defined(__GNUC__)
#define ANISOFIT_KERNEL [[gnu::always_inline]] inline
#else
#define ANISOFIT_KERNEL inline
#endif

template <class S>
struct LobeMath {
  static S constant(double c) { return S(c); }
  static S select(bool mask, const S& if_true, const S& if_false) {
    return mask ? if_true : if_false;
  }
  static S sqrt(const S& x) {
    using std::sqrt;
    return sqrt(x);
  }
};

// The models' threshold for model O's singular frame (ohira.h): below it |m| is taken as 0.
inline constexpr double kOhiraSingularFrame = 1e-10;

// The chord of an ellipsoid resting on the origin (chord.h) along a unit direction with
// components (x1, x2, x3) in the ellipsoid's frame, the semi-axes given by their reciprocals:
//   chord = 2 q3 / D, q_k = x_k / s_k, D = q1^2 + q2^2 + q3^2, for x3 > 0; 0 for x3 <= 0.
// With kGradient, d_s[k] = d chord / d s_k and d_x[k] = d chord / d x_k (0 below the
// horizon, and at x3 = 0 the one-sided value 0). With k = 4 q3 / (s3 D^2):
//   d_s1 = k q1^2 / s1, d_s2 = k q2^2 / s2, d_s3 = (k q3^2 - chord) / s3,
//   d_x1 = -k q1 / s1,  d_x2 = -k q2 / s2,  d_x3 = (2 / D - k q3) / s3.
template <class S, bool kGradient>
ANISOFIT_KERNEL S chord_kernel(const S& x1, const S& x2, const S& x3, const S& inv_s1,
                               const S& inv_s2, const S& inv_s3, S d_s[3], S d_x[3]) {
  using M = LobeMath<S>;
  const S zero = M::constant(0.0);
  const S q1 = x1 * inv_s1, q2 = x2 * inv_s2, q3 = x3 * inv_s3;
  const S inv_d = M::constant(1.0) / (q1 * q1 + q2 * q2 + q3 * q3);
  const auto lit = x3 > zero;
  const S phi = M::select(lit, M::constant(2.0) * q3 * inv_d, zero);
  if constexpr (kGradient) {
    const S k = M::select(lit, M::constant(4.0) * q3 * inv_d * inv_d, zero);
    const S k1 = k * q1 * inv_s1, k2 = k * q2 * inv_s2;
    d_s[0] = k1 * q1;
    d_s[1] = k2 * q2;
    d_s[2] = (k * q3 * q3 - phi) * inv_s3;
    d_x[0] = -k1;
    d_x[1] = -k2;
    d_x[2] = M::select(lit, (M::constant(2.0) * inv_d - k * q3) * inv_s3, zero);
  }
  return phi;
}

// Model T (takagi.h): the components of the half vector h in the ellipsoid's frame
// u = M = (cos psi, sin psi, 0), v = N x M, w = N.
template <class S>
ANISOFIT_KERNEL void takagi_components(const S& hx, const S& hy, const S& hz, const S& cos_psi,
                                       const S& sin_psi, S* hu, S* hv, S* hw) {
  *hu = hx * cos_psi + hy * sin_psi;
  *hv = hy * cos_psi - hx * sin_psi;
  *hw = hz;
}

// lobe_T = chord(h.u, h.v, h.w); with kGradient, grad = d lobe_T / d (a, b, c, psi), the
// frame turning with psi as d hu / d psi = hv, d hv / d psi = -hu.
template <class S, bool kGradient>
ANISOFIT_KERNEL S takagi_kernel(const S& hx, const S& hy, const S& hz, const S& inv_a,
                                const S& inv_b, const S& inv_c, const S& cos_psi, const S& sin_psi,
                                S grad[4]) {
  S hu, hv, hw;
  takagi_components(hx, hy, hz, cos_psi, sin_psi, &hu, &hv, &hw);
  S d_x[3];
  const S value = chord_kernel<S, kGradient>(hu, hv, hw, inv_a, inv_b, inv_c, grad, d_x);
  if constexpr (kGradient) grad[3] = d_x[0] * hv - d_x[1] * hu;
  return value;
}

// Model O's frame (ohira.h) for the light l and M = (cos psi, sin psi, 0):
//   W = (-lx, -ly, lz), the mirror direction; m = M - (M.W) W; U = m / |m|; V_O = W x U;
// where |m| < kOhiraSingularFrame, U = N - (N.W) W normalised (`singular`), whose turn with
// psi is taken as 0. inv_m = 1 / |m| (1 where singular), for the turn of the frame.
template <class S>
struct OhiraFrameOf {
  S u[3], o[3], w[3];
  S inv_m;
  decltype(S() < S()) singular;
};

template <class S>
ANISOFIT_KERNEL OhiraFrameOf<S> ohira_frame_kernel(const S& lx, const S& ly, const S& lz,
                                                   const S& cos_psi, const S& sin_psi) {
  using M = LobeMath<S>;
  const S one = M::constant(1.0);
  OhiraFrameOf<S> f;
  f.w[0] = -lx, f.w[1] = -ly, f.w[2] = lz;
  const S* w = f.w;
  const S mw = w[0] * cos_psi + w[1] * sin_psi;
  const S m1 = cos_psi - mw * w[0], m2 = sin_psi - mw * w[1], m3 = -(mw * w[2]);
  const S m_norm = M::sqrt(m1 * m1 + m2 * m2 + m3 * m3);
  f.singular = m_norm < M::constant(kOhiraSingularFrame);
  // The fallback: N projected perpendicular to W (N.W = w3); never of length 0 where used.
  const S n1 = -(w[2] * w[0]), n2 = -(w[2] * w[1]), n3 = one - w[2] * w[2];
  const S n_norm = M::sqrt(n1 * n1 + n2 * n2 + n3 * n3);
  f.inv_m = one / M::select(f.singular, one, m_norm);
  const S inv_n = one / M::select(f.singular, n_norm, one);
  f.u[0] = M::select(f.singular, n1 * inv_n, m1 * f.inv_m);
  f.u[1] = M::select(f.singular, n2 * inv_n, m2 * f.inv_m);
  f.u[2] = M::select(f.singular, n3 * inv_n, m3 * f.inv_m);
  const S* u = f.u;
  f.o[0] = w[1] * u[2] - w[2] * u[1];
  f.o[1] = w[2] * u[0] - w[0] * u[2];
  f.o[2] = w[0] * u[1] - w[1] * u[0];
  return f;
}

template <class S>
ANISOFIT_KERNEL S dot3(const S a[3], const S& x, const S& y, const S& z) {
  return a[0] * x + a[1] * y + a[2] * z;
}

// lobe_O = chord(V.U, V.V_O, V.W); with kGradient, grad = d lobe_O / d (p, q, r, psi), the
// frame turning with psi: dM = (-sin psi, cos psi, 0), dm = dM - (dM.W) W,
// dU = (dm - U (U.dm)) / |m|, dV_O = W x dU (W does not depend on psi); 0 where singular.
template <class S, bool kGradient>
ANISOFIT_KERNEL S ohira_kernel(const S& lx, const S& ly, const S& lz, const S& vx, const S& vy,
                               const S& vz, const S& inv_p, const S& inv_q, const S& inv_r,
                               const S& cos_psi, const S& sin_psi, S grad[4]) {
  using M = LobeMath<S>;
  const OhiraFrameOf<S> f = ohira_frame_kernel(lx, ly, lz, cos_psi, sin_psi);
  const S x1 = dot3(f.u, vx, vy, vz), x2 = dot3(f.o, vx, vy, vz), x3 = dot3(f.w, vx, vy, vz);
  S d_x[3];
  const S value = chord_kernel<S, kGradient>(x1, x2, x3, inv_p, inv_q, inv_r, grad, d_x);
  if constexpr (kGradient) {
    const S* w = f.w;
    const S* u = f.u;
    const S dmw = w[1] * cos_psi - w[0] * sin_psi;
    const S dm1 = -sin_psi - dmw * w[0], dm2 = cos_psi - dmw * w[1], dm3 = -(dmw * w[2]);
    const S udm = u[0] * dm1 + u[1] * dm2 + u[2] * dm3;
    const S du[3] = {(dm1 - u[0] * udm) * f.inv_m, (dm2 - u[1] * udm) * f.inv_m,
                     (dm3 - u[2] * udm) * f.inv_m};
    const S d_o[3] = {w[1] * du[2] - w[2] * du[1], w[2] * du[0] - w[0] * du[2],
                      w[0] * du[1] - w[1] * du[0]};
    const S turn = d_x[0] * dot3(du, vx, vy, vz) + d_x[1] * dot3(d_o, vx, vy, vz);
    grad[3] = M::select(f.singular, M::constant(0.0), turn);
  }
  return value;
}

}  // namespace anisofit
