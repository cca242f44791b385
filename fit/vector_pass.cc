#include "fit/vector_pass.h"

#include <cmath>

#include "brdf/params.h"

// Two copies of the pass, one for baseline x86-64 and one for x86-64-v3, chosen by the
// processor at load time (GCC's function multiversioning). Only the function marked is cloned:
// what it inlines is compiled for its target, what it calls is the baseline code, so no AVX2
// instruction can reach a processor without it. Sanitizer and fuzzing builds keep one copy.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define ANISOFIT_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define ANISOFIT_VECTOR_CLONES
#endif

namespace anisofit {
namespace {

constexpr int L = kVectorLanes;
constexpr int kMaxK = 10;  // the widest row the fixed-size sums take (as accumulate()'s)

// What a pass needs of the parameters, formed once: the lobe's reciprocal semi-axes and the
// cosine and sine of psi (as TakagiLobe's), the linear coefficients, and the row of sample i,
//   row_j = w (ks sum_s grad_s shape[s][j] + lobe e_ks[j] + cos_i e_kd[j] + e_ka[j]),
// grad = d lobe / d (a, b, c, psi), shape = d (a, b, c, psi) / d y.
struct PassInput {
  // Direct (ResidualData::direct): `target` is the file's BRDF values, the target
  // brdf lz inv_scale and the weight 1 where lz > Dataset::kMinUsableCos, 0 elsewhere; weight
  // is not read.
  bool direct;
  const double *hx, *hy, *hz, *lz, *target, *weight;
  std::size_t begin, end;
  double inv_scale;
  double inv_a, inv_b, inv_c, cos_psi, sin_psi, ks, kd, ka;
  double shape[kNumShapeParams][kMaxK];
  double e_ks[kMaxK], e_kd[kMaxK], e_ka[kMaxK];
};

struct PassOutput {
  double jtj[kMaxK * (kMaxK + 1) / 2], meat[kMaxK * (kMaxK + 1) / 2], jtr[kMaxK], rtr;
};

// Four doubles, one per lane: GCC's vector extension, compiled to one AVX2 register in the
// x86-64-v3 copy and to two SSE2 registers in the baseline one.
typedef double Lanes __attribute__((vector_size(L * sizeof(double))));

// (A macro, as a function returning a vector type would be a different ABI in each copy.)
#define ANISOFIT_LOAD_LANES(v, p) __builtin_memcpy(&(v), (p), sizeof(Lanes))

template <int K, bool kJacobian, bool kMeat>
struct LaneSums {
  static constexpr int kTriangle = K * (K + 1) / 2;
  Lanes jtj[kJacobian ? kTriangle : 1] = {}, meat[kMeat ? kTriangle : 1] = {};
  Lanes jtr[kJacobian ? K : 1] = {}, rtr = {};
};

// kVectorLanes samples from the given pointers into the lanes' sums. The lobe is model T's
// (TakagiLobe::value_and_gradient, brdf/takagi.h), written without a branch: below the
// horizon (hw <= 0) the lobe and its gradient are selected as 0.
template <int K, bool kJacobian, bool kMeat, bool kDirect>
[[gnu::always_inline]] inline void lanes(const PassInput& in, const double* hx_p,
                                         const double* hy_p, const double* hz_p, const double* lz_p,
                                         const double* target_p, const double* weight_p,
                                         LaneSums<K, kJacobian, kMeat>& s) {
  Lanes hx, hy, hw, lz, w, target;
  ANISOFIT_LOAD_LANES(hx, hx_p);
  ANISOFIT_LOAD_LANES(hy, hy_p);
  ANISOFIT_LOAD_LANES(hw, hz_p);
  ANISOFIT_LOAD_LANES(lz, lz_p);
  ANISOFIT_LOAD_LANES(target, target_p);
  const Lanes zero = {};
  if constexpr (kDirect) {
    const Lanes one = zero + 1.0;
    target *= lz * in.inv_scale;
    w = lz > zero + Dataset::kMinUsableCos ? one : zero;
  } else {
    ANISOFIT_LOAD_LANES(w, weight_p);
  }
  const Lanes hu = hx * in.cos_psi + hy * in.sin_psi;
  const Lanes hv = hy * in.cos_psi - hx * in.sin_psi;
  const Lanes q1 = hu * in.inv_a, q2 = hv * in.inv_b, q3 = hw * in.inv_c;
  const Lanes inv_d = 1.0 / (q1 * q1 + q2 * q2 + q3 * q3);
  const auto lit = hw > zero;
  const Lanes phi = lit ? 2.0 * q3 * inv_d : zero;
  const Lanes cos_i = lz > zero ? lz : zero;
  const Lanes r = w * (in.ka + in.kd * cos_i + in.ks * phi - target);
  s.rtr += r * r;
  if constexpr (kJacobian) {
    const Lanes k = lit ? 4.0 * q3 * inv_d * inv_d : zero;
    const Lanes k1 = k * q1 * in.inv_a, k2 = k * q2 * in.inv_b;
    const Lanes grad[kNumShapeParams] = {k1 * q1, k2 * q2, (k * q3 * q3 - phi) * in.inv_c,
                                         k2 * hu - k1 * hv};
    Lanes row[K];
    for (int j = 0; j < K; ++j) {
      Lanes dlobe = zero;
      for (int q = 0; q < kNumShapeParams; ++q) {
        dlobe += grad[q] * in.shape[q][j];
      }
      row[j] = w * (in.ks * dlobe + phi * in.e_ks[j] + cos_i * in.e_kd[j] + in.e_ka[j]);
    }
    const Lanes r2 = r * r;
    int t = 0;
    for (int a = 0; a < K; ++a) {
      s.jtr[a] += row[a] * r;
      for (int b = 0; b <= a; ++b, ++t) {
        const Lanes product = row[a] * row[b];
        s.jtj[t] += product;
        if constexpr (kMeat) s.meat[t] += r2 * product;
      }
    }
  }
}

template <int K, bool kJacobian, bool kMeat, bool kDirect>
[[gnu::always_inline]] inline void pass_over(const PassInput& in, PassOutput* out) {
  LaneSums<K, kJacobian, kMeat> s;
  std::size_t i = in.begin;
  for (; i + L <= in.end; i += L) {
    lanes<K, kJacobian, kMeat, kDirect>(in, in.hx + i, in.hy + i, in.hz + i, in.lz + i,
                                        in.target + i, kDirect ? nullptr : in.weight + i, s);
  }
  if (i < in.end) {
    // The last samples, padded with lanes of weight 0 (a lit half vector, so that nothing in
    // them is undefined).
    double hx[L] = {}, hy[L] = {}, hz[L], lz[L] = {}, target[L] = {}, weight[L] = {};
    for (int l = 0; l < L; ++l) hz[l] = 1.0;
    for (int l = 0; i + l < in.end; ++l) {
      hx[l] = in.hx[i + l], hy[l] = in.hy[i + l], hz[l] = in.hz[i + l], lz[l] = in.lz[i + l];
      target[l] = in.target[i + l], weight[l] = kDirect ? 0.0 : in.weight[i + l];
    }
    lanes<K, kJacobian, kMeat, kDirect>(in, hx, hy, hz, lz, target, weight, s);
  }
  auto lane_sum = [](const Lanes& v) {
    double sum = 0.0;
    for (int l = 0; l < L; ++l) sum += v[l];
    return sum;
  };
  out->rtr = lane_sum(s.rtr);
  if constexpr (kJacobian) {
    for (int a = 0; a < K; ++a) out->jtr[a] = lane_sum(s.jtr[a]);
    for (int t = 0; t < K * (K + 1) / 2; ++t) {
      out->jtj[t] = lane_sum(s.jtj[t]);
      if constexpr (kMeat) out->meat[t] = lane_sum(s.meat[t]);
    }
  }
}

template <int K, bool kJacobian, bool kMeat>
[[gnu::always_inline]] inline void pass(const PassInput& in, PassOutput* out) {
  if (in.direct) return pass_over<K, kJacobian, kMeat, true>(in, out);
  pass_over<K, kJacobian, kMeat, false>(in, out);
}

template <int K>
[[gnu::always_inline]] inline void pass_of(bool with_jacobian, bool with_meat, const PassInput& in,
                                           PassOutput* out) {
  if (!with_jacobian) return pass<K, false, false>(in, out);
  if (with_meat) return pass<K, true, true>(in, out);
  return pass<K, true, false>(in, out);
}

ANISOFIT_VECTOR_CLONES
void run_pass(int k, bool with_jacobian, bool with_meat, const PassInput& in, PassOutput* out) {
  if (!with_jacobian) return pass<1, false, false>(in, out);  // the row's size is not used
  switch (k) {
    case 1:
      return pass_of<1>(true, with_meat, in, out);
    case 2:
      return pass_of<2>(true, with_meat, in, out);
    case 3:
      return pass_of<3>(true, with_meat, in, out);
    case 4:
      return pass_of<4>(true, with_meat, in, out);
    case 5:
      return pass_of<5>(true, with_meat, in, out);
    case 6:
      return pass_of<6>(true, with_meat, in, out);
    case 7:
      return pass_of<7>(true, with_meat, in, out);
    case 8:
      return pass_of<8>(true, with_meat, in, out);
    case 9:
      return pass_of<9>(true, with_meat, in, out);
    default:
      return pass_of<10>(true, with_meat, in, out);
  }
}

}  // namespace

bool vector_pass_applies(const ResidualData& rd, const Parametrization& p) {
  return rd.channels == 1 && rd.has_lobe && rd.lobe == Lobe::kTakagi &&
         rd.space == ResidualSpace::kLinear && rd.loss == nullptr && !rd.curvature_rows &&
         p.mode != ShapeMode::kNone && p.n() >= 1 && p.n() <= kMaxK;
}

void vector_accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                       std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                       Accumulation* acc) {
  const Dataset& d = *rd.data;
  const int k = p.n();
  double x[num_full_params(1)];
  p.to_full(y, x);
  PassInput in{};
  in.hx = d.hx.data(), in.hy = d.hy.data(), in.hz = d.hz.data(), in.lz = d.lz.data();
  in.direct = rd.direct;
  in.target = rd.direct ? d.brdf[0].data() : rd.target[0].data();
  in.weight = rd.direct ? nullptr : rd.weight[0].data();
  in.inv_scale = rd.inv_intensity_scale;
  in.begin = begin, in.end = end;
  in.inv_a = 1.0 / x[kIndexS1], in.inv_b = 1.0 / x[kIndexS2], in.inv_c = 1.0 / x[kIndexS3];
  in.cos_psi = std::cos(x[kIndexPsi]), in.sin_psi = std::sin(x[kIndexPsi]);
  in.ks = x[index_ks(1, 0)], in.kd = x[index_kd(1, 0)], in.ka = x[index_ka(1, 0)];
  if (with_jacobian) {
    double g[kNumShapeParams * kMaxSolverVariables];
    p.shape_jacobian(y, g);
    for (int q = 0; q < kNumShapeParams; ++q) {
      for (int j = 0; j < k; ++j) in.shape[q][j] = g[q * k + j];
    }
    for (int j = 0; j < k; ++j) {
      in.e_ks[j] = j == p.i_ks[0] ? 1.0 : 0.0;
      in.e_kd[j] = j == p.i_kd[0] ? 1.0 : 0.0;
      in.e_ka[j] = j == p.i_ka[0] ? 1.0 : 0.0;
    }
  }
  PassOutput out;
  run_pass(k, with_jacobian, with_meat, in, &out);
  acc->rtr = out.rtr;
  if (!with_jacobian) return;
  acc->jtj.resize(k, k);
  acc->jtr.resize(k);
  if (with_meat) acc->meat.resize(k, k);
  int t = 0;
  for (int a = 0; a < k; ++a) {
    acc->jtr[a] = out.jtr[a];
    for (int b = 0; b <= a; ++b, ++t) {
      acc->jtj(a, b) = acc->jtj(b, a) = out.jtj[t];
      if (with_meat) acc->meat(a, b) = acc->meat(b, a) = out.meat[t];
    }
  }
}

}  // namespace anisofit
