// What the data cannot tell (docs/models.md, "Gauge"): both lobes are homogeneous of degree 1 in
// their semi-axes, so (s1, s2, s3, ks) and (s s1, s s2, s s3, ks / s) give the same
// intensities, and the Jacobian of model_intensity has the null vector (s1, s2, s3, -ks).
// Also the discrete symmetries: model T's (a, b, psi) ~ (b, a, psi + 90 deg), model O's
// psi ~ psi + 180 deg, and the absence of the 90-degree swap for model O.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "brdf/frame.h"
#include "brdf/model.h"
#include "brdf/ohira.h"
#include "brdf/takagi.h"
#include "tests/brdf_test_util.h"

namespace anisofit {
namespace {

using test::Rng;

struct Case {
  Lobe lobe;
  int channels;
  const char* name;
};
constexpr Case kCases[] = {{Lobe::kTakagi, 1, "takagi/1"},
                           {Lobe::kTakagi, 3, "takagi/3"},
                           {Lobe::kOhira, 1, "ohira/1"},
                           {Lobe::kOhira, 3, "ohira/3"}};

// Full parameter vector (model.h layout) with realistic random values.
std::vector<double> random_full_params(Rng& rng, int channels) {
  std::vector<double> x(num_full_params(channels));
  const test::Shape s = test::random_shape(rng);
  x[kIndexS1] = s.s1, x[kIndexS2] = s.s2, x[kIndexS3] = s.s3;
  x[kIndexPsi] = rng.uniform(-kPi, kPi);
  for (int ch = 0; ch < channels; ++ch) {
    x[index_ks(channels, ch)] = rng.log_uniform(0.01, 5.0);
    x[index_kd(channels, ch)] = rng.log_uniform(0.01, 1.0);
    x[index_ka(channels, ch)] = rng.log_uniform(1e-3, 0.1);
  }
  return x;
}

// Light and eye: for model O an eye inside the lobe (V.W > 0) most of the time, so that
// the lobe, and with it the gauge terms, are not all 0.
void random_geometry(Rng& rng, Lobe lobe, Vec3<double>* l, Vec3<double>* v) {
  *l = test::random_direction(rng, 0.0, 89.9);
  for (int tries = 0; tries < 50; ++tries) {
    *v = test::random_direction(rng, 0.0, 89.9);
    if (lobe == Lobe::kTakagi || v->dot(mirror_direction(*l)) > 0.0) break;
  }
}

// Property: J g = 0 for the gauge vector g = (s1, s2, s3, 0, -ks, 0, 0) (every channel's ks),
// because s1 dL/ds1 + s2 dL/ds2 + s3 dL/ds3 = L (Euler, degree 1). Measured relative to the
// sum of the magnitudes of the terms J_ij g_j: rounding leaves a few ulps of that sum, so
// 1e-13 (450 ulps) is generous, while a wrong semi-axis derivative, or a lobe not
// homogeneous of degree 1, leaves a residual of order 1. Negative control: g+ = (s1, s2, s3,
// 0, +ks, ...) gives J g+ = 2 ks L, far from 0 and equal to that value.
TEST(Gauge, JacobianAnnihilatesTheScalingVector) {
  Rng rng(7001);
  for (const Case& c : kCases) {
    const int n = num_full_params(c.channels);
    double worst_null = 0.0, least_plus = 1e300;
    int nonzero = 0;
    for (int i = 0; i < 5000; ++i) {
      const std::vector<double> x = random_full_params(rng, c.channels);
      Vec3<double> l, v;
      random_geometry(rng, c.lobe, &l, &v);
      std::vector<double> out(c.channels), jac(c.channels * n);
      model_intensity(c.lobe, c.channels, x.data(), l, v, out.data(), jac.data());
      std::vector<double> g(n, 0.0), g_plus(n, 0.0);
      for (int k = 0; k < 3; ++k) g[k] = g_plus[k] = x[k];
      for (int ch = 0; ch < c.channels; ++ch) {
        g[index_ks(c.channels, ch)] = -x[index_ks(c.channels, ch)];
        g_plus[index_ks(c.channels, ch)] = x[index_ks(c.channels, ch)];
      }
      for (int ch = 0; ch < c.channels; ++ch) {
        const double* row = &jac[ch * n];
        double null = 0.0, plus = 0.0, terms = 0.0;
        for (int j = 0; j < n; ++j) {
          null += row[j] * g[j];
          plus += row[j] * g_plus[j];
          terms += std::abs(row[j] * g[j]);
        }
        if (terms == 0.0) continue;  // eye beyond model O's lobe: every term is 0
        ++nonzero;
        const double ks_lobe = x[index_ks(c.channels, ch)] * row[index_ks(c.channels, ch)];
        worst_null = std::max(worst_null, std::abs(null) / terms);
        least_plus = std::min(least_plus, std::abs(plus) / terms);
        EXPECT_LE(std::abs(null), 1e-13 * terms) << c.name << " draw " << i << " channel " << ch;
        EXPECT_NEAR(plus, 2.0 * ks_lobe, 1e-13 * terms) << c.name << " draw " << i;
        EXPECT_GT(std::abs(plus), 0.1 * terms) << c.name << " draw " << i;
      }
    }
    std::printf(
        "[ summary  ] %-9s gauge null vector: %d rows, max |J g| / sum|terms| %.2e; "
        "control (+ks): min |J g+| / sum|terms| %.3f\n",
        c.name, nonzero, worst_null, least_plus);
    EXPECT_GT(nonzero, 2500) << c.name;
  }
}

// Property: intensities are unchanged when the semi-axes are scaled by s and every ks by 1/s,
// for s from 1e-3 to 1e3 (relative 1e-13: the lobe is computed with a few ulps of error, and
// the scaling itself is exact up to rounding). Negative control: scaling the semi-axes alone
// changes the specular part by the factor s, so the intensity differs.
TEST(Gauge, ScalingSemiAxesAndInverseKsLeavesIntensitiesUnchanged) {
  Rng rng(7002);
  for (const Case& c : kCases) {
    int controls = 0;
    for (int i = 0; i < 5000; ++i) {
      std::vector<double> x = random_full_params(rng, c.channels);
      Vec3<double> l, v;
      random_geometry(rng, c.lobe, &l, &v);
      const double s = rng.log_uniform(1e-3, 1e3);
      std::vector<double> scaled = x, axes_only = x;
      for (int k = 0; k < 3; ++k) scaled[k] *= s, axes_only[k] *= s;
      for (int ch = 0; ch < c.channels; ++ch) scaled[index_ks(c.channels, ch)] /= s;
      std::vector<double> out(c.channels), out_scaled(c.channels), out_axes(c.channels);
      model_intensity(c.lobe, c.channels, x.data(), l, v, out.data());
      model_intensity(c.lobe, c.channels, scaled.data(), l, v, out_scaled.data());
      model_intensity(c.lobe, c.channels, axes_only.data(), l, v, out_axes.data());
      for (int ch = 0; ch < c.channels; ++ch) {
        EXPECT_NEAR(out_scaled[ch], out[ch], 1e-13 * out[ch]) << c.name << " draw " << i;
        const double diffuse = x[index_ka(c.channels, ch)] + x[index_kd(c.channels, ch)] * l.z();
        const double specular = out[ch] - diffuse;
        if (specular > 1e-3 * out[ch] && std::abs(s - 1.0) > 0.1) {
          ++controls;
          EXPECT_NEAR(out_axes[ch] - diffuse, s * specular, 1e-12 * (s * specular + diffuse))
              << c.name << " draw " << i;
          EXPECT_GT(std::abs(out_axes[ch] - out[ch]), 1e-5 * out[ch]) << c.name;
        }
      }
    }
    EXPECT_GT(controls, 1000) << c.name;
  }
}

// Property: a model is evaluated in the unit gauge whatever gauge it is given in (model.h
// unit_gauge_lobe), so scaling the semi-axes by s and ks by 1/s leaves the intensities
// unchanged to 1e-13 relative even for s from 1e-290 to 1e290 (semi-axes and ks far beyond
// the range where (h/s)^2 is a normal double), and the Jacobian transforms as the
// reparametrisation says: d/d(s1, s2, s3) times 1/s, d/d ks times s, d/d (psi, kd, ka)
// unchanged. (Evaluated in the given gauge, the chord's squares underflow or overflow there
// and the values and derivatives are rounded subnormals, zeros or NaN.)
TEST(Gauge, ExtremeGaugesEvaluateAsTheUnitGauge) {
  Rng rng(7005);
  for (const Case& c : kCases) {
    const int n = num_full_params(c.channels);
    for (int i = 0; i < 2000; ++i) {
      std::vector<double> x = random_full_params(rng, c.channels);
      Vec3<double> l, v;
      random_geometry(rng, c.lobe, &l, &v);
      const double s =
          rng.chance(0.5) ? rng.log_uniform(1e200, 1e290) : rng.log_uniform(1e-290, 1e-200);
      std::vector<double> scaled = x;
      for (int k = 0; k < 3; ++k) scaled[k] *= s;
      for (int ch = 0; ch < c.channels; ++ch) scaled[index_ks(c.channels, ch)] /= s;
      std::vector<double> out(c.channels), out_scaled(c.channels);
      std::vector<double> jac(c.channels * n), jac_scaled(c.channels * n);
      model_intensity(c.lobe, c.channels, x.data(), l, v, out.data(), jac.data());
      model_intensity(c.lobe, c.channels, scaled.data(), l, v, out_scaled.data(),
                      jac_scaled.data());
      for (int ch = 0; ch < c.channels; ++ch) {
        ASSERT_NEAR(out_scaled[ch], out[ch], 1e-13 * out[ch]) << c.name << " draw " << i;
        for (int j = 0; j < n; ++j) {
          double factor = 1.0;
          if (j < 3) factor = 1.0 / s;
          if (j == index_ks(c.channels, ch)) factor = s;
          const double want = jac[ch * n + j] * factor;
          // Relative to the row's largest semi-axis derivative in the same units (times s3
          // for psi, a difference of such terms), so that a derivative that cancels to
          // rounding in one gauge may cancel to other rounding in the other.
          double largest = 0.0;
          for (int k = 0; k < 3; ++k) largest = std::max(largest, std::abs(jac[ch * n + k]));
          const double terms = j < 3 ? largest / s : j == kIndexPsi ? largest * x[kIndexS3] : 0.0;
          const double tolerance = 1e-12 * (std::abs(want) + terms);
          ASSERT_NEAR(jac_scaled[ch * n + j], want, tolerance)
              << c.name << " draw " << i << " column " << j;
        }
      }
    }
  }
}

// Property: the lobes peak at 2 s3, the value that makes ks s3 gauge-invariant (docs/models.md: the
// peak intensity is 2 ks c): lobe_T = 2c for H = N, lobe_O = 2r for V = W, and no random
// direction exceeds it.
TEST(Gauge, LobesPeakAtTwiceTheNormalSemiAxis) {
  Rng rng(7003);
  for (int i = 0; i < 2000; ++i) {
    const test::Shape s = test::random_shape(rng);
    const double psi = rng.uniform(-kPi, kPi), cp = std::cos(psi), sp = std::sin(psi);
    const Vec3<double> n(0.0, 0.0, 1.0);
    EXPECT_NEAR(takagi_lobe(n, s.s1, s.s2, s.s3, cp, sp), 2.0 * s.s3, 1e-14 * s.s3);
    const Vec3<double> l = test::random_direction(rng, 0.0, 89.9);
    EXPECT_NEAR(ohira_lobe(l, mirror_direction(l), s.s1, s.s2, s.s3, cp, sp), 2.0 * s.s3,
                1e-13 * s.s3);
    const Vec3<double> v = test::random_direction(rng, 0.0, 89.9);
    EXPECT_LE(takagi_lobe(half_vector(l, v), s.s1, s.s2, s.s3, cp, sp), 2.0 * s.s3 * (1 + 1e-14));
    EXPECT_LE(ohira_lobe(l, v, s.s1, s.s2, s.s3, cp, sp), 2.0 * s.s3 * (1 + 1e-14));
  }
}

// Property (docs/models.md, psi): model T's (a, b, psi) and (b, a, psi + 90 deg) are the same
// surface, to rounding; model O's psi and psi + 180 deg are the same. Model O has no 90-degree
// swap: (q, p, psi + 90 deg) differs from (p, q, psi) except in special geometry (normal
// incidence). The last is a measured statement: the test prints the fraction of draws in which
// the swap changes lobe_O by more than 1e-6 relative and requires it to be the majority.
TEST(Gauge, DiscreteSymmetriesOfThePsiParametrisation) {
  Rng rng(7004);
  constexpr int kDrawsHere = 5000;
  int ohira_swap_differs = 0, ohira_nonzero = 0;
  for (int i = 0; i < kDrawsHere; ++i) {
    const test::Shape s = test::random_shape(rng);
    const double psi = rng.uniform(-kPi, kPi);
    Vec3<double> l, v;
    random_geometry(rng, Lobe::kOhira, &l, &v);
    const Vec3<double> h = half_vector(l, v);
    const double t = takagi_lobe(h, s.s1, s.s2, s.s3, std::cos(psi), std::sin(psi));
    const double t_swap =
        takagi_lobe(h, s.s2, s.s1, s.s3, std::cos(psi + kPi / 2), std::sin(psi + kPi / 2));
    EXPECT_NEAR(t_swap, t, 1e-12 * t) << "draw " << i;
    const double o = ohira_lobe(l, v, s.s1, s.s2, s.s3, std::cos(psi), std::sin(psi));
    const double o_turn =
        ohira_lobe(l, v, s.s1, s.s2, s.s3, std::cos(psi + kPi), std::sin(psi + kPi));
    EXPECT_NEAR(o_turn, o, 1e-12 * o) << "draw " << i;
    if (o > 0.0) {
      ++ohira_nonzero;
      const double o_swap =
          ohira_lobe(l, v, s.s2, s.s1, s.s3, std::cos(psi + kPi / 2), std::sin(psi + kPi / 2));
      if (std::abs(o_swap - o) > 1e-6 * o) ++ohira_swap_differs;
    }
  }
  std::printf(
      "[ summary  ] model O: (q, p, psi + 90) differs from (p, q, psi) in %d of %d "
      "draws with lobe_O > 0\n",
      ohira_swap_differs, ohira_nonzero);
  EXPECT_GT(ohira_swap_differs, ohira_nonzero / 2);
  // At normal incidence the projection of M perpendicular to W = N is M itself, and the swap
  // is a symmetry of model O too.
  for (int i = 0; i < 200; ++i) {
    const test::Shape s = test::random_shape(rng);
    const double psi = rng.uniform(-kPi, kPi);
    const Vec3<double> l(0.0, 0.0, 1.0), v = test::random_direction(rng, 0.0, 89.9);
    const double o = ohira_lobe(l, v, s.s1, s.s2, s.s3, std::cos(psi), std::sin(psi));
    const double o_swap =
        ohira_lobe(l, v, s.s2, s.s1, s.s3, std::cos(psi + kPi / 2), std::sin(psi + kPi / 2));
    EXPECT_NEAR(o_swap, o, 1e-12 * o);
  }
}

}  // namespace
}  // namespace anisofit
