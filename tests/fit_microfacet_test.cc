// The renderer's model (brdf/ggx.h) and its fit to models T and O (fit/microfacet_fit.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "brdf/ggx.h"
#include "core/error.h"
#include "fit/microfacet_fit.h"

namespace anisofit {
namespace {

// D is a distribution of normals: its projected area integrates to 1 over the hemisphere,
// sum D(h) cos theta_h dw_h = 1, for any pair of roughnesses. D is read from the specular term
// at normal light (L = N, H halfway to V), where G and the cosines are known exactly.
TEST(Ggx, DistributionIntegratesToOneProjected) {
  for (const auto& [au, av] : {std::pair{0.05, 0.3}, std::pair{0.2, 0.2}, std::pair{0.5, 0.1}}) {
    // Integrate over h in polar coordinates with theta_h = t^2 (fine near the normal).
    const int nt = 4000, np = 256;
    double sum = 0.0;
    for (int i = 0; i < nt; ++i) {
      const double t = (i + 0.5) / nt * std::sqrt(0.5 * kPi), th = t * t,
                   dth = 2 * t / nt * std::sqrt(0.5 * kPi);
      for (int j = 0; j < np; ++j) {
        const double ph = (j + 0.5) * 2 * kPi / np;
        const double hu = std::sin(th) * std::cos(ph), hv = std::sin(th) * std::sin(ph),
                     hw = std::cos(th);
        const double e = hu * hu / (au * au) + hv * hv / (av * av) + hw * hw;
        const double d = 1.0 / (kPi * au * av * e * e);
        sum += d * hw * std::sin(th) * dth * 2 * kPi / np;
      }
    }
    EXPECT_NEAR(sum, 1.0, 2e-3) << au << " " << av;
  }
}

// The specular term against D, G and the cosines written out for one geometry: the light at
// the normal, so H is halfway between N and V, Lambda(L) = 0 and both G forms reduce to
// 1 / (1 + Lambda(V)).
TEST(Ggx, SpecularTermMatchesItsFactorsAtNormalLight) {
  const double au = 0.1, av = 0.4, theta_o = 0.7, phi_o = 0.9;
  const Vec3<double> l(0, 0, 1);
  const Vec3<double> v(std::sin(theta_o) * std::cos(phi_o), std::sin(theta_o) * std::sin(phi_o),
                       std::cos(theta_o));
  const Vec3<double> h = (l + v).normalized();
  const double e = h.x() * h.x() / (au * au) + h.y() * h.y() / (av * av) + h.z() * h.z();
  const double d = 1.0 / (kPi * au * av * e * e);
  const double t2 = (au * au * v.x() * v.x() + av * av * v.y() * v.y()) / (v.z() * v.z());
  const double lambda = 0.5 * (std::sqrt(1 + t2) - 1);
  const double expected = d / (1 + lambda) / (4 * v.z());
  for (Masking m : {Masking::kSeparable, Masking::kHeightCorrelated}) {
    EXPECT_NEAR(ggx_specular(l, v, au, av, 1.0, 0.0, m), expected, 1e-12 * expected);
  }
  // Away from the normal the two forms differ: the correlated G is the larger.
  const Vec3<double> l2(std::sin(1.0), 0, std::cos(1.0));
  EXPECT_GT(ggx_specular(l2, v, au, av, 1.0, 0.0, Masking::kHeightCorrelated),
            ggx_specular(l2, v, au, av, 1.0, 0.0, Masking::kSeparable));
}

// Turning the frame by psi turns u: the term at (l, v) with psi equals the term at the
// directions turned back by psi with psi = 0.
TEST(Ggx, PsiTurnsTheTangentFrame) {
  const double psi = 0.6;
  auto turn = [](const Vec3<double>& d, double a) {
    return Vec3<double>(std::cos(a) * d.x() - std::sin(a) * d.y(),
                        std::sin(a) * d.x() + std::cos(a) * d.y(), d.z());
  };
  const Vec3<double> l = Vec3<double>(0.3, 0.2, 0.9).normalized();
  const Vec3<double> v = Vec3<double>(-0.4, 0.1, 0.8).normalized();
  const double a = ggx_specular(l, v, 0.1, 0.4, std::cos(psi), std::sin(psi), Masking::kSeparable);
  const double b =
      ggx_specular(turn(l, -psi), turn(v, -psi), 0.1, 0.4, 1.0, 0.0, Masking::kSeparable);
  EXPECT_NEAR(a, b, 1e-12 * b);
}

ModelParams brushed(double psi_deg) {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.s1 = 0.08, p.s2 = 0.3, p.s3 = 1.0, p.ks = {1, 1, 1}, p.kd = {0.2, 0.2, 0.2};
  p.set("psi", 0, psi_deg);
  return p;
}

// The fit's grid covers half a turn of the half vector's azimuth, which holds when the models
// are unchanged by a half turn about the normal: T and O (any psi, any shape), and GGX.
TEST(MicrofacetFit, ModelsAreUnchangedByAHalfTurn) {
  auto turn = [](const Vec3<double>& d) { return Vec3<double>(-d.x(), -d.y(), d.z()); };
  for (Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    ModelParams p = ModelParams::defaults(lobe);
    p.set("psi", 0, 37.0);
    for (double ti : {10.0, 45.0, 80.0})
      for (double to : {5.0, 50.0, 85.0})
        for (double dp : {0.0, 70.0, 180.0, 250.0}) {
          const Vec3<double> l = direction_from_degrees(ti, 20.0);
          const Vec3<double> v = direction_from_degrees(to, 20.0 + dp);
          const double a = intensity(p, l, v)[0], b = intensity(p, turn(l), turn(v))[0];
          EXPECT_NEAR(a, b, 1e-12 * std::fabs(a)) << ti << " " << to << " " << dp;
          const double ga =
              ggx_specular(l, v, 0.1, 0.4, std::cos(0.6), std::sin(0.6), Masking::kSeparable);
          const double gb = ggx_specular(turn(l), turn(v), 0.1, 0.4, std::cos(0.6), std::sin(0.6),
                                         Masking::kSeparable);
          EXPECT_NEAR(ga, gb, 1e-12 * ga);
        }
  }
}

// The fit follows the model's frame: a model turned by psi gives the same roughnesses and the
// same errors, with the material turned by the same psi.
TEST(MicrofacetFit, FollowsTheModelsScratchDirection) {
  const MicrofacetFit a = fit_microfacet(brushed(0), Masking::kSeparable);
  const MicrofacetFit b = fit_microfacet(brushed(30), Masking::kSeparable);
  EXPECT_NEAR(b.material.psi, 30 * kDegToRad, 1e-12);
  EXPECT_NEAR(a.material.alpha_u, b.material.alpha_u, 0.02 * a.material.alpha_u);
  EXPECT_NEAR(a.material.alpha_v, b.material.alpha_v, 0.02 * a.material.alpha_v);
  EXPECT_NEAR(a.errors.all.relative_rms, b.errors.all.relative_rms, 0.02);
}

// The highlight of model T with a < b is narrow along the scratch direction's axis a and wide
// along b: the renderer's roughnesses order the same way, and the errors stated are those of
// the material returned.
TEST(MicrofacetFit, RoughnessesFollowTheLobesShape) {
  const ModelParams model = brushed(0);
  const MicrofacetFit f = fit_microfacet(model, Masking::kHeightCorrelated);
  EXPECT_TRUE(f.converged);
  EXPECT_LT(f.material.alpha_u, f.material.alpha_v);
  EXPECT_GT(f.material.kd[0], 0.0);
  const ApproximationErrors e = approximation_errors(model, f.material);
  EXPECT_DOUBLE_EQ(e.all.relative_rms, f.errors.all.relative_rms);
  double share = 0.0;
  std::size_t pairs = 0;
  for (const ApproximationRegion& r : e.region) share += r.share, pairs += r.pairs;
  EXPECT_NEAR(share, 1.0, 1e-12);
  EXPECT_EQ(pairs, e.all.pairs);
  // Swapping a and b turns the highlight by 90 degrees: the roughnesses swap.
  ModelParams swapped = model;
  swapped.s1 = model.s2, swapped.s2 = model.s1;
  const MicrofacetFit g = fit_microfacet(swapped, Masking::kHeightCorrelated);
  EXPECT_NEAR(g.material.alpha_u, f.material.alpha_v, 0.02 * f.material.alpha_v);
  EXPECT_NEAR(g.material.alpha_v, f.material.alpha_u, 0.02 * f.material.alpha_u);
}

// The fit minimises the stated error: no roughness near the solution does better.
TEST(MicrofacetFit, NoNearbyRoughnessDoesBetter) {
  const ModelParams model = brushed(0);
  const MicrofacetFit f = fit_microfacet(model, Masking::kSeparable);
  for (double su : {0.9, 1.1}) {
    for (double sv : {0.9, 1.1}) {
      MicrofacetMaterial m = f.material;
      m.alpha_u *= su, m.alpha_v *= sv;
      EXPECT_GT(approximation_errors(model, m).all.relative_rms, f.errors.all.relative_rms);
    }
  }
}

// The errors by region are parts of the whole: the squared relative RMS of all pairs is the
// regions' squared relative RMS weighted by their shares of the model's integral.
TEST(MicrofacetFit, RegionErrorsComposeTheWhole) {
  const MicrofacetFit f = fit_microfacet(brushed(0), Masking::kSeparable);
  double sum = 0.0;
  for (int r = 0; r < kNumRegions; ++r) {
    const ApproximationRegion& e = f.errors.region[r];
    std::printf("%-18s pairs %6zu share %.4f rms %.4f bias %+.4f\n",
                std::string(region_name(static_cast<Region>(r))).c_str(), e.pairs, e.share,
                e.relative_rms, e.relative_bias);
    sum += e.share * e.relative_rms * e.relative_rms;
  }
  std::printf("alpha_u %.4f alpha_v %.4f ks %.4f kd %.4f, %d iterations, %.2f s\n",
              f.material.alpha_u, f.material.alpha_v, f.material.ks[0], f.material.kd[0],
              f.iterations, f.seconds);
  EXPECT_GT(f.errors.region[static_cast<int>(Region::kGrazingSameSide)].pairs, 0u);
  EXPECT_NEAR(sum, f.errors.all.relative_rms * f.errors.all.relative_rms, 1e-12);
}

TEST(MicrofacetFit, ModelWithoutLobeIsRefused) {
  ModelParams p = brushed(0);
  p.ks = {0, 0, 0};
  EXPECT_THROW(fit_microfacet(p, Masking::kSeparable), Error);
}

}  // namespace
}  // namespace anisofit
