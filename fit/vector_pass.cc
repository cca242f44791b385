#include "fit/vector_pass.h"

#include <ceres/loss_function.h>

#include <algorithm>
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
// Samples classified at a time by the region pass (on the stack).
constexpr std::size_t kRegionBlock = 256;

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
// linear coefficients, and the row of sample i and channel c,
//   row_j = f (ks sum_s grad_s shape[s][j] + lobe e_ks[j] + cos_i e_kd[j] + e_ka[j]),
// grad = d lobe / d (s1, s2, s3, psi), shape = d (s1, s2, s3, psi) / d y, f = d r / d I (the
// weight w for linear residuals without a loss).
struct PassInput {
  // Direct (ResidualData::direct): `target` is the file's BRDF values, the target
  // brdf lz inv_scale and the weight 1 where lz > Dataset::kMinUsableCos, 0 elsewhere; weight
  // is not read.
  bool direct;
  const double *lz, *target, *weight;
  std::size_t begin, end;
  double inv_scale;
  double ks, kd, ka;
  double shape[kNumShapeParams][kMaxK];
  double e_ks[kMaxK], e_kd[kMaxK], e_ka[kMaxK];
  // The general pass (kGeneral below): every channel c < channels, with these arrays and
  // coefficients (target_c, weight_c as target and weight above); log residuals; a loss.
  int channels;
  const double *target_c[kMaxChannels], *weight_c[kMaxChannels];
  double ks_c[kMaxChannels], kd_c[kMaxChannels], ka_c[kMaxChannels];
  double e_ks_c[kMaxChannels][kMaxK], e_kd_c[kMaxChannels][kMaxK], e_ka_c[kMaxChannels][kMaxK];
  bool log_space;
  const ceres::LossFunction* loss;
  bool curvature_rows;
};

struct PassOutput {
  double jtj[kMaxK * (kMaxK + 1) / 2], meat[kMaxK * (kMaxK + 1) / 2], jtr[kMaxK], rtr;
};

template <int K, bool kJacobian, bool kMeat>
struct LaneSums {
  TriangleSums<Lanes, kJacobian ? K : 1, kMeat> row_sums;
  Lanes rtr = {};
};

// The passes' kinds: one channel, linear residuals, no loss, with direct targets (kDirect) or
// the arrays' (kWeighted); and every other case the vector pass takes (kGeneral), channel by
// channel, as the general loop of problem.cc does.
enum PassKind { kDirect, kWeighted, kGeneral };

// The residuals of channel c of the lanes (their lobe phi and cosine cos_i) and d r / d I, as
// the general loop forms them: linear or log, then the loss's sign(r) sqrt(rho(r^2)) lane by
// lane (a lane of weight 0 gives r = 0 and f = 0).
[[gnu::always_inline]] inline void general_residuals(const PassInput& in, int c, std::size_t i,
                                                     int n, const Lanes& lz, const Lanes& cos_i,
                                                     const Lanes& phi, Lanes* r_out, Lanes* f_out) {
  const Lanes zero = {};
  Lanes w, target;
  load_lanes(target, in.target_c[c], i, n, 0.0);
  if (in.direct) {
    target *= lz * in.inv_scale;
    w = lz > zero + Dataset::kMinUsableCos ? zero + 1.0 : zero;
  } else {
    load_lanes(w, in.weight_c[c], i, n, 0.0);
  }
  const Lanes model = in.ka_c[c] + in.kd_c[c] * cos_i + in.ks_c[c] * phi;
  Lanes r, f;
  if (!in.log_space) {
    r = w * (model - target);
    f = w;
  } else {
    Lanes one_plus = 1.0 + model;
    one_plus = one_plus > zero + 1e-300 ? one_plus : zero + 1e-300;
    Lanes log_model = {};
    for (int l = 0; l < L; ++l) log_model[l] = std::log(one_plus[l]);
    r = w * (log_model - target);
    f = w / one_plus;
  }
  if (in.loss != nullptr) {
    for (int l = 0; l < n; ++l) {
      const double s = r[l] * r[l];
      double rho[3];
      in.loss->Evaluate(s, rho);
      const double root = std::sqrt(rho[0]);
      double scale;
      if (in.curvature_rows) {
        scale = std::sqrt(std::max(rho[1] + 2.0 * s * rho[2], 0.0));
      } else {
        scale = root > 1e-300 ? rho[1] * std::fabs(r[l]) / root : 1.0;
      }
      r[l] = std::copysign(root, r[l]);
      f[l] *= scale;
    }
  }
  *r_out = r, *f_out = f;
}

// The n <= kVectorLanes samples from i into the lanes' sums (lanes beyond n have weight 0).
template <int K, bool kJacobian, bool kMeat, PassKind kKind, class LobeLanes>
[[gnu::always_inline]] inline void lanes(const PassInput& in, const LobeLanes& lobe_lanes,
                                         std::size_t i, int n, LaneSums<K, kJacobian, kMeat>& s) {
  Lanes phi, grad[kNumShapeParams];
  lobe_lanes.template eval<kJacobian>(i, n, &phi, grad);
  Lanes lz;
  load_lanes(lz, in.lz, i, n, 0.0);
  const Lanes zero = {};
  const Lanes cos_i = lz > zero ? lz : zero;
  if constexpr (kKind == kGeneral) {
    Lanes dlobe[kJacobian ? K : 1];
    if constexpr (kJacobian) {
      for (int j = 0; j < K; ++j) {
        dlobe[j] = zero;
        for (int q = 0; q < kNumShapeParams; ++q) dlobe[j] += grad[q] * in.shape[q][j];
      }
    }
    for (int c = 0; c < in.channels; ++c) {
      Lanes r, f;
      general_residuals(in, c, i, n, lz, cos_i, phi, &r, &f);
      s.rtr += r * r;
      if constexpr (kJacobian) {
        Lanes row[K];
        for (int j = 0; j < K; ++j) {
          row[j] = f * (in.ks_c[c] * dlobe[j] + phi * in.e_ks_c[c][j] + cos_i * in.e_kd_c[c][j] +
                        in.e_ka_c[c][j]);
        }
        s.row_sums.add(row, r);
      }
    }
    return;
  }
  Lanes w, target;
  load_lanes(target, in.target, i, n, 0.0);
  if constexpr (kKind == kDirect) {
    target *= lz * in.inv_scale;
    w = lz > zero + Dataset::kMinUsableCos ? zero + 1.0 : zero;
  } else {
    load_lanes(w, in.weight, i, n, 0.0);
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

template <int K, bool kJacobian, bool kMeat, PassKind kKind, class LobeLanes>
[[gnu::always_inline]] inline void pass_over(const PassInput& in, const LobeLanes& lobe_lanes,
                                             PassOutput* out) {
  LaneSums<K, kJacobian, kMeat> s;
  std::size_t i = in.begin;
  for (; i + L <= in.end; i += L) lanes<K, kJacobian, kMeat, kKind>(in, lobe_lanes, i, L, s);
  if (i < in.end) {
    lanes<K, kJacobian, kMeat, kKind>(in, lobe_lanes, i, static_cast<int>(in.end - i), s);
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
[[gnu::always_inline]] inline void pass(PassKind kind, const PassInput& in,
                                        const LobeLanes& lobe_lanes, PassOutput* out) {
  if (kind == kDirect) return pass_over<K, kJacobian, kMeat, kDirect>(in, lobe_lanes, out);
  if (kind == kWeighted) return pass_over<K, kJacobian, kMeat, kWeighted>(in, lobe_lanes, out);
  pass_over<K, kJacobian, kMeat, kGeneral>(in, lobe_lanes, out);
}

// The pass with the Jacobian for K free variables: one function a size (and a lobe), each
// cloned on its own. (All of them inlined into one function per lobe made that function so
// large that compiling it took most of the library's build time.)
template <int K, class LobeLanes>
ANISOFIT_VECTOR_CLONES void pass_of(PassKind kind, bool with_meat, const PassInput& in,
                                    const LobeLanes& lobe_lanes, PassOutput* out) {
  if (with_meat) return pass<K, true, true>(kind, in, lobe_lanes, out);
  pass<K, true, false>(kind, in, lobe_lanes, out);
}

// The pass without the Jacobian (no row: the same for any K).
template <class LobeLanes>
ANISOFIT_VECTOR_CLONES void value_pass(PassKind kind, const PassInput& in,
                                       const LobeLanes& lobe_lanes, PassOutput* out) {
  pass<1, false, false>(kind, in, lobe_lanes, out);
}

// The pass for k = 1 ... kMaxK free variables, each size compiled once.
template <class LobeLanes>
void run_pass(PassKind kind, int k, bool with_jacobian, bool with_meat, const PassInput& in,
              const LobeLanes& lobe_lanes, PassOutput* out) {
  if (!with_jacobian) return value_pass(kind, in, lobe_lanes, out);
  with_fixed_size(
      k, [&](auto size) { pass_of<decltype(size)::value>(kind, with_meat, in, lobe_lanes, out); });
}

// The regions of samples [begin, end) as lane values (the Region's number). Not inlined into
// the cloned region pass: the cones' dot products are then the baseline code's, as
// classify_sample()'s everywhere else, so that a sample on a cone's edge falls on the same side
// in every copy.
[[gnu::noinline]] void region_block(const Dataset& d, std::size_t begin, std::size_t end,
                                    double* region) {
  Region r[kRegionBlock];
  classify_samples(d, begin, end, r);
  for (std::size_t k = 0; k < end - begin; ++k) region[k] = static_cast<int>(r[k]);
}

template <class LobeLanes>
ANISOFIT_VECTOR_CLONES void region_pass(const ResidualData& rd, const RegionErrorModel& model,
                                        const LobeLanes& lobe_lanes, std::size_t begin,
                                        std::size_t end, RegionErrorSums* out) {
  const Dataset& d = *rd.data;
  const int channels = rd.channels;
  const double* x = model.x;
  const Lanes zero = {};
  Lanes se[kNumRegions] = {}, sd[kNumRegions] = {}, count[kNumRegions] = {}, se_all = {},
        shoulder = {};
  double region[kRegionBlock];
  for (std::size_t block = begin; block < end; block += kRegionBlock) {
    const std::size_t block_end = std::min(end, block + kRegionBlock);
    region_block(d, block, block_end, region);
    for (std::size_t i = block; i < block_end; i += L) {
      const int n = static_cast<int>(std::min<std::size_t>(L, block_end - i));
      Lanes g, lz, w;
      load_lanes(g, region, i - block, n, -1.0);
      load_lanes(lz, d.lz.data(), i, n, 0.0);
      // The samples the fit used (ResidualData::weight_at(0, i) > 0); none in padding lanes.
      if (rd.direct) {
        w = lz > zero + Dataset::kMinUsableCos ? zero + 1.0 : zero;
      } else {
        load_lanes(w, rd.weight[0].data(), i, n, 0.0);
      }
      const auto used = (w != zero) & (g >= zero);
      for (int r = 0; r < kNumRegions; ++r)
        count[r] += (used & (g == zero + r)) ? zero + 1.0 : zero;
      Lanes lobe = zero;
      if (model.has_lobe) {
        Lanes grad[kNumShapeParams];
        lobe_lanes.template eval<false>(i, n, &lobe, grad);
        const auto on =
            used & (lobe >= zero + model.shoulder_low) & (lobe <= zero + model.shoulder_high);
        shoulder += on ? zero + 1.0 : zero;
      }
      const Lanes cos_i = lz > zero ? lz : zero;
      for (int c = 0; c < channels; ++c) {
        Lanes value;
        load_lanes(value, d.brdf[c].data(), i, n, 0.0);
        const Lanes measured = value * lz;
        const Lanes e = x[index_ka(channels, c)] + x[index_kd(channels, c)] * cos_i +
                        x[index_ks(channels, c)] * lobe - measured;
        const Lanes e2 = used ? e * e : zero, d2 = used ? measured * measured : zero;
        se_all += e2;
        for (int r = 0; r < kNumRegions; ++r) {
          const auto in = g == zero + r;
          se[r] += in ? e2 : zero;
          sd[r] += in ? d2 : zero;
        }
      }
    }
  }
  auto lane_sum = [](const Lanes& v) {
    double sum = 0.0;
    for (int l = 0; l < L; ++l) sum += v[l];
    return sum;
  };
  for (int r = 0; r < kNumRegions; ++r) {
    out->se[r] = lane_sum(se[r]), out->sd[r] = lane_sum(sd[r]);
    // Counts (exact in doubles below 2^53) of residuals: every channel of a sample.
    out->count[r] = static_cast<std::size_t>(lane_sum(count[r])) * channels;
    out->used += out->count[r];
  }
  out->se_all = lane_sum(se_all);
  out->shoulder = static_cast<std::size_t>(lane_sum(shoulder));
}

}  // namespace

void vector_region_sums(const ResidualData& rd, const RegionErrorModel& model, std::size_t begin,
                        std::size_t end, RegionErrorSums* sums) {
  *sums = RegionErrorSums{};
  if (model.lobe == Lobe::kTakagi || !model.has_lobe) {
    region_pass(rd, model, TakagiLanes(*rd.data, model.x), begin, end, sums);
  } else {
    region_pass(rd, model, OhiraLanes(*rd.data, model.x), begin, end, sums);
  }
}

bool vector_pass_applies(const ResidualData& rd, const Parametrization& p) {
  const bool lobe = rd.lobe == Lobe::kTakagi || rd.lobe == Lobe::kOhira;  // the lanes written
  // Samples censored at a ceiling (fit/saturation.h) take the general loop, which censors.
  return rd.channels >= 1 && rd.channels <= kMaxChannels && rd.has_lobe && lobe &&
         p.mode != ShapeMode::kNone && p.n() >= 1 && p.n() <= kMaxK && !rd.censor.any();
}

void vector_accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                       std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                       Accumulation* acc) {
  const Dataset& d = *rd.data;
  const int k = p.n();
  const int channels = rd.channels;
  double x[num_full_params(kMaxChannels)];
  p.to_full(y, x);
  PassInput in{};
  in.lz = d.lz.data();
  in.direct = rd.direct;
  in.inv_scale = rd.inv_intensity_scale;
  in.begin = begin, in.end = end;
  in.channels = channels;
  in.log_space = rd.space == ResidualSpace::kLog;
  in.loss = rd.loss;
  in.curvature_rows = rd.curvature_rows && rd.loss != nullptr;
  for (int c = 0; c < channels; ++c) {
    in.target_c[c] = rd.direct ? d.brdf[c].data() : rd.target[c].data();
    in.weight_c[c] = rd.direct ? nullptr : rd.weight[c].data();
    in.ks_c[c] = x[index_ks(channels, c)], in.kd_c[c] = x[index_kd(channels, c)];
    in.ka_c[c] = x[index_ka(channels, c)];
  }
  in.target = in.target_c[0], in.weight = in.weight_c[0];
  in.ks = in.ks_c[0], in.kd = in.kd_c[0], in.ka = in.ka_c[0];
  if (with_jacobian) {
    double g[kNumShapeParams * kMaxSolverVariables];
    p.shape_jacobian(y, g);
    for (int q = 0; q < kNumShapeParams; ++q) {
      for (int j = 0; j < k; ++j) in.shape[q][j] = g[q * k + j];
    }
    for (int c = 0; c < channels; ++c) {
      for (int j = 0; j < k; ++j) {
        in.e_ks_c[c][j] = j == p.i_ks[c] ? 1.0 : 0.0;
        in.e_kd_c[c][j] = j == p.i_kd[c] ? 1.0 : 0.0;
        in.e_ka_c[c][j] = j == p.i_ka[c] ? 1.0 : 0.0;
      }
    }
    for (int j = 0; j < k; ++j) {
      in.e_ks[j] = in.e_ks_c[0][j], in.e_kd[j] = in.e_kd_c[0][j], in.e_ka[j] = in.e_ka_c[0][j];
    }
  }
  const bool plain = channels == 1 && rd.space == ResidualSpace::kLinear && rd.loss == nullptr;
  const PassKind kind = !plain ? kGeneral : rd.direct ? kDirect : kWeighted;
  PassOutput out;
  if (rd.lobe == Lobe::kTakagi) {
    run_pass(kind, k, with_jacobian, with_meat, in, TakagiLanes(d, x), &out);
  } else {
    run_pass(kind, k, with_jacobian, with_meat, in, OhiraLanes(d, x), &out);
  }
  acc->rtr = out.rtr;
  if (with_jacobian) store_sums(k, out.jtj, out.jtr, with_meat ? out.meat : nullptr, acc);
}

}  // namespace anisofit
