#include "fit/vector_pass.h"

#include <cmath>
#include <utility>

#include "brdf/lobe_kernel.h"
#include "brdf/params.h"
#include "fit/sums.h"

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
constexpr int kMaxK = kMaxFixedSize;

// Four doubles, one per lane: GCC's vector extension, compiled to one AVX2 register in the
// x86-64-v3 copy and to two SSE2 registers in the baseline one.
typedef double Lanes __attribute__((vector_size(L * sizeof(double))));

// Lanes i ... i + L - 1 of p; the last group of a range has n < L samples, and its other
// lanes are `pad`. (Results by reference: a function returning a vector type would have a
// different ABI in each copy.)
[[gnu::always_inline]] inline void load_lanes(Lanes& v, const double* p, std::size_t i, int n,
                                              double pad) {
  if (n == L) {
    __builtin_memcpy(&v, p + i, sizeof(Lanes));
    return;
  }
  for (int l = 0; l < L; ++l) v[l] = l < n ? p[i + l] : pad;
}

}  // namespace

// The lobe kernels' arithmetic on lanes: constants broadcast, selection lane by lane (a
// comparison of two Lanes gives a mask of all-ones or zero per lane), square roots lane by
// lane (one vector instruction: -fno-math-errno).
template <>
struct LobeMath<Lanes> {
  [[gnu::always_inline]] static Lanes constant(double c) { return Lanes{} + c; }
  template <class Mask>
  [[gnu::always_inline]] static Lanes select(const Mask& mask, const Lanes& if_true,
                                             const Lanes& if_false) {
    return mask ? if_true : if_false;
  }
  [[gnu::always_inline]] static Lanes sqrt(const Lanes& x) {
    Lanes r;
    for (int l = 0; l < L; ++l) r[l] = std::sqrt(x[l]);
    return r;
  }
};

namespace {

// The lobes of lobe_kernel.h on lanes: what a lobe value type reads for samples i ... i + n - 1,
// and the kernel's values and gradients for them (the same arithmetic as the scalar loop's
// TakagiLobe and OhiraLobe). Padding lanes get a lit half vector (model T) or l = v = N
// (model O), so that nothing in them is undefined.
struct TakagiLanes {
  const double *hx, *hy, *hz;
  double inv_a, inv_b, inv_c, cos_psi, sin_psi;

  TakagiLanes(const Dataset& d, const double* x)
      : hx(d.hx.data()),
        hy(d.hy.data()),
        hz(d.hz.data()),
        inv_a(1.0 / x[kIndexS1]),
        inv_b(1.0 / x[kIndexS2]),
        inv_c(1.0 / x[kIndexS3]),
        cos_psi(std::cos(x[kIndexPsi])),
        sin_psi(std::sin(x[kIndexPsi])) {}

  template <bool kJacobian>
  [[gnu::always_inline]] void eval(std::size_t i, int n, Lanes* lobe,
                                   Lanes grad[kNumShapeParams]) const {
    Lanes x, y, z;
    load_lanes(x, hx, i, n, 0.0);
    load_lanes(y, hy, i, n, 0.0);
    load_lanes(z, hz, i, n, 1.0);
    const Lanes zero = {};
    *lobe = takagi_kernel<Lanes, kJacobian>(x, y, z, zero + inv_a, zero + inv_b, zero + inv_c,
                                            zero + cos_psi, zero + sin_psi, grad);
  }
};

struct OhiraLanes {
  const double *lx, *ly, *lz, *vx, *vy, *vz;
  double inv_p, inv_q, inv_r, cos_psi, sin_psi;

  OhiraLanes(const Dataset& d, const double* x)
      : lx(d.lx.data()),
        ly(d.ly.data()),
        lz(d.lz.data()),
        vx(d.vx.data()),
        vy(d.vy.data()),
        vz(d.vz.data()),
        inv_p(1.0 / x[kIndexS1]),
        inv_q(1.0 / x[kIndexS2]),
        inv_r(1.0 / x[kIndexS3]),
        cos_psi(std::cos(x[kIndexPsi])),
        sin_psi(std::sin(x[kIndexPsi])) {}

  template <bool kJacobian>
  [[gnu::always_inline]] void eval(std::size_t i, int n, Lanes* lobe,
                                   Lanes grad[kNumShapeParams]) const {
    Lanes l1, l2, l3, v1, v2, v3;
    load_lanes(l1, lx, i, n, 0.0);
    load_lanes(l2, ly, i, n, 0.0);
    load_lanes(l3, lz, i, n, 1.0);
    load_lanes(v1, vx, i, n, 0.0);
    load_lanes(v2, vy, i, n, 0.0);
    load_lanes(v3, vz, i, n, 1.0);
    const Lanes zero = {};
    *lobe = ohira_kernel<Lanes, kJacobian>(l1, l2, l3, v1, v2, v3, zero + inv_p, zero + inv_q,
                                           zero + inv_r, zero + cos_psi, zero + sin_psi, grad);
  }
};

// What a pass needs of the parameters, formed once: the lobe's (LobeLanes, above), the
// linear coefficients, and the row of sample i,
//   row_j = w (ks sum_s grad_s shape[s][j] + lobe e_ks[j] + cos_i e_kd[j] + e_ka[j]),
// grad = d lobe / d (s1, s2, s3, psi), shape = d (s1, s2, s3, psi) / d y.
struct PassInput {
  // Direct (ResidualData::direct): `target` is the file's BRDF values, the target
  // brdf lz inv_scale and the weight 1 where lz > Dataset::kMinUsableCos, 0 elsewhere; weight
  // is not read.
  bool direct;
  const double *lz, *target, *weight;
  std::size_t begin, end;
  double inv_scale;
  double ks, kd, ka;
  // Censoring (ResidualData::censor): a sample whose BRDF `brdf` is at least censor_from has
  // the target of min(brdf, ceiling) and weight 0 where the model is above it.
  bool censor;
  const double* brdf;
  double censor_from, ceiling;
  double shape[kNumShapeParams][kMaxK];
  double e_ks[kMaxK], e_kd[kMaxK], e_ka[kMaxK];
};

struct PassOutput {
  double jtj[kMaxK * (kMaxK + 1) / 2], meat[kMaxK * (kMaxK + 1) / 2], jtr[kMaxK], rtr;
};

template <int K, bool kJacobian, bool kMeat>
struct LaneSums {
  TriangleSums<Lanes, kJacobian ? K : 1, kMeat> row_sums;
  Lanes rtr = {};
};

// The n <= kVectorLanes samples from i into the lanes' sums (lanes beyond n have weight 0).
template <int K, bool kJacobian, bool kMeat, bool kDirect, class LobeLanes>
[[gnu::always_inline]] inline void lanes(const PassInput& in, const LobeLanes& lobe_lanes,
                                         std::size_t i, int n, LaneSums<K, kJacobian, kMeat>& s) {
  Lanes phi, grad[kNumShapeParams];
  lobe_lanes.template eval<kJacobian>(i, n, &phi, grad);
  Lanes lz, w, target;
  load_lanes(lz, in.lz, i, n, 0.0);
  load_lanes(target, in.target, i, n, 0.0);
  const Lanes zero = {};
  if constexpr (kDirect) {
    target *= lz * in.inv_scale;
    w = lz > zero + Dataset::kMinUsableCos ? zero + 1.0 : zero;
  } else {
    load_lanes(w, in.weight, i, n, 0.0);
  }
  const Lanes cos_i = lz > zero ? lz : zero;
  if (in.censor) {  // a branch the processor predicts: the same for every sample of a pass
    Lanes brdf, ceiling_target;
    load_lanes(brdf, in.brdf, i, n, 0.0);
    ceiling_target = lz * (in.ceiling * in.inv_scale);
    const auto censored = brdf >= zero + in.censor_from;
    target = (censored & (target > ceiling_target)) ? ceiling_target : target;
    w = (censored & (in.ka + in.kd * cos_i + in.ks * phi > target)) ? zero : w;
  }
  const Lanes r = w * (in.ka + in.kd * cos_i + in.ks * phi - target);
  s.rtr += r * r;
  if constexpr (kJacobian) {
    Lanes row[K];
    for (int j = 0; j < K; ++j) {
      Lanes dlobe = zero;
      for (int q = 0; q < kNumShapeParams; ++q) dlobe += grad[q] * in.shape[q][j];
      row[j] = w * (in.ks * dlobe + phi * in.e_ks[j] + cos_i * in.e_kd[j] + in.e_ka[j]);
    }
    s.row_sums.add(row, r);
  }
}

template <int K, bool kJacobian, bool kMeat, bool kDirect, class LobeLanes>
[[gnu::always_inline]] inline void pass_over(const PassInput& in, const LobeLanes& lobe_lanes,
                                             PassOutput* out) {
  LaneSums<K, kJacobian, kMeat> s;
  std::size_t i = in.begin;
  for (; i + L <= in.end; i += L) lanes<K, kJacobian, kMeat, kDirect>(in, lobe_lanes, i, L, s);
  if (i < in.end) {
    lanes<K, kJacobian, kMeat, kDirect>(in, lobe_lanes, i, static_cast<int>(in.end - i), s);
  }
  auto lane_sum = [](const Lanes& v) {
    double sum = 0.0;
    for (int l = 0; l < L; ++l) sum += v[l];
    return sum;
  };
  out->rtr = lane_sum(s.rtr);
  if constexpr (kJacobian) {
    for (int a = 0; a < K; ++a) out->jtr[a] = lane_sum(s.row_sums.jtr[a]);
    for (int t = 0; t < K * (K + 1) / 2; ++t) {
      out->jtj[t] = lane_sum(s.row_sums.jtj[t]);
      if constexpr (kMeat) out->meat[t] = lane_sum(s.row_sums.meat[t]);
    }
  }
}

template <int K, bool kJacobian, bool kMeat, class LobeLanes>
[[gnu::always_inline]] inline void pass(const PassInput& in, const LobeLanes& lobe_lanes,
                                        PassOutput* out) {
  if (in.direct) return pass_over<K, kJacobian, kMeat, true>(in, lobe_lanes, out);
  pass_over<K, kJacobian, kMeat, false>(in, lobe_lanes, out);
}

// The pass with the Jacobian for K free variables: one function a size (and a lobe), each
// cloned on its own. (All of them inlined into one function per lobe made that function so
// large that compiling it took most of the library's build time.)
template <int K, class LobeLanes>
ANISOFIT_VECTOR_CLONES void pass_of(bool with_meat, const PassInput& in,
                                    const LobeLanes& lobe_lanes, PassOutput* out) {
  if (with_meat) return pass<K, true, true>(in, lobe_lanes, out);
  pass<K, true, false>(in, lobe_lanes, out);
}

// The pass without the Jacobian (no row: the same for any K).
template <class LobeLanes>
ANISOFIT_VECTOR_CLONES void value_pass(const PassInput& in, const LobeLanes& lobe_lanes,
                                       PassOutput* out) {
  pass<1, false, false>(in, lobe_lanes, out);
}

// The pass for k = 1 ... kMaxK free variables, each size compiled once.
template <class LobeLanes>
void run_pass(int k, bool with_jacobian, bool with_meat, const PassInput& in,
              const LobeLanes& lobe_lanes, PassOutput* out) {
  if (!with_jacobian) return value_pass(in, lobe_lanes, out);
  with_fixed_size(
      k, [&](auto size) { pass_of<decltype(size)::value>(with_meat, in, lobe_lanes, out); });
}

}  // namespace

bool vector_pass_applies(const ResidualData& rd, const Parametrization& p) {
  const bool lobe = rd.lobe == Lobe::kTakagi || rd.lobe == Lobe::kOhira;  // the lanes written
  return rd.channels == 1 && rd.has_lobe && lobe && rd.space == ResidualSpace::kLinear &&
         rd.loss == nullptr && !rd.curvature_rows && p.mode != ShapeMode::kNone && p.n() >= 1 &&
         p.n() <= kMaxK;
}

void vector_accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                       std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                       Accumulation* acc) {
  const Dataset& d = *rd.data;
  const int k = p.n();
  double x[num_full_params(1)];
  p.to_full(y, x);
  PassInput in{};
  in.lz = d.lz.data();
  in.direct = rd.direct;
  in.target = rd.direct ? d.brdf[0].data() : rd.target[0].data();
  in.weight = rd.direct ? nullptr : rd.weight[0].data();
  in.inv_scale = rd.inv_intensity_scale;
  in.begin = begin, in.end = end;
  in.ks = x[index_ks(1, 0)], in.kd = x[index_kd(1, 0)], in.ka = x[index_ka(1, 0)];
  in.censor = rd.censor.any();
  in.brdf = d.brdf[0].data();
  in.censor_from = rd.censor.from[0], in.ceiling = rd.censor.ceiling[0];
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
  if (rd.lobe == Lobe::kTakagi) {
    run_pass(k, with_jacobian, with_meat, in, TakagiLanes(d, x), &out);
  } else {
    run_pass(k, with_jacobian, with_meat, in, OhiraLanes(d, x), &out);
  }
  acc->rtr = out.rtr;
  if (with_jacobian) store_sums(k, out.jtj, out.jtr, with_meat ? out.meat : nullptr, acc);
}

}  // namespace anisofit
