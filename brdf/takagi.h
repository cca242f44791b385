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

}  // namespace anisofit
