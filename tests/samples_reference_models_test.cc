// The reference models of samples/reference_models.h: their normalisation (energy), their
// symmetries and known values, so that data "made by another model" is made by that model.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/angles.h"
#include "core/error.h"
#include "samples/reference_models.h"

namespace anisofit {
namespace {

// Midpoint rule over the upper hemisphere in (theta, phi): sum of g(w) dw.
double hemisphere_integral(const std::function<double(const Vec3<double>&)>& g, int n_theta = 3000,
                           int n_phi = 720) {
  const double dt = 0.5 * kPi / n_theta, dp = 2.0 * kPi / n_phi;
  double sum = 0.0;
  for (int i = 0; i < n_theta; ++i) {
    const double t = (i + 0.5) * dt;
    const double st = std::sin(t), ct = std::cos(t);
    for (int j = 0; j < n_phi; ++j) {
      const double p = (j + 0.5) * dp;
      sum += g({st * std::cos(p), st * std::sin(p), ct}) * st;
    }
  }
  return sum * dt * dp;
}

Vec3<double> dir(double theta_deg, double phi_deg) {
  return direction_from_degrees(theta_deg, phi_deg);
}

// The GGX normal distribution is a distribution of facets: its projected area is that of
// the surface, the integral of D(h) cos theta_h over the hemisphere is 1, anisotropic and
// turned or not. A wrong constant or exponent in D breaks it.
TEST(ReferenceModels, GgxNormalDistributionIsNormalised) {
  for (const GgxParams& p : {GgxParams{0, 1, 0.1, 0.1, 0.0}, GgxParams{0, 1, 0.08, 0.3, 0.4},
                             GgxParams{0, 1, 0.5, 0.2, -1.0}}) {
    const double area =
        hemisphere_integral([&](const Vec3<double>& h) { return ggx_ndf(p, h) * h.z(); });
    EXPECT_NEAR(area, 1.0, 2e-3) << "alpha " << p.alpha_x << ", " << p.alpha_y;
  }
}

// Smith's masking function is consistent with its distribution: the facets seen from a
// direction o project onto the area seen from o, G1(o) * integral of max(0, o.m) D(m) dm =
// cos theta_o (Heitz 2014), G1 = 1 / (1 + Lambda(o)). A wrong Lambda breaks it.
TEST(ReferenceModels, GgxMaskingMatchesItsDistribution) {
  const GgxParams p{0, 1, 0.1, 0.4, 0.3};
  for (const Vec3<double>& o : {dir(0, 0), dir(40, 20), dir(70, 100), dir(80, 17)}) {
    const double seen = hemisphere_integral(
        [&](const Vec3<double>& m) { return std::max(0.0, o.dot(m)) * ggx_ndf(p, m); });
    EXPECT_NEAR(seen / (1.0 + ggx_lambda(p, o)), o.z(), 3e-3 * std::max(o.z(), 0.1))
        << "view " << o.transpose();
  }
}

// Energy: with l = v = n every facet faces the right way, G2 = 1 and D(n) = 1/(pi ax ay),
// so f = kd/pi + ks/(4 pi ax ay) (GGX); Ward's value there is rho_d/pi + rho_s/(4 pi ax ay).
TEST(ReferenceModels, KnownValuesAtNormalIncidence) {
  const Vec3<double> n(0, 0, 1);
  const GgxParams g{0.2, 0.7, 0.05, 0.2, 0.6};
  EXPECT_NEAR(ggx_brdf(g, n, n), 0.2 / kPi + 0.7 / (4 * kPi * 0.05 * 0.2), 1e-12);
  const WardParams w{0.1, 0.21, 0.04, 0.09, 0.3};
  EXPECT_NEAR(ward_brdf(w, n, n), 0.1 / kPi + 0.21 / (4 * kPi * 0.04 * 0.09), 1e-12);
  // Below the horizon nothing is reflected.
  EXPECT_EQ(ggx_brdf(g, dir(30, 0), Vec3<double>(0.5, 0, -0.2).normalized()), 0.0);
  EXPECT_EQ(ward_brdf(w, Vec3<double>(0.5, 0, -0.2).normalized(), dir(30, 0)), 0.0);
}

// Energy: Ward's normalisation makes the specular lobe of a normal beam reflect rho_s, up to
// terms of order alpha^2 (its derivation expands tan, cos and the solid angle to first
// order), so at alphas <= 0.1 the directional albedo is within 2 % of rho_s; GGX with
// Smith masking loses a little energy, never gains: albedo <= ks, and at these
// roughnesses within 3 % of it at normal incidence (single scattering loses only the
// light that masking removes, of order alpha^2).
TEST(ReferenceModels, DirectionalAlbedoOfANormalBeam) {
  const Vec3<double> n(0, 0, 1);
  const WardParams w{0.0, 1.0, 0.05, 0.1, 0.2};
  const double ward_albedo =
      hemisphere_integral([&](const Vec3<double>& v) { return ward_brdf(w, n, v) * v.z(); });
  EXPECT_NEAR(ward_albedo, 1.0, 0.02);
  const GgxParams g{0.0, 1.0, 0.05, 0.1, 0.2};
  const double ggx_albedo =
      hemisphere_integral([&](const Vec3<double>& v) { return ggx_brdf(g, n, v) * v.z(); });
  EXPECT_LE(ggx_albedo, 1.0 + 1e-3);
  EXPECT_GT(ggx_albedo, 0.97);
}

// Reciprocity f(l, v) = f(v, l); psi and psi + 180 deg are the same surface; swapping the
// alphas is the same as turning the scratches by 90 deg.
TEST(ReferenceModels, ReciprocityAndSymmetries) {
  const WardParams w{0.1, 0.3, 0.06, 0.2, 0.5};
  const GgxParams g{0.1, 0.6, 0.06, 0.2, 0.5};
  WardParams w_turned = w, w_swapped = w;
  GgxParams g_turned = g, g_swapped = g;
  w_turned.psi += kPi, g_turned.psi += kPi;
  w_swapped.alpha_x = w.alpha_y, w_swapped.alpha_y = w.alpha_x, w_swapped.psi += 0.5 * kPi;
  g_swapped.alpha_x = g.alpha_y, g_swapped.alpha_y = g.alpha_x, g_swapped.psi += 0.5 * kPi;
  for (const auto& [l, v] :
       {std::pair{dir(30, 10), dir(40, 200)}, std::pair{dir(75, 80), dir(60, 250)},
        std::pair{dir(5, 300), dir(85, 130)}}) {
    const double fw = ward_brdf(w, l, v), fg = ggx_brdf(g, l, v);
    EXPECT_GT(fw, 0.0);
    EXPECT_GT(fg, 0.0);
    EXPECT_NEAR(ward_brdf(w, v, l), fw, 1e-12 * fw);
    EXPECT_NEAR(ggx_brdf(g, v, l), fg, 1e-12 * fg);
    EXPECT_NEAR(ward_brdf(w_turned, l, v), fw, 1e-12 * fw);
    EXPECT_NEAR(ggx_brdf(g_turned, l, v), fg, 1e-12 * fg);
    EXPECT_NEAR(ward_brdf(w_swapped, l, v), fw, 1e-12 * fw);
    EXPECT_NEAR(ggx_brdf(g_swapped, l, v), fg, 1e-12 * fg);
  }
}

// The half-width tangents are where each lobe's half-vector term falls to half its peak.
TEST(ReferenceModels, HalfWidthTangentsAreHalfMaxima) {
  const double a = 0.07;
  const double tw = ward_half_width_tangent(a);
  EXPECT_NEAR(std::exp(-tw * tw / (a * a)), 0.5, 1e-12);
  const double tg = ggx_half_width_tangent(a);
  EXPECT_NEAR(1.0 / std::pow(1.0 + tg * tg / (a * a), 2), 0.5, 1e-12);
}

// The generators use the shared designs and noise: the clean Ward samples equal the model at
// each geometry, and impossible parameters are refused with their name.
TEST(ReferenceModels, SamplesFollowTheModelAndRefuseBadParameters) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 50;
  const WardParams w{0.1, 0.21, 0.04, 0.09, 0.2};
  const Dataset data = synthesize_ward(w, d, Noise{}, 7);
  ASSERT_EQ(data.size(), 50u);
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_DOUBLE_EQ(data.brdf[0][i], ward_brdf(w, data.light(i), data.view(i)));
  }
  GgxParams bad;
  bad.alpha_y = -0.1;
  try {
    synthesize_ggx(bad, d, Noise{}, 1);
    FAIL() << "negative alpha accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("alpha_y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace anisofit
