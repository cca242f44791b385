// Gradient battery for brdf/: every hand-written parameter gradient is compared, over many
// random (L, V, parameter) draws, with
//   (a) ceres::Jet automatic differentiation of the same templated value function, and
//   (b) central differences of the double value function.
//
// The harness is generic: a model under test is a traits struct (see "Models under test")
// giving its parameter kinds, a parameter draw, the templated value function and the
// hand-written value-and-Jacobian. Adding a model to ModelsUnderTest gives it the whole battery.
//
// Error measure. For output o and parameter j, with x_scale_j the natural scale of parameter
// j (the value itself for semi-axes and coefficients, 1 for direction components, and for the
// scratch angle psi the angular scale over which the model's frame turns: 1 rad, or |m| for
// model O near its singular frame, where d/dpsi grows like 1/|m|), the error is
//   e = max_j |J_o,j - J'_o,j| x_scale_j / S_o,    S_o = max(|F_o|, max_j |J_o,j| x_scale_j),
// that is, relative to the largest dimensionless term of the gradient (its scale). Where the
// value and the whole gradient are 0 (eye beyond the lobe), both gradients must be exactly 0.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "brdf/chord.h"
#include "brdf/frame.h"
#include "brdf/model.h"
#include "brdf/ohira.h"
#include "brdf/takagi.h"
#include "tests/brdf_test_util.h"

namespace anisofit {
namespace {

using test::Rng;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

// What a parameter is; decides its natural scale and its central-difference step.
enum class Kind {
  kSemiAxis,     // ellipsoid semi-axis, > 0
  kAngle,        // the scratch angle psi, radians
  kCoefficient,  // ks, kd, ka: the model is linear in them
  kComponent,    // a free direction component (chord only)
};

// ---------------------------------------------------------------------------------------------
// Models under test.
//
// Each traits struct provides
//   kName                    identifier used in test names and the printed summary
//   kNumParams, kNumOutputs  sizes; the Jacobian is row-major kNumOutputs x kNumParams
//   kKinds                   Kind of each parameter
//   kFrameFollowsMirror      true when the frame is model O's (psi scale becomes |m|)
//   draw_params(rng)         a random parameter vector in realistic ranges
//   value<T>(x, l, v, out)   the templated value function (double and ceres::Jet)
//   analytic(x, l, v, out, jac)  the hand-written value and Jacobian under test
//   x3_conditioning(x, l, v) eps times the relative condition of the chord's third component
//                            (T: H.w, O: V.W, chord: x3), whose rounding limits how well two
//                            evaluations can agree (see the Jet test)
// and optionally kink_margin(x, j): how far parameter j can move before the value function
// has a kink (central differences of j are skipped when the step would reach it).

// Realistic parameters of a lobe: semi-axes from test::random_shape, psi in (-pi, pi].
std::array<double, 4> draw_lobe_params(Rng& rng) {
  const test::Shape s = test::random_shape(rng);
  return {s.s1, s.s2, s.s3, rng.uniform(-kPi, kPi)};
}

struct TakagiLobeFunction {
  static constexpr const char* kName = "TakagiLobe";
  static constexpr int kNumParams = 4, kNumOutputs = 1;
  static constexpr std::array<Kind, 4> kKinds = {Kind::kSemiAxis, Kind::kSemiAxis, Kind::kSemiAxis,
                                                 Kind::kAngle};
  static constexpr bool kFrameFollowsMirror = false;
  static std::array<double, 4> draw_params(Rng& rng) { return draw_lobe_params(rng); }
  template <typename T>
  static void value(const T* x, const Vec3<T>& l, const Vec3<T>& v, T* out) {
    using std::cos;
    using std::sin;
    out[0] = takagi_lobe(half_vector(l, v), x[0], x[1], x[2], T(cos(x[3])), T(sin(x[3])));
  }
  static void analytic(const double* x, const Vec3<double>& l, const Vec3<double>& v, double* out,
                       double* jac) {
    TakagiGradient<double> g;
    out[0] = takagi_lobe(half_vector(l, v), x[0], x[1], x[2], std::cos(x[3]), std::sin(x[3]), &g);
    jac[0] = g.d_a, jac[1] = g.d_b, jac[2] = g.d_c, jac[3] = g.d_psi;
  }
  // H.w = (lz + vz) / |L + V|, a sum of positive terms: relative accuracy ~eps.
  static double x3_conditioning(const double*, const Vec3<double>&, const Vec3<double>&) {
    return kEps;
  }
};

struct OhiraLobeFunction {
  static constexpr const char* kName = "OhiraLobe";
  static constexpr int kNumParams = 4, kNumOutputs = 1;
  static constexpr std::array<Kind, 4> kKinds = {Kind::kSemiAxis, Kind::kSemiAxis, Kind::kSemiAxis,
                                                 Kind::kAngle};
  static constexpr bool kFrameFollowsMirror = true;
  static std::array<double, 4> draw_params(Rng& rng) { return draw_lobe_params(rng); }
  template <typename T>
  static void value(const T* x, const Vec3<T>& l, const Vec3<T>& v, T* out) {
    using std::cos;
    using std::sin;
    out[0] = ohira_lobe(l, v, x[0], x[1], x[2], T(cos(x[3])), T(sin(x[3])));
  }
  static void analytic(const double* x, const Vec3<double>& l, const Vec3<double>& v, double* out,
                       double* jac) {
    OhiraGradient<double> g;
    out[0] = ohira_lobe(l, v, x[0], x[1], x[2], std::cos(x[3]), std::sin(x[3]), &g);
    jac[0] = g.d_p, jac[1] = g.d_q, jac[2] = g.d_r, jac[3] = g.d_psi;
  }
  // V.W = sum of v_k w_k: absolute rounding ~eps sum |v_k w_k|, relative that over |V.W|.
  static double x3_conditioning(const double*, const Vec3<double>& l, const Vec3<double>& v) {
    const Vec3<double> w = mirror_direction(l);
    const double x3 = std::abs(v.dot(w));
    return x3 > 0.0 ? kEps * v.cwiseProduct(w).cwiseAbs().sum() / x3 : 0.0;
  }
};

// The chord itself, with its direction components free (x1, x2, x3, s1, s2, s3): the
// direction derivatives are what callers chain through moving frames. The chord has a kink
// at x3 = 0 (value 2 x3/(s3 D) on one side, identically 0 on the other); a tenth of the draws
// put x3 within a step of it and a tenth below it.
struct ChordFunction {
  static constexpr const char* kName = "Chord";
  static constexpr int kNumParams = 6, kNumOutputs = 1;
  static constexpr std::array<Kind, 6> kKinds = {Kind::kComponent, Kind::kComponent,
                                                 Kind::kComponent, Kind::kSemiAxis,
                                                 Kind::kSemiAxis,  Kind::kSemiAxis};
  static constexpr bool kFrameFollowsMirror = false;
  static std::array<double, 6> draw_params(Rng& rng) {
    Vec3<double> d = test::random_direction(rng, 0.0, 89.9);
    const double u = rng.uniform(0.0, 1.0);
    if (u < 0.1) d.z() = rng.sign() * rng.log_uniform(1e-12, 1e-6);  // at the kink
    if (u > 0.9) d.z() = -d.z();                                     // beyond it
    const test::Shape s = test::random_shape(rng);
    return {d.x(), d.y(), d.z(), s.s1, s.s2, s.s3};
  }
  template <typename T>
  static void value(const T* x, const Vec3<T>&, const Vec3<T>&, T* out) {
    out[0] = chord(x[0], x[1], x[2], x[3], x[4], x[5]);
  }
  static void analytic(const double* x, const Vec3<double>&, const Vec3<double>&, double* out,
                       double* jac) {
    ChordGradient<double> g;
    out[0] = chord(x[0], x[1], x[2], x[3], x[4], x[5], &g);
    jac[0] = g.d_x1, jac[1] = g.d_x2, jac[2] = g.d_x3;
    jac[3] = g.d_s1, jac[4] = g.d_s2, jac[5] = g.d_s3;
  }
  // x3 is an input here, exact.
  static double x3_conditioning(const double*, const Vec3<double>&, const Vec3<double>&) {
    return 0.0;
  }
  static double kink_margin(const double* x, int j) { return j == 2 ? std::abs(x[2]) : kInf; }
};

// The full model of model.h (paper eq. 7) with either lobe, 1 or 3 channels, in the
// full-parameter layout: shape (s1, s2, s3, psi), then ks, kd, ka per channel.
template <Lobe kLobe, int kChannels>
struct FullModel {
  static constexpr const char* kName = kLobe == Lobe::kTakagi
                                           ? (kChannels == 1 ? "TakagiModel1" : "TakagiModel3")
                                           : (kChannels == 1 ? "OhiraModel1" : "OhiraModel3");
  static constexpr int kNumParams = num_full_params(kChannels), kNumOutputs = kChannels;
  static constexpr std::array<Kind, kNumParams> kKinds = [] {
    std::array<Kind, kNumParams> k{};
    k.fill(Kind::kCoefficient);
    k[kIndexS1] = k[kIndexS2] = k[kIndexS3] = Kind::kSemiAxis;
    k[kIndexPsi] = Kind::kAngle;
    return k;
  }();
  static constexpr bool kFrameFollowsMirror = kLobe == Lobe::kOhira;
  static std::array<double, kNumParams> draw_params(Rng& rng) {
    std::array<double, kNumParams> x{};
    const std::array<double, 4> shape = draw_lobe_params(rng);
    std::copy(shape.begin(), shape.end(), x.begin());
    for (int ch = 0; ch < kChannels; ++ch) {
      x[index_ks(kChannels, ch)] = rng.log_uniform(0.01, 5.0);
      x[index_kd(kChannels, ch)] = rng.log_uniform(0.01, 1.0);
      x[index_ka(kChannels, ch)] = rng.log_uniform(1e-3, 0.1);
    }
    return x;
  }
  template <typename T>
  static void value(const T* x, const Vec3<T>& l, const Vec3<T>& v, T* out) {
    model_intensity<T>(kLobe, kChannels, x, l, v, out);
  }
  static void analytic(const double* x, const Vec3<double>& l, const Vec3<double>& v, double* out,
                       double* jac) {
    model_intensity<double>(kLobe, kChannels, x, l, v, out, jac);
  }
  static double x3_conditioning(const double* x, const Vec3<double>& l, const Vec3<double>& v) {
    return kLobe == Lobe::kTakagi ? TakagiLobeFunction::x3_conditioning(x, l, v)
                                  : OhiraLobeFunction::x3_conditioning(x, l, v);
  }
};

// ---------------------------------------------------------------------------------------------
// The harness.

template <class M>
using Params = std::array<double, M::kNumParams>;
template <class M>
using Outputs = std::array<double, M::kNumOutputs>;
template <class M>
using Jacobian = std::array<double, M::kNumOutputs * M::kNumParams>;

template <class M>
struct Draw {
  Params<M> x;
  Vec3<double> l, v;
};

// Where the directions come from.
enum class Family {
  kGeneral,       // L and V with theta uniform in [0, 89.9] degrees
  kGrazing,       // L with theta in [85, 89.9], V in [0, 89.9] or also grazing
  kNearSingular,  // W (mirror of L) within 1e-7 ... 1e-3 rad of +-M: model O's near-singular frame
  kLobeEdge,      // V.W in [1e-12, 1e-3]: at the edge of model O's lobe, next to its kink
};

template <class M>
int angle_index() {
  for (int j = 0; j < M::kNumParams; ++j) {
    if (M::kKinds[j] == Kind::kAngle) return j;
  }
  return -1;
}

template <class M>
double psi_of(const Params<M>& x) {
  const int j = angle_index<M>();
  return j < 0 ? 0.0 : x[j];
}

template <class M>
Draw<M> make_draw(Rng& rng, Family family) {
  Draw<M> d;
  d.x = M::draw_params(rng);
  switch (family) {
    case Family::kGeneral:
      d.l = test::random_direction(rng, 0.0, 89.9);
      d.v = test::random_direction(rng, 0.0, 89.9);
      break;
    case Family::kGrazing:
      d.l = test::random_direction(rng, 85.0, 89.9);
      d.v = rng.chance(0.5) ? test::random_direction(rng, 85.0, 89.9)
                            : test::random_direction(rng, 0.0, 89.9);
      break;
    case Family::kNearSingular: {
      const double delta = rng.log_uniform(1e-7, 1e-3);
      d.l = test::light_near_scratch_mirror(rng, psi_of<M>(d.x), delta, rng.sign());
      // An eye inside model O's lobe (V.W > 0) where one is found, so the value is not 0.
      const Vec3<double> w = mirror_direction(d.l);
      for (int tries = 0; tries < 50; ++tries) {
        d.v = test::random_direction(rng, 0.0, 89.9);
        if (d.v.dot(w) > 0.05) break;
      }
      break;
    }
    case Family::kLobeEdge: {
      d.l = test::random_direction(rng, 0.0, 89.9);
      const Vec3<double> w = mirror_direction(d.l);
      const double x3 = rng.log_uniform(1e-12, 1e-3);
      do {
        d.v = std::sqrt(1.0 - x3 * x3) * test::random_perpendicular(rng, w) + x3 * w;
      } while (d.v.z() <= 0.0);
      break;
    }
  }
  return d;
}

// Natural scale of parameter j (see the header comment).
template <class M>
double angle_scale(const Draw<M>& d) {
  if (!M::kFrameFollowsMirror) return 1.0;
  return std::min(1.0, test::scratch_mirror_separation(d.l, psi_of<M>(d.x)));
}

template <class M>
double param_scale(const Draw<M>& d, int j) {
  switch (M::kKinds[j]) {
    case Kind::kSemiAxis:
    case Kind::kCoefficient:
      return std::abs(d.x[j]);
    case Kind::kComponent:
      return 1.0;
    case Kind::kAngle:
      return angle_scale(d);
  }
  return 1.0;
}

template <class M>
double kink_margin(const Params<M>& x, int j) {
  if constexpr (requires { M::kink_margin(x.data(), j); }) {
    return M::kink_margin(x.data(), j);
  } else {
    return kInf;
  }
}

// Scale-free disagreement of two Jacobians (header comment). Returns +inf when the value and
// the reference gradient are exactly 0 and the other gradient is not.
template <class M>
double scaled_error(const Draw<M>& d, const Outputs<M>& f, const Jacobian<M>& ref,
                    const Jacobian<M>& other, const std::array<bool, M::kNumParams>* use) {
  double worst = 0.0;
  for (int o = 0; o < M::kNumOutputs; ++o) {
    double scale = std::abs(f[o]);
    for (int j = 0; j < M::kNumParams; ++j) {
      scale = std::max(scale, std::abs(ref[o * M::kNumParams + j]) * param_scale(d, j));
    }
    for (int j = 0; j < M::kNumParams; ++j) {
      if (use != nullptr && !(*use)[j]) continue;
      const double diff =
          std::abs(ref[o * M::kNumParams + j] - other[o * M::kNumParams + j]) * param_scale(d, j);
      if (scale == 0.0) {
        if (diff != 0.0 || !std::isfinite(other[o * M::kNumParams + j])) worst = kInf;
      } else {
        worst = std::max(worst, diff / scale);
      }
    }
  }
  return std::isnan(worst) ? kInf : worst;
}

// Value and Jacobian by ceres::Jet forward-mode differentiation of M::value.
template <class M>
void jet_jacobian(const Draw<M>& d, Outputs<M>* f, Jacobian<M>* jac) {
  using J = ceres::Jet<double, M::kNumParams>;
  std::array<J, M::kNumParams> x;
  for (int j = 0; j < M::kNumParams; ++j) x[j] = J(d.x[j], j);
  const Vec3<J> l = d.l.template cast<J>(), v = d.v.template cast<J>();
  std::array<J, M::kNumOutputs> out;
  M::template value<J>(x.data(), l, v, out.data());
  for (int o = 0; o < M::kNumOutputs; ++o) {
    (*f)[o] = out[o].a;
    for (int j = 0; j < M::kNumParams; ++j) (*jac)[o * M::kNumParams + j] = out[o].v[j];
  }
}

// Central-difference step of parameter j.
//
// For a parameter of natural scale s on which the value depends smoothly at that scale, the
// central difference (f(x+h) - f(x-h)) / 2h has truncation error ~ (h/s)^2 |f| / s (from
// h^2 f''' / 6 with f''' ~ f / s^3) and rounding error ~ eps |f| / h; relative to the
// derivative ~ f / s that is (h/s)^2 + eps s / h, smallest at h = eps^(1/3) s (6e-6 s), where
// both are ~ eps^(2/3) = 4e-11.
//
// For model O's psi near the singular frame the frame turns by ~h/|m| when psi moves by h, so
// s = |m|; but the rounding error of the value is also amplified: m = M - (M.W)W is a
// difference of O(1) vectors, so its direction carries an error of ~eps/|m| radians, the
// value an error of ~eps |f| / |m|, and the quotient ~eps |f| / (|m| h). Relative to the
// derivative ~f / |m| that is eps / h, against a truncation error (h/|m|)^2: the best step is
// h = (eps |m|^2)^(1/3) (1.3e-10 at |m| = 1e-7, a thousandth of |m|) and the relative error
// there ~ (eps / |m|)^(2/3) (1.7e-6 at |m| = 1e-7, 3.7e-11 at |m| = 1). The step has to be far
// below |m|: with h ~ |m| the frame turns by a radian between the two evaluations.
template <class M>
double cd_step(const Draw<M>& d, int j) {
  if (M::kKinds[j] == Kind::kAngle) {
    const double s = angle_scale(d);
    return std::cbrt(kEps * s * s);
  }
  return std::cbrt(kEps) * param_scale(d, j);
}

// Expected relative accuracy of the central difference of parameter j (see cd_step).
template <class M>
double cd_accuracy(const Draw<M>& d, int j) {
  const double s = M::kKinds[j] == Kind::kAngle ? angle_scale(d) : 1.0;
  return std::pow(kEps / s, 2.0 / 3.0);
}

template <class M>
void central_difference_jacobian(const Draw<M>& d, Jacobian<M>* jac,
                                 std::array<bool, M::kNumParams>* use) {
  for (int j = 0; j < M::kNumParams; ++j) {
    const double h = cd_step(d, j);
    (*use)[j] = 2.0 * h < kink_margin<M>(d.x, j);
    Params<M> xp = d.x, xm = d.x;
    xp[j] += h;
    xm[j] -= h;
    const double step = xp[j] - xm[j];  // the step actually taken, after x +- h is rounded
    Outputs<M> fp, fm;
    M::template value<double>(xp.data(), d.l, d.v, fp.data());
    M::template value<double>(xm.data(), d.l, d.v, fm.data());
    for (int o = 0; o < M::kNumOutputs; ++o) {
      (*jac)[o * M::kNumParams + j] = (fp[o] - fm[o]) / step;
    }
  }
}

// Running statistics of one comparison.
struct Stats {
  int draws = 0, failures = 0, skipped = 0;
  double max_error = 0.0, max_tolerance = 0.0;
  void add(double e, double tol) {
    ++draws;
    max_error = std::max(max_error, e);
    max_tolerance = std::max(max_tolerance, tol);
    if (!(e <= tol)) ++failures;
  }
};

void print_stats(const char* model, const char* what, const char* family, const Stats& s) {
  std::printf(
      "[ summary  ] %-13s %-19s %-13s draws %6d  max error %.3e  (largest tolerance "
      "%.1e)%s\n",
      model, what, family, s.draws, s.max_error, s.max_tolerance,
      s.skipped > 0 ? ("  kink-skipped components " + std::to_string(s.skipped)).c_str() : "");
}

const char* family_name(Family f) {
  switch (f) {
    case Family::kGeneral:
      return "general";
    case Family::kGrazing:
      return "grazing";
    case Family::kNearSingular:
      return "near-singular";
    case Family::kLobeEdge:
      return "lobe edge";
  }
  return "";
}

constexpr int kNumFamilies = 4;
constexpr int kDraws[kNumFamilies] = {10000, 2000, 2000, 2000};  // per family, per model
constexpr Family kFamilies[kNumFamilies] = {Family::kGeneral, Family::kGrazing,
                                            Family::kNearSingular, Family::kLobeEdge};

template <class M>
class BrdfGradientTest : public ::testing::Test {};

struct ModelNames {
  template <class M>
  static std::string GetName(int) {
    return M::kName;
  }
};

using ModelsUnderTest = ::testing::Types<TakagiLobeFunction, OhiraLobeFunction, ChordFunction,
                                         FullModel<Lobe::kTakagi, 1>, FullModel<Lobe::kTakagi, 3>,
                                         FullModel<Lobe::kOhira, 1>, FullModel<Lobe::kOhira, 3>>;
TYPED_TEST_SUITE(BrdfGradientTest, ModelsUnderTest, ModelNames);

// Property: the hand-written gradient equals forward-mode automatic differentiation of the
// same value function, to rounding. Both evaluate the same formulas in a different order,
// each result carrying a few ulps of relative error in each term; the terms of a gradient
// component are bounded by a small multiple of the gradient's scale (the largest, d lobe /
// d s3, is a difference of two terms each at most 2 lobe / s3), so a disagreement above
// 1e-12 of the scale (4500 ulps) is not rounding: it is a wrong formula (a wrong sign or factor
// of any term gives an error of order 1). The values must agree to the same tolerance.
//
// One input is ill-conditioned: at the edge of model O's lobe x3 = V.W is a small difference
// of O(1) products, which Eigen sums in a different order for double (SIMD) and for Jet
// (scalar), so the two evaluations see x3 values differing by up to ~4 eps sum|v_k w_k|, a
// relative difference of 4 kappa with kappa = eps sum|v_k w_k| / |x3| (x3_conditioning). The
// lobe and each gradient component vary like x3^k with |k| <= 3 there, so they can only agree
// to ~12 kappa; the tolerance adds 16 kappa. (Checked: with Eigen's vectorisation off, a draw
// at x3 = 3.8e-11 that disagreed by 1.75e-7 agrees to 2e-16.) Away from the edge, and for
// model T and the chord, the added term is below 1e-13.
TYPED_TEST(BrdfGradientTest, AnalyticGradientMatchesJet) {
  using M = TypeParam;
  Rng rng(20240601);
  for (int fi = 0; fi < kNumFamilies; ++fi) {
    Stats stats;
    double worst_ratio = 0.0;  // error / tolerance
    for (int i = 0; i < kDraws[fi]; ++i) {
      const Draw<M> d = make_draw<M>(rng, kFamilies[fi]);
      Outputs<M> f, fj;
      Jacobian<M> jac, jj;
      M::analytic(d.x.data(), d.l, d.v, f.data(), jac.data());
      jet_jacobian<M>(d, &fj, &jj);
      double e = scaled_error<M>(d, f, jj, jac, nullptr);
      for (int o = 0; o < M::kNumOutputs; ++o) {
        const double fe = std::abs(f[o] - fj[o]) / std::max(std::abs(fj[o]), 1e-300);
        e = std::max(e, f[o] == fj[o] ? 0.0 : fe);
      }
      const double tolerance = 1e-12 + 16.0 * M::x3_conditioning(d.x.data(), d.l, d.v);
      stats.add(e, tolerance);
      worst_ratio = std::max(worst_ratio, e / tolerance);
      if (!(e <= tolerance) && stats.failures <= 3) {
        ADD_FAILURE() << M::kName << " " << family_name(kFamilies[fi]) << " draw " << i
                      << ": analytic vs Jet error " << e << "\n  x = "
                      << Eigen::Map<const Eigen::VectorXd>(d.x.data(), M::kNumParams).transpose()
                      << "\n  L = " << d.l.transpose() << "\n  V = " << d.v.transpose()
                      << "\n  analytic = "
                      << Eigen::Map<const Eigen::VectorXd>(jac.data(), jac.size()).transpose()
                      << "\n  jet      = "
                      << Eigen::Map<const Eigen::VectorXd>(jj.data(), jj.size()).transpose();
      }
    }
    print_stats(M::kName, "analytic vs Jet", family_name(kFamilies[fi]), stats);
    std::printf("[ summary  ] %-13s %-19s %-13s worst error / its tolerance %.3e\n", M::kName,
                "analytic vs Jet", family_name(kFamilies[fi]), worst_ratio);
    EXPECT_EQ(stats.failures, 0) << family_name(kFamilies[fi]);
  }
}

// Property: the hand-written gradient equals central differences of the double value
// function, within the accuracy central differences can reach (cd_step, cd_accuracy): a
// relative tolerance kFactor * (eps / s)^(2/3) of the gradient's scale. kFactor = 2e4 covers
// the lobes' narrowness: for a lobe of angular width w the higher derivatives grow like
// 1/w^3 (w ~ a/c down to 0.02, and less at grazing), which the step, chosen from the
// parameter's scale and not the lobe's width, does not follow. The tolerance is then 7.3e-7
// where the angle scale is 1 and grows to 3.4e-2 at |m| = 1e-7, while a wrong formula gives
// errors of order 1 (and near the singular frame the Jet comparison above stays at 1e-12).
// Measured: the worst error is about a fifth of its tolerance (chord), a twentieth for the
// lobes; the printed summary gives each model's maximum.
// Components whose step would reach a kink (chord: x3 within two steps of 0) are skipped; no
// parameter of the lobes moves their kinks (H.w = 0 for T, V.W = 0 for O: H and W depend on
// the directions only), so only the chord has skips, and the "lobe edge" draws, with V.W
// down to 1e-12, check that model O's gradient is right right next to its kink.
TYPED_TEST(BrdfGradientTest, AnalyticGradientMatchesCentralDifferences) {
  using M = TypeParam;
  constexpr double kFactor = 2e4;
  Rng rng(20240602);
  for (int fi = 0; fi < kNumFamilies; ++fi) {
    Stats stats;
    double worst_ratio = 0.0;  // error / tolerance
    for (int i = 0; i < kDraws[fi]; ++i) {
      const Draw<M> d = make_draw<M>(rng, kFamilies[fi]);
      Outputs<M> f;
      Jacobian<M> jac, cd;
      std::array<bool, M::kNumParams> use;
      M::analytic(d.x.data(), d.l, d.v, f.data(), jac.data());
      central_difference_jacobian<M>(d, &cd, &use);
      double tol = 0.0;
      for (int j = 0; j < M::kNumParams; ++j) {
        if (use[j]) tol = std::max(tol, kFactor * cd_accuracy(d, j));
        if (!use[j]) ++stats.skipped;
      }
      if (kFamilies[fi] == Family::kNearSingular && M::kFrameFollowsMirror) {
        // The psi step must be far below |m| (cd_step): the harness's own premise.
        const int k = angle_index<M>();
        ASSERT_LT(cd_step(d, k), 2e-3 * test::scratch_mirror_separation(d.l, d.x[k]));
      }
      const double e = scaled_error<M>(d, f, jac, cd, &use);
      stats.add(e, tol);
      worst_ratio = std::max(worst_ratio, e / tol);
      if (!(e <= tol) && stats.failures <= 3) {
        ADD_FAILURE() << M::kName << " " << family_name(kFamilies[fi]) << " draw " << i
                      << ": analytic vs central differences error " << e << " > " << tol
                      << "\n  x = "
                      << Eigen::Map<const Eigen::VectorXd>(d.x.data(), M::kNumParams).transpose()
                      << "\n  L = " << d.l.transpose() << "\n  V = " << d.v.transpose()
                      << "\n  analytic = "
                      << Eigen::Map<const Eigen::VectorXd>(jac.data(), jac.size()).transpose()
                      << "\n  central  = "
                      << Eigen::Map<const Eigen::VectorXd>(cd.data(), cd.size()).transpose();
      }
    }
    print_stats(M::kName, "analytic vs central", family_name(kFamilies[fi]), stats);
    std::printf("[ summary  ] %-13s %-19s %-13s worst error / its tolerance %.3e\n", M::kName,
                "analytic vs central", family_name(kFamilies[fi]), worst_ratio);
    EXPECT_EQ(stats.failures, 0) << family_name(kFamilies[fi]);
  }
}

// Property: on model O's singular frame (|m| < kOhiraSingularFrame: grazing light with its
// mirror direction along +-M, here exactly at theta_i = 90 deg or within 5e-11 rad of it)
// every model gives finite values and finite gradients, the hand-written gradient still
// matches the Jet one, and where the frame is model O's the psi derivative is exactly 0 (the
// documented fallback frame does not depend on psi). A NaN or infinity from 0/0 in the frame
// normalisation, or a psi derivative left at its 1/|m| formula, fails it.
TYPED_TEST(BrdfGradientTest, SingularFrameGivesFiniteValuesAndGradients) {
  using M = TypeParam;
  Rng rng(20240603);
  int singular = 0;
  for (int i = 0; i < 2000; ++i) {
    Draw<M> d;
    d.x = M::draw_params(rng);
    const double psi = psi_of<M>(d.x);
    const double sign = rng.sign();
    if (i % 2 == 0) {
      d.l = Vec3<double>(-sign * std::cos(psi), -sign * std::sin(psi), 0.0);  // W = sign * M
    } else {
      d.l = test::light_near_scratch_mirror(rng, psi, rng.log_uniform(1e-13, 5e-11), sign);
    }
    const Vec3<double> w = mirror_direction(d.l);
    for (int tries = 0; tries < 50; ++tries) {
      d.v = test::random_direction(rng, 0.0, 89.9);
      if (d.v.dot(w) > 0.05) break;
    }
    if (angle_index<M>() >= 0) {
      ASSERT_LT(test::scratch_mirror_separation(d.l, psi), kOhiraSingularFrame);
      ++singular;
    }
    Outputs<M> f, fj;
    Jacobian<M> jac, jj;
    M::analytic(d.x.data(), d.l, d.v, f.data(), jac.data());
    jet_jacobian<M>(d, &fj, &jj);
    for (int o = 0; o < M::kNumOutputs; ++o) {
      ASSERT_TRUE(std::isfinite(f[o])) << "draw " << i;
      ASSERT_NEAR(f[o], fj[o], 1e-12 * std::abs(f[o])) << "draw " << i;
    }
    for (int k = 0; k < M::kNumOutputs * M::kNumParams; ++k) {
      ASSERT_TRUE(std::isfinite(jac[k])) << "draw " << i << " component " << k;
      ASSERT_TRUE(std::isfinite(jj[k])) << "draw " << i << " component " << k;
    }
    // Here the angle scale is 1: the fallback frame does not turn with psi.
    ASSERT_LE(scaled_error<M>(d, f, jj, jac, nullptr), 1e-12) << "draw " << i;
    if (M::kFrameFollowsMirror) {
      for (int o = 0; o < M::kNumOutputs; ++o) {
        ASSERT_EQ(jac[o * M::kNumParams + angle_index<M>()], 0.0) << "draw " << i;
      }
    }
  }
  if (angle_index<M>() >= 0) {
    EXPECT_EQ(singular, 2000);
  }
}

// Property: model O's fallback frame (U = N projected perpendicular to W) is the limit of the
// regular frame as the light comes down to grazing in the vertical plane of the scratches
// (L = (-cos d M, sin d) with d -> 0). The lobe at d = 1e-6 rad (regular branch, |m| ~ d)
// must equal the lobe at d = 0 (fallback branch) to 1e-3 relative: the difference is O(d)
// times the lobe's narrowness (up to ~50 here), plus the rounding of the nearly singular
// frame, ~eps/d radians. A fallback along N x W instead (p and q swapped) fails it; the test
// counts how often that alternative would be told apart, to show the check has teeth. (From
// other directions the limit differs: the model itself is discontinuous there, as ohira.h
// documents.)
TEST(OhiraSingularFrame, FallbackIsTheLimitInThePlaneOfScratchesAndNormal) {
  Rng rng(20240604);
  constexpr int kDrawsHere = 500;
  int swapped_detected = 0;
  double worst = 0.0;
  for (int i = 0; i < kDrawsHere; ++i) {
    const test::Shape s = test::random_shape(rng);
    const double psi = rng.uniform(-kPi, kPi), sign = rng.sign();
    const Vec3<double> m_dir(sign * std::cos(psi), sign * std::sin(psi), 0.0);
    const auto light = [&](double delta) {
      return Vec3<double>(-std::cos(delta) * m_dir.x(), -std::cos(delta) * m_dir.y(),
                          std::sin(delta));
    };
    const Vec3<double> l0 = light(0.0), l1 = light(1e-6);
    ASSERT_LT(test::scratch_mirror_separation(l0, psi), kOhiraSingularFrame);
    ASSERT_GT(test::scratch_mirror_separation(l1, psi), 1e3 * kOhiraSingularFrame);
    // An eye near the mirror direction, off the plane of the scratches and the normal.
    const Vec3<double> w0 = mirror_direction(l0);
    Vec3<double> v;
    do {
      v = test::rotate(w0, test::random_unit(rng), rng.uniform(0.0, 0.6));
    } while (v.z() <= 0.0);
    const double lobe0 = ohira_lobe(l0, v, s.s1, s.s2, s.s3, std::cos(psi), std::sin(psi));
    const double lobe1 = ohira_lobe(l1, v, s.s1, s.s2, s.s3, std::cos(psi), std::sin(psi));
    ASSERT_GT(lobe0, 0.0);
    worst = std::max(worst, std::abs(lobe1 - lobe0) / lobe0);
    EXPECT_NEAR(lobe1, lobe0, 1e-3 * lobe0) << "draw " << i;
    // The alternative fallback U' = N x W (hence V_O' = W x U' = -N here).
    const Vec3<double> n(0.0, 0.0, 1.0);
    const Vec3<double> u_alt = n.cross(w0).normalized();
    const double lobe_alt =
        chord(v.dot(u_alt), v.dot(w0.cross(u_alt)), v.dot(w0), s.s1, s.s2, s.s3);
    if (std::abs(lobe_alt - lobe0) > 1e-3 * lobe0) ++swapped_detected;
  }
  std::printf(
      "[ summary  ] fallback frame: worst relative jump %.2e at d = 1e-6; the p<->q "
      "swapped fallback would be detected in %d of %d draws\n",
      worst, swapped_detected, kDrawsHere);
  EXPECT_GT(swapped_detected, kDrawsHere * 9 / 10);
}

// The one body of lobe_T (takagi_kernel, lobe_kernel.h: reciprocal semi-axes, branch-free)
// is the paper's chord of the facet ellipsoid written with divisions, to rounding, over random
// half vectors (both hemispheres) and semi-axes spanning three decades, and exactly 0 below
// the surface; TakagiLobe's value and gradient are takagi_lobe()'s exactly.
TEST(TakagiLobe, IsThePapersChordToRounding) {
  Rng rng(20261215);
  double worst = 0.0;
  const Vec3<double> unused(0.0, 0.0, 1.0);  // model T reads the half vector alone
  for (int i = 0; i < 20000; ++i) {
    const Vec3<double> h = test::random_unit(rng);
    const double c = std::exp(rng.uniform(-3.0, 3.0));
    const double a = c * std::exp(rng.uniform(-7.0, 0.5)), b = c * std::exp(rng.uniform(-7.0, 0.5));
    const double psi = rng.uniform(-3.2, 3.2), cp = std::cos(psi), sp = std::sin(psi);
    TakagiGradient<double> ref;
    const double v_ref = takagi_lobe(h, a, b, c, cp, sp, &ref);
    const TakagiLobe<double> lobe(a, b, c, psi);
    double grad[4];
    const double v_fast = lobe.value_and_gradient(unused, unused, h, grad);
    ASSERT_EQ(v_fast, v_ref);
    ASSERT_EQ(lobe.value(unused, unused, h), v_ref);
    ASSERT_EQ(takagi_lobe(h, a, b, c, cp, sp), v_ref);
    EXPECT_EQ(grad[0], ref.d_a);
    EXPECT_EQ(grad[1], ref.d_b);
    EXPECT_EQ(grad[2], ref.d_c);
    EXPECT_EQ(grad[3], ref.d_psi);
    // The paper's form: M = (cos psi, sin psi, 0), N x M, N; chord = 2 (hw/c) / D.
    const Vec3<double> m(cp, sp, 0.0), n(0.0, 0.0, 1.0);
    const double hu = h.dot(m), hv = h.dot(n.cross(m)), hw = h.dot(n);
    if (!(hw > 0.0)) {
      EXPECT_EQ(v_ref, 0.0);
      for (double d : grad) EXPECT_EQ(d, 0.0);
      continue;
    }
    const double paper =
        2.0 * (hw / c) / ((hu / a) * (hu / a) + (hv / b) * (hv / b) + (hw / c) * (hw / c));
    const double e = std::abs(v_ref - paper) / paper;
    worst = std::max(worst, e);
    ASSERT_LE(e, 16 * kEps) << "draw " << i << ": a " << a << " b " << b << " c " << c;
  }
  std::printf("[ summary  ] lobe_T against the paper's form: worst relative difference %.2e\n",
              worst);
}

// The one body of lobe_O (ohira_kernel: branch-free, the singular frame by selection) is
// Ohira's ellipsoid around the mirror direction written out with vectors and divisions,
// W = 2 (N.L) N - L, U = m / |m|, V_O = W x U, to rounding wherever the frame is not near
// its singularity (|m| > 1e-3).
TEST(OhiraLobe, IsOhirasEllipsoidToRounding) {
  Rng rng(20261217);
  double worst = 0.0;
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3<double> l = test::random_direction(rng, 0.0, 89.9);
    const Vec3<double> v = test::random_direction(rng, 0.0, 89.9);
    const std::array<double, 4> x = draw_lobe_params(rng);
    const double cp = std::cos(x[3]), sp = std::sin(x[3]);
    const Vec3<double> n(0.0, 0.0, 1.0), mdir(cp, sp, 0.0);
    const Vec3<double> w = 2.0 * n.dot(l) * n - l;
    const Vec3<double> m = mdir - mdir.dot(w) * w;
    if (m.norm() < 1e-3) continue;
    const Vec3<double> u = m / m.norm(), vo = w.cross(u);
    const double x1 = v.dot(u), x2 = v.dot(vo), x3 = v.dot(w);
    const double value = ohira_lobe(l, v, x[0], x[1], x[2], cp, sp);
    if (!(x3 > 0.0)) {
      EXPECT_EQ(value, 0.0);
      continue;
    }
    const double q1 = x1 / x[0], q2 = x2 / x[1], q3 = x3 / x[2];
    const double ohira = 2.0 * q3 / (q1 * q1 + q2 * q2 + q3 * q3);
    // The components carry rounding of their own size (|x| <= 1), relative to the lobe's peak.
    const double e = std::abs(value - ohira) / (2.0 * x[2]);
    worst = std::max(worst, e);
    ++compared;
    ASSERT_LE(e, 1e-13) << "draw " << i;
  }
  EXPECT_GT(compared, 5000);
  std::printf(
      "[ summary  ] lobe_O against the vector form: %d lit draws, worst difference %.2e "
      "of the peak\n",
      compared, worst);
}

// OhiraLobe is ohira_lobe() of its parameters, value and gradient, exactly; its chord
// components are those of its frame (ohira_frame_kernel).
TEST(OhiraLobe, IsTheLobeOfItsParameters) {
  Rng rng(20261216);
  for (int i = 0; i < 2000; ++i) {
    const Vec3<double> l = test::random_direction(rng, 0.0, 89.9);
    const Vec3<double> v = test::random_direction(rng, 0.0, 89.9);
    const std::array<double, 4> x = draw_lobe_params(rng);
    const double cp = std::cos(x[3]), sp = std::sin(x[3]);
    OhiraGradient<double> ref;
    const double v_ref = ohira_lobe(l, v, x[0], x[1], x[2], cp, sp, &ref);
    const OhiraLobe<double> lobe(x[0], x[1], x[2], x[3]);
    double grad[4];
    EXPECT_EQ(lobe.value_and_gradient(l, v, half_vector(l, v), grad), v_ref);
    EXPECT_EQ(lobe.value(l, v, half_vector(l, v)), ohira_lobe(l, v, x[0], x[1], x[2], cp, sp));
    EXPECT_EQ(grad[0], ref.d_p);
    EXPECT_EQ(grad[1], ref.d_q);
    EXPECT_EQ(grad[2], ref.d_r);
    EXPECT_EQ(grad[3], ref.d_psi);
    double x1, x2, x3;
    lobe.chord_components(l, v, half_vector(l, v), &x1, &x2, &x3);
    EXPECT_EQ(chord(x1, x2, x3, x[0], x[1], x[2]), ohira_lobe(l, v, x[0], x[1], x[2], cp, sp));
  }
}

}  // namespace
}  // namespace anisofit
