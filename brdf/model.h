// The full reflection model of one surface point (paper eq. 7, docs/models.md "Frames and
// conventions"), for either lobe:
//
//   I = ka + kd max(0, cos theta_i) + ks lobe(L, V)          per colour channel,
//
// lobe = lobe_T (takagi.h) or lobe_O (ohira.h). Shape parameters (s1, s2, s3, psi) are
// shared by every channel; ks, kd and ka are per channel (1 or 3 channels).
//
// Parameter vector layout ("full parameters"), used by the gradient and by the fitter:
//   x[0..2]          s1, s2, s3  = (a, b, c) for takagi, (p, q, r) for ohira
//   x[3]             psi, radians
//   x[4 + ch]        ks of channel ch
//   x[4 + C + ch]    kd of channel ch
//   x[4 + 2C + ch]   ka of channel ch           (C = number of channels)
#pragma once

#include <array>
#include <cmath>

#include "brdf/frame.h"
#include "brdf/ohira.h"
#include "brdf/takagi.h"
#include "core/check.h"

namespace anisofit {

enum class Lobe { kTakagi, kOhira };

// Where each parameter is in a one-channel full parameter vector. The shape (s1, s2, s3, psi)
// comes first and is shared by the channels; with C channels the coefficients of channel ch
// are at index_ks/kd/ka(C, ch) below.
enum FullIndex : int { kIndexS1, kIndexS2, kIndexS3, kIndexPsi, kIndexKs, kIndexKd, kIndexKa };
inline constexpr int kNumShapeParams = kIndexKs;  // s1, s2, s3, psi
inline constexpr int kMaxChannels = 3;
inline constexpr int num_full_params(int channels) { return kNumShapeParams + 3 * channels; }
inline constexpr int index_ks(int channels, int ch) {
  (void)channels;
  return kNumShapeParams + ch;
}
inline constexpr int index_kd(int channels, int ch) { return kNumShapeParams + channels + ch; }
inline constexpr int index_ka(int channels, int ch) { return kNumShapeParams + 2 * channels + ch; }
static_assert(index_ks(1, 0) == kIndexKs && index_kd(1, 0) == kIndexKd &&
              index_ka(1, 0) == kIndexKa && num_full_params(1) == kIndexKa + 1);

// max(0, cos theta_i) for the light's z component: the diffuse term's factor.
template <typename T>
T diffuse_cosine(const T& lz) {
  return lz > T(0) ? lz : T(0);
}

// I = ka + kd max(0, cos theta_i) + ks lobe of one channel, the model's sum written once.
template <typename T>
T channel_intensity(const T& ka, const T& kd, const T& ks, const T& cos_i, const T& lobe) {
  return ka + kd * cos_i + ks * lobe;
}

// The same from full parameters x of `channels` channels, for channel ch.
template <typename T>
T channel_intensity(const T* x, int channels, int ch, const T& cos_i, const T& lobe) {
  return channel_intensity(x[index_ka(channels, ch)], x[index_kd(channels, ch)],
                           x[index_ks(channels, ch)], cos_i, lobe);
}

// Calls f once with the lobe value type (TakagiLobe or OhiraLobe, takagi.h and ohira.h) of
// `lobe` for the shape (s1, s2, s3, psi): the choice of lobe is made here, outside any loop
// over samples, and f's loop is compiled for each type.
template <typename F>
decltype(auto) with_lobe(Lobe lobe, double s1, double s2, double s3, double psi, F&& f) {
  ANISOFIT_DCHECK(!(s1 <= 0.0) && !(s2 <= 0.0) && !(s3 <= 0.0));  // the lobes' semi-axes
  if (lobe == Lobe::kTakagi) return f(TakagiLobe<double>(s1, s2, s3, psi));
  return f(OhiraLobe<double>(s1, s2, s3, psi));
}

// The lobe in the unit gauge s3 = 1, for either model. Both lobes are homogeneous of degree 1
// in their semi-axes (docs/models.md, "Gauge"): lobe(s1, s2, s3) = s3 lobe(s1/s3, s2/s3, 1).
// Evaluated in that gauge, the sums of squares inside the chord see only the ratios s1/s3 and
// s2/s3, never the size of s3, so a model given in any gauge (c = 1e100, or ks = 1e300 and
// c = 1e-300) is evaluated to full precision while the ratios stay within the range of
// params.h (kMaxShapeRatio). The gradient with respect to (s1, s2, s3) is homogeneous of
// degree 0, the same in both gauges; with respect to psi it is of degree 1 (times s3).
template <typename T>
T unit_gauge_lobe(Lobe lobe, const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& h, const T& s1,
                  const T& s2, const T& s3, const T& cos_psi, const T& sin_psi) {
  const T r1 = s1 / s3, r2 = s2 / s3;
  if (lobe == Lobe::kTakagi) return takagi_lobe(h, r1, r2, T(1), cos_psi, sin_psi);
  return ohira_lobe(l, v, r1, r2, T(1), cos_psi, sin_psi);
}

// The unit-gauge lobe and d lobe / d (s1, s2, s3, psi) of the model in the gauge s3 (grad[3],
// the psi derivative, already times s3).
template <typename T>
T unit_gauge_lobe(Lobe lobe, const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& h, const T& s1,
                  const T& s2, const T& s3, const T& cos_psi, const T& sin_psi, T grad[4]) {
  const T r1 = s1 / s3, r2 = s2 / s3;
  T value;
  if (lobe == Lobe::kTakagi) {
    TakagiGradient<T> g;
    value = takagi_lobe(h, r1, r2, T(1), cos_psi, sin_psi, &g);
    grad[0] = g.d_a, grad[1] = g.d_b, grad[2] = g.d_c, grad[3] = s3 * g.d_psi;
  } else {
    OhiraGradient<T> g;
    value = ohira_lobe(l, v, r1, r2, T(1), cos_psi, sin_psi, &g);
    grad[0] = g.d_p, grad[1] = g.d_q, grad[2] = g.d_r, grad[3] = s3 * g.d_psi;
  }
  return value;
}

// Lobe value for either model, evaluated in the unit gauge.
template <typename T>
T lobe_value(Lobe lobe, const Vec3<T>& l, const Vec3<T>& v, const Vec3<T>& h, const T& s1,
             const T& s2, const T& s3, const T& cos_psi, const T& sin_psi) {
  return s3 * unit_gauge_lobe(lobe, l, v, h, s1, s2, s3, cos_psi, sin_psi);
}

// Intensity of every channel for light l and view v (unit, local frame), full parameters x.
// out[ch] receives I of channel ch. If jacobian is not null it receives, row-major,
// d out[ch] / d x[j] for ch < channels, j < num_full_params(channels). The lobe is evaluated
// in the unit gauge and scaled by ks s3 as one factor, so that neither s3 nor ks alone needs
// to be of ordinary size: only their product, the lobe's scale.
template <typename T>
void model_intensity(Lobe lobe, int channels, const T* x, const Vec3<T>& l, const Vec3<T>& v,
                     T* out, T* jacobian = nullptr) {
  using std::cos;
  using std::sin;
  const T cos_psi = cos(x[kIndexPsi]), sin_psi = sin(x[kIndexPsi]);
  const Vec3<T> h = half_vector(l, v);
  const T cos_i = diffuse_cosine(l.z());
  const T s3 = x[kIndexS3];
  if (jacobian == nullptr) {
    const T unit = unit_gauge_lobe(lobe, l, v, h, x[0], x[1], s3, cos_psi, sin_psi);
    for (int ch = 0; ch < channels; ++ch) {
      out[ch] = channel_intensity(x[index_ka(channels, ch)], x[index_kd(channels, ch)],
                                  x[index_ks(channels, ch)] * s3, cos_i, unit);
    }
    return;
  }
  T grad[kNumShapeParams];
  const T unit = unit_gauge_lobe(lobe, l, v, h, x[0], x[1], s3, cos_psi, sin_psi, grad);
  const int n = num_full_params(channels);
  for (int ch = 0; ch < channels; ++ch) {
    const T ks = x[index_ks(channels, ch)];
    out[ch] = channel_intensity(x[index_ka(channels, ch)], x[index_kd(channels, ch)], ks * s3,
                                cos_i, unit);
    T* row = jacobian + ch * n;
    for (int j = 0; j < n; ++j) row[j] = T(0);
    for (int j = 0; j < kNumShapeParams; ++j) row[j] = ks * grad[j];
    row[index_ks(channels, ch)] = s3 * unit;
    row[index_kd(channels, ch)] = cos_i;
    row[index_ka(channels, ch)] = T(1);
  }
}

}  // namespace anisofit
