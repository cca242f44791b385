// The three claims of Takagi et al.'s paper that docs/models.md ("Claims of the paper") asks the
// implementation to reproduce: (1) the brushed cylinder, whose top and side highlights line up
// under model T but generally not under model O; (2) light and eye at grazing angles on the
// same side, where model O is dark and model T is not; (3) the cone of mirror directions of a
// brushed surface, along which model T's highlight spreads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "brdf/chord.h"
#include "brdf/frame.h"
#include "brdf/ohira.h"
#include "brdf/takagi.h"
#include "tests/brdf_test_util.h"

namespace anisofit {
namespace {

using test::Rng;

constexpr double kEps = 2.220446049250313e-16;

// ---------------------------------------------------------------------------------------------
// Finding the maxima of a function of the angle theta on the circle.

struct Peak {
  double theta;  // radians, in [0, 2 pi)
  double value;
};

// Golden-section search for the maximum of f on [lo, hi], which must bracket a single one.
// It stops when the bracket is 1e-13 rad wide; in practice the location is only known to
// ~sqrt(eps f / |f''|), where f stops changing in floating point.
template <class F>
Peak golden_section_max(const F& f, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  while (hi - lo > 1e-13) {
    if (f1 < f2) {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + g * (hi - lo), f2 = f(x2);
    } else {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - g * (hi - lo), f1 = f(x1);
    }
  }
  const double t = 0.5 * (lo + hi);
  return {std::fmod(t + 4.0 * kPi, 2.0 * kPi), f(t)};
}

// The strict local maxima of f on the circle with positive value: a scan of kScan samples
// finds them, golden-section search refines each. Plateaus (f = 0 where the lobe is dark)
// are not maxima. The largest scanned sample is one of them, so the first (largest) peak
// returned is at least the maximum of the scan.
constexpr int kScan = 3600;
template <class F>
std::vector<Peak> local_maxima(const F& f) {
  const double step = 2.0 * kPi / kScan;
  std::vector<double> s(kScan);
  for (int k = 0; k < kScan; ++k) s[k] = f(k * step);
  std::vector<Peak> peaks;
  for (int k = 0; k < kScan; ++k) {
    const double prev = s[(k + kScan - 1) % kScan], next = s[(k + 1) % kScan];
    if (s[k] > 0.0 && s[k] > prev && s[k] >= next) {
      peaks.push_back(golden_section_max(f, (k - 1) * step, (k + 1) * step));
    }
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const Peak& p1, const Peak& p2) { return p1.value > p2.value; });
  return peaks;
}

// Distance between two angles on the circle, radians in [0, pi].
double angular_distance(double t1, double t2) {
  const double d = std::fmod(std::abs(t1 - t2), 2.0 * kPi);
  return std::min(d, 2.0 * kPi - d);
}

// How precisely the maximum of f at theta can be located: where f(theta + d) differs from
// f(theta) by less than a few ulps, d ~ sqrt(eps f / |f''|). The test allows 100 times that.
template <class F>
double peak_location_tolerance(const F& f, double theta) {
  const double h = 1e-4;
  const double f0 = f(theta);
  const double curvature = std::abs(f(theta + h) - 2.0 * f0 + f(theta - h)) / (h * h);
  return 100.0 * std::sqrt(kEps * f0 / std::max(curvature, 1e-300)) + 1e-9;
}

// ---------------------------------------------------------------------------------------------
// Claim 1: the brushed cylinder (docs/models.md, section 4.2 of the paper).
//
// Cylinder axis y (up), origin at the centre of the top face; the point of the top face at
// angle theta from the x axis lies along (cos theta, 0, sin theta). The frames (u along the
// brushing, v, w = normal) are exactly those of docs/models.md; both are right-handed with
// v = w x u, so a global direction d has local components (d.u, d.v, d.w) in the frame of
// frame.h (x = scratch direction, z = normal).

struct Frame {
  Vec3<double> u, v, w;
  Vec3<double> local(const Vec3<double>& d) const { return {d.dot(u), d.dot(v), d.dot(w)}; }
};

Frame top_face(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {{-s, 0.0, c}, {c, 0.0, s}, {0.0, 1.0, 0.0}};
}

Frame side_face(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {{-s, 0.0, c}, {0.0, -1.0, 0.0}, {c, 0.0, s}};
}

// lobe_T on a face: the chord of the facet ellipsoid along H, straight from docs/models.md.
double takagi_on(const Frame& f, const Vec3<double>& h, double a, double b, double c) {
  return chord(h.dot(f.u), h.dot(f.v), h.dot(f.w), a, b, c);
}

// lobe_O on a face, with O's frame at the point (x = u, y = v, z = w, psi = 0).
double ohira_on(const Frame& f, const Vec3<double>& l, const Vec3<double>& v, double p, double q,
                double r) {
  return ohira_lobe(f.local(l), f.local(v), p, q, r, 1.0, 0.0);
}

// A random half vector with hx, hy, hz > 0 (uniform on that octant of the sphere, each
// component at least 0.02 so that alpha is well defined).
Vec3<double> random_octant_half_vector(Rng& rng) {
  while (true) {
    const Vec3<double> h = test::random_unit(rng).cwiseAbs();
    if (h.minCoeff() > 0.02) return h;
  }
}

// Property (claim 1, model T): for >= 100 random half vectors (hx, hy, hz > 0) and random
// 0 < a < b <= c, lobe_T(theta) on the top face has exactly two maxima, at alpha and
// alpha + pi with tan alpha = hz / hx, of value 2 (hy/c) / ((hx^2 + hz^2)/b^2 + hy^2/c^2),
// and the same with a second, different a; on the side it has exactly one maximum, at alpha.
// No scanned theta exceeds the value at alpha. The lobe is also computed through takagi.h
// with the local-frame transform, which must agree with the chord of docs/models.md's frames.
// (a < b strictly: with a = b the top-face lobe is constant and has no centre at all.)
TEST(PaperClaims, BrushedCylinderHighlightsLineUpUnderModelT) {
  Rng rng(9001);
  constexpr int kDrawsHere = 120;
  double worst_location = 0.0, worst_value = 0.0;
  for (int i = 0; i < kDrawsHere; ++i) {
    const Vec3<double> h = random_octant_half_vector(rng);
    const double c = rng.log_uniform(0.5, 50.0);
    const double b = c * rng.log_uniform(0.02, 1.0);
    const double a = b * rng.log_uniform(0.02, 0.9), a2 = b * rng.log_uniform(0.02, 0.9);
    const double alpha = std::atan2(h.z(), h.x());
    const double peak =
        2.0 * (h.y() / c) / ((h.x() * h.x() + h.z() * h.z()) / (b * b) + h.y() * h.y() / (c * c));
    SCOPED_TRACE(::testing::Message() << "draw " << i << " H = " << h.transpose() << " a = " << a
                                      << " b = " << b << " c = " << c);
    for (const double aa : {a, a2}) {
      const auto top = [&](double t) { return takagi_on(top_face(t), h, aa, b, c); };
      const std::vector<Peak> peaks = local_maxima(top);
      ASSERT_EQ(peaks.size(), 2u);
      const double tol = peak_location_tolerance(top, alpha);
      const double d0 = std::min(angular_distance(peaks[0].theta, alpha),
                                 angular_distance(peaks[0].theta, alpha + kPi));
      const double d1 = std::min(angular_distance(peaks[1].theta, alpha),
                                 angular_distance(peaks[1].theta, alpha + kPi));
      EXPECT_LE(d0, tol);
      EXPECT_LE(d1, tol);
      EXPECT_GT(angular_distance(peaks[0].theta, peaks[1].theta), kPi - 2.0 * tol);
      worst_location = std::max({worst_location, d0, d1});
      for (const Peak& pk : peaks) EXPECT_NEAR(pk.value, peak, 1e-12 * peak);
      EXPECT_NEAR(top(alpha), peak, 1e-13 * peak);
      EXPECT_NEAR(top(alpha + kPi), peak, 1e-13 * peak);
      worst_value = std::max(worst_value, std::abs(top(alpha) - peak) / peak);
      EXPECT_LE(peaks[0].value, peak * (1.0 + 1e-14));  // nothing brighter anywhere
    }
    const auto side = [&](double t) { return takagi_on(side_face(t), h, a, b, c); };
    const std::vector<Peak> side_peaks = local_maxima(side);
    ASSERT_EQ(side_peaks.size(), 1u);
    const double d = angular_distance(side_peaks[0].theta, alpha);
    EXPECT_LE(d, peak_location_tolerance(side, alpha));
    worst_location = std::max(worst_location, d);
    EXPECT_LE(side_peaks[0].value, side(alpha) * (1.0 + 1e-14));
    // The same lobe through takagi.h in each point's local frame.
    for (int k = 0; k < 36; ++k) {
      const double t = 2.0 * kPi * k / 36;
      for (const Frame& f : {top_face(t), side_face(t)}) {
        const double direct = takagi_on(f, h, a, b, c);
        EXPECT_NEAR(takagi_lobe(f.local(h), a, b, c, 1.0, 0.0), direct, 1e-13 * (direct + 1.0));
      }
    }
  }
  std::printf(
      "[ summary  ] cylinder, model T: %d draws, highlight centres within %.2e rad of "
      "alpha (alpha + pi), top peak matches the closed form to %.2e\n",
      kDrawsHere, worst_location, worst_value);
}

// Light and eye for a half vector h: L at angle gamma from h, V its mirror about h, so that
// (L + V) / |L + V| = h. Both must be above the top face (y > 0) and above the side face at
// theta = alpha, where model T's side highlight is, so that T's two highlights are lit and
// seen; light and eye are redrawn until they are.
void place_light_and_eye(Rng& rng, const Vec3<double>& h, Vec3<double>* l, Vec3<double>* v) {
  const Vec3<double> n_side_alpha = Vec3<double>(h.x(), 0.0, h.z()).normalized();
  while (true) {
    const double gamma = rng.uniform(2.0, 80.0) * kDegToRad;
    *l = test::rotate(h, test::random_perpendicular(rng, h), gamma);
    *v = 2.0 * l->dot(h) * h - *l;
    if (l->y() > 0.0 && v->y() > 0.0 && l->dot(n_side_alpha) > 0.0 && v->dot(n_side_alpha) > 0.0) {
      return;
    }
  }
}

// Property (claim 1, model O; measured): under model O the mirror direction is constant on the
// top face but turns with theta on the side, so the highlight centres of the two faces
// generally do not line up, or one of them is missing. For each draw (random H as above, L and
// V placed around it, random p != q < r) the lobes of both faces are scanned over the points
// that are lit and seen (L.N > 0 and V.N > 0; elsewhere the point is dark), and the test
// prints how often, and by how many degrees, the side centre misses the nearer top centre
// (the top-face lobe of model O has period pi, so it has two centres, theta and theta + pi;
// the nearer one is taken, which favours model O), and how often a face has no highlight.
// For comparison the same is measured for model T in the same light, where it must be 0.
//
// A face's highlight is missing when its lobe has no positive maximum over the points lit and
// seen; on the top face that happens exactly when V is 90 degrees or more from the (constant)
// mirror direction, where lobe_O is 0.
//
// Measured (this seed, 200 draws): offset above 1 degree or a highlight missing in 200 of 200
// draws; the top highlight is missing in about half the draws, the side one in a fifth; where
// both exist the offset has a median of about 35 degrees. Over four other seeds of 1000 draws
// each: 99.5% to 100% disagree; where both exist, the smallest offset seen was 0.5 degree and
// the 10% quantile 10 to 12 degrees. The test requires disagreement in at least 90% of all
// draws and, separately, in at least 80% of the draws where both highlights exist, margins
// wide enough for any seed while still stating the claim: under model O the highlights of a
// brushed cylinder's top and side almost never line up. Under model T in the same light they
// line up in every draw (to 1e-3 degree).
TEST(PaperClaims, BrushedCylinderHighlightsDisagreeUnderModelO) {
  Rng rng(9002);
  constexpr int kDrawsHere = 200;
  int top_missing = 0, side_missing = 0, misaligned = 0, both_misaligned = 0, t_misaligned = 0;
  std::vector<double> offsets_deg;
  for (int i = 0; i < kDrawsHere; ++i) {
    const Vec3<double> h = random_octant_half_vector(rng);
    Vec3<double> l, v;
    place_light_and_eye(rng, h, &l, &v);
    const test::Shape s = test::random_shape(rng);
    const auto lit_and_seen = [&](const Frame& f) { return l.dot(f.w) > 0.0 && v.dot(f.w) > 0.0; };
    const auto o_top = [&](double t) {
      const Frame f = top_face(t);
      return lit_and_seen(f) ? ohira_on(f, l, v, s.s1, s.s2, s.s3) : 0.0;
    };
    const auto o_side = [&](double t) {
      const Frame f = side_face(t);
      return lit_and_seen(f) ? ohira_on(f, l, v, s.s1, s.s2, s.s3) : 0.0;
    };
    const std::vector<Peak> top = local_maxima(o_top), side = local_maxima(o_side);
    const bool no_top = top.empty(), no_side = side.empty();
    top_missing += no_top;
    side_missing += no_side;
    double offset = kPi;
    if (!no_top && !no_side) {
      offset = std::min(angular_distance(side[0].theta, top[0].theta),
                        angular_distance(side[0].theta, top[0].theta + kPi));
      offsets_deg.push_back(offset * kRadToDeg);
    }
    if (no_top || no_side || offset > 1.0 * kDegToRad) ++misaligned;
    if (!no_top && !no_side && offset > 1.0 * kDegToRad) ++both_misaligned;

    // Model T in the same light, semi-axes in the paper's order a < b.
    const double a = std::min(s.s1, s.s2), b = std::max(s.s1, s.s2);
    if (a < 0.9 * b) {
      const auto t_top = [&](double t) {
        const Frame f = top_face(t);
        return lit_and_seen(f) ? takagi_on(f, h, a, b, s.s3) : 0.0;
      };
      const auto t_side = [&](double t) {
        const Frame f = side_face(t);
        return lit_and_seen(f) ? takagi_on(f, h, a, b, s.s3) : 0.0;
      };
      const std::vector<Peak> tt = local_maxima(t_top), ts = local_maxima(t_side);
      const bool t_ok =
          !tt.empty() && !ts.empty() &&
          std::min(angular_distance(ts[0].theta, tt[0].theta),
                   angular_distance(ts[0].theta, tt[0].theta + kPi)) < 1e-3 * kDegToRad;
      if (!t_ok) ++t_misaligned;
    }
  }
  std::sort(offsets_deg.begin(), offsets_deg.end());
  const auto quantile = [&](double q) {
    return offsets_deg.empty() ? 0.0
                               : offsets_deg[static_cast<size_t>(q * (offsets_deg.size() - 1))];
  };
  std::printf(
      "[ summary  ] cylinder, model O: %d draws; top highlight missing %d, side missing %d; "
      "both present %zu, centres offset (deg) min %.2f, 10%% %.2f, median %.2f, 90%% %.2f, max "
      "%.2f; offset > 1 deg or missing: %d (%.0f%%); offset > 1 deg where both exist: %d\n",
      kDrawsHere, top_missing, side_missing, offsets_deg.size(), quantile(0.0), quantile(0.1),
      quantile(0.5), quantile(0.9), offsets_deg.empty() ? 0.0 : offsets_deg.back(), misaligned,
      100.0 * misaligned / kDrawsHere, both_misaligned);
  std::printf(
      "[ summary  ] cylinder, model T in the same light: misaligned or missing in %d "
      "draws\n",
      t_misaligned);
  EXPECT_EQ(t_misaligned, 0);
  EXPECT_GE(misaligned, kDrawsHere * 9 / 10);
  EXPECT_GE(both_misaligned, static_cast<int>(offsets_deg.size()) * 8 / 10);
  EXPECT_GE(offsets_deg.size(), 20u);  // enough draws with both highlights to say so
}

// ---------------------------------------------------------------------------------------------
// Claim 2: light and eye at grazing angles on the same side (section 4.3).

// Property: for theta_i = theta_o = 80 deg, phi_i = phi_o (any phi, shape and psi) model O's
// lobe is exactly 0, because the eye is 160 degrees from the mirror direction, and model T's
// is positive. The same over a sweep of theta_i, theta_o in [70, 89.9] deg and
// |phi_o - phi_i| <= 60 deg, where V.W = cos ti cos to - sin ti sin to cos(dphi) <=
// cos^2 70 - sin^2 70 / 2 < 0. Control: just outside the sweep (theta_i = theta_o = 70,
// |dphi| = 90) the eye is within 90 degrees of the mirror direction and lobe_O > 0, so the
// zero is the geometry of the claim and not a lobe that is always dark at grazing angles.
TEST(PaperClaims, GrazingSameSideModelOIsDarkModelTIsNot) {
  Rng rng(9003);
  for (int i = 0; i < 500; ++i) {
    const test::Shape s = test::random_shape(rng);
    const double psi = rng.uniform(-kPi, kPi), cp = std::cos(psi), sp = std::sin(psi);
    const Vec3<double> l = direction_from_degrees(80.0, rng.uniform(-180.0, 180.0)), v = l;
    EXPECT_GT(angle_between_degrees(v, mirror_direction(l)), 90.0);
    EXPECT_EQ(ohira_lobe(l, v, s.s1, s.s2, s.s3, cp, sp), 0.0);
    EXPECT_GT(takagi_lobe(half_vector(l, v), s.s1, s.s2, s.s3, cp, sp), 0.0);
  }
  int swept = 0;
  for (double ti = 70.0; ti <= 89.9; ti += 1.99) {
    for (double to = 70.0; to <= 89.9; to += 1.99) {
      for (double dphi = -60.0; dphi <= 60.0; dphi += 5.0) {
        const test::Shape s = test::random_shape(rng);
        const double psi = rng.uniform(-kPi, kPi), cp = std::cos(psi), sp = std::sin(psi);
        const double phi = rng.uniform(-180.0, 180.0);
        const Vec3<double> l = direction_from_degrees(ti, phi);
        const Vec3<double> v = direction_from_degrees(to, phi + dphi);
        EXPECT_EQ(ohira_lobe(l, v, s.s1, s.s2, s.s3, cp, sp), 0.0)
            << ti << " " << to << " " << dphi;
        EXPECT_GT(takagi_lobe(half_vector(l, v), s.s1, s.s2, s.s3, cp, sp), 0.0);
        ++swept;
      }
    }
  }
  EXPECT_EQ(swept, 11 * 11 * 25);
  for (const double dphi : {-90.0, 90.0}) {
    const Vec3<double> l = direction_from_degrees(70.0, 10.0);
    const Vec3<double> v = direction_from_degrees(70.0, 10.0 + dphi);
    EXPECT_GT(ohira_lobe(l, v, 0.5, 0.8, 1.0, 1.0, 0.0), 0.0);
  }
}

// Property: under model T (scratches along x, psi = 0) the grazing same-side highlight is
// brighter with the light across the scratches (phi = 90) than along them (phi = 0), for every
// a < b. With L = V = dir(theta, phi) the half vector is L itself, so the ratio is exactly
//   (sin^2 t / a^2 + cos^2 t / c^2) / (sin^2 t / b^2 + cos^2 t / c^2),
// close to (b/a)^2 at grazing angles: "much brighter". Checked against that formula for the
// paper's example materials (figure 17) and for random a < b, and printed at 80 degrees.
TEST(PaperClaims, GrazingHighlightIsBrighterAcrossTheScratches) {
  struct Material {
    double a, b, c;
  };
  std::vector<Material> paper;
  for (double a = 0.1; a < 0.95; a += 0.2) paper.push_back({a, 5.0, 40.0});
  for (double b = 2.0; b <= 10.0; b += 2.0) paper.push_back({1.0, b, 40.0});
  for (double c = 40.0; c <= 120.0; c += 40.0) paper.push_back({1.0, 5.0, c});
  Rng rng(9004);
  for (int i = 0; i < 1000; ++i) {
    const double c = rng.log_uniform(0.5, 50.0), b = c * rng.log_uniform(0.02, 1.0);
    paper.push_back({b * rng.log_uniform(0.02, 0.99), b, c});
  }
  std::printf("[ summary  ] grazing same side, theta = 80 deg, lobe_T across / along:");
  for (size_t m = 0; m < paper.size(); ++m) {
    const Material& mat = paper[m];
    for (const double theta : {70.0, 75.0, 80.0, 85.0, 89.0}) {
      const Vec3<double> across = direction_from_degrees(theta, 90.0);
      const Vec3<double> along = direction_from_degrees(theta, 0.0);
      const double i_across =
          takagi_lobe(half_vector(across, across), mat.a, mat.b, mat.c, 1.0, 0.0);
      const double i_along = takagi_lobe(half_vector(along, along), mat.a, mat.b, mat.c, 1.0, 0.0);
      const double s2 = std::pow(std::sin(theta * kDegToRad), 2);
      const double c2 = std::pow(std::cos(theta * kDegToRad), 2);
      const double ratio = (s2 / (mat.a * mat.a) + c2 / (mat.c * mat.c)) /
                           (s2 / (mat.b * mat.b) + c2 / (mat.c * mat.c));
      EXPECT_GT(i_across, i_along) << mat.a << " " << mat.b << " " << mat.c << " " << theta;
      EXPECT_NEAR(i_across / i_along, ratio, 1e-12 * ratio);
      if (m < 13 && theta == 80.0) {
        EXPECT_GT(ratio, 0.95 * std::pow(mat.b / mat.a, 2));
        std::printf(" (a %.1f b %.0f c %.0f) %.1f;", mat.a, mat.b, mat.c, i_across / i_along);
      }
    }
  }
  std::printf("\n");
}

// ---------------------------------------------------------------------------------------------
// Claim 3: the cone of mirror directions of a brushed surface (section 4.1).
//
// Perfectly aligned scratches along x have facet normals N' = (0, sin beta, cos beta)
// perpendicular to x. The mirror direction of L about N' is R = 2 (N'.L) N' - L, whose x
// component is 2 (N'.L) N'_x - L_x = -L_x: every R lies on the cone {R : R_x = -L_x} around the
// scratch direction (the paper's X^2 + Y^2 = const in its own axes). R is also the mirror
// direction W = (-lx, -ly, lz) turned about x by -2 beta.

// Property: R_x = -L_x and |R| = 1 for every L and beta; R = Rot_x(-2 beta) W; and where the
// facet faces the light (N'.L > 0), the half vector of L and R is N' itself, so lobe_T at
// V = R is the facet density of N', chord(0, sin beta, cos beta): the eye on the cone sees the
// facets perpendicular to the scratches, with no penalty from the narrow semi-axis a.
TEST(PaperClaims, MirrorDirectionsOfScratchFacetsLieOnACone) {
  Rng rng(9005);
  const Vec3<double> x_axis(1.0, 0.0, 0.0);
  for (int i = 0; i < 5000; ++i) {
    const Vec3<double> l = test::random_direction(rng, 0.0, 89.9);
    const double beta = rng.uniform(-0.5 * kPi, 0.5 * kPi);
    const Vec3<double> n_facet(0.0, std::sin(beta), std::cos(beta));
    const Vec3<double> r = 2.0 * n_facet.dot(l) * n_facet - l;
    EXPECT_NEAR(r.x(), -l.x(), 1e-15);
    EXPECT_NEAR(r.norm(), 1.0, 1e-15);
    EXPECT_LT((r - test::rotate(mirror_direction(l), x_axis, -2.0 * beta)).norm(), 1e-14);
    if (n_facet.dot(l) > 1e-3) {
      const test::Shape s = test::random_shape(rng);
      const Vec3<double> h = half_vector(l, r);
      EXPECT_LT((h - n_facet).norm(), 1e-12);
      const double density = chord(0.0, std::sin(beta), std::cos(beta), s.s1, s.s2, s.s3);
      EXPECT_NEAR(takagi_lobe(h, s.s1, s.s2, s.s3, 1.0, 0.0), density, 1e-10 * density);
    }
  }
}

// Property: model T's highlight lies along the cone, not only around the mirror direction W.
// For V on the cone at angular distance delta from W (V = Rot_x(gamma) W with
// cos delta = W_x^2 + (1 - W_x^2) cos gamma) lobe_T is larger than for V at the same distance
// delta from W off the cone, in the direction perpendicular to the cone (towards or away from
// the scratch axis), for delta from 2 to 30 degrees and L with theta_i in [20, 70] deg (eyes
// below the horizon are left out).
//
// The condition on the shape. Near W, moving the eye by delta along a cone of half-angle rho
// turns it about the axis by gamma ~ delta / sin(rho), so the facet that reflects L into V is
// tilted by gamma / 2 ~ delta / (2 sin rho) across the scratches (cost ~ that squared / b^2 in
// the chord's D), while moving it off the cone tilts the facet by ~delta / 2 along them (cost
// ~ (delta/2)^2 / a^2). The cone wins when a < b sin(rho): for a tight cone (light nearly along
// the scratches) the facets must be correspondingly narrower. The test draws a <= b sin(rho) / 2.
// (Measured: with only a <= b / 2 the comparison fails in a few draws with sin rho ~ 0.4 and
// delta >= 20 deg, as this estimate predicts.)
//
// The test also prints, for information, the median ratio on-cone / along the great circle
// tangent to the cone at W, for T and for O with the same semi-axes: T's highlight follows the
// cone as it curves away from that circle; O's, centred on W, does not.
TEST(PaperClaims, ModelTHighlightSpreadsAlongTheCone) {
  Rng rng(9006);
  const Vec3<double> x_axis(1.0, 0.0, 0.0);
  const std::vector<double> deltas_deg = {2.0, 5.0, 10.0, 20.0, 30.0};
  std::vector<std::vector<double>> t_tangent(deltas_deg.size()), o_tangent(deltas_deg.size());
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3<double> l = test::random_direction(rng, 20.0, 70.0);
    const double c = rng.log_uniform(0.5, 50.0), b = c * rng.log_uniform(0.02, 1.0);
    const Vec3<double> w = mirror_direction(l);
    const double sin_rho = std::sqrt(1.0 - w.x() * w.x());  // sine of the cone's half-angle
    const double a = b * sin_rho * rng.log_uniform(0.02, 0.5);
    const Vec3<double> t_cone = x_axis.cross(w).normalized();  // cone tangent at W
    const Vec3<double> t_off = w.cross(t_cone);                // perpendicular to the cone
    const auto lobe_t = [&](const Vec3<double>& v) {
      return takagi_lobe(half_vector(l, v), a, b, c, 1.0, 0.0);
    };
    const auto lobe_o = [&](const Vec3<double>& v) { return ohira_lobe(l, v, a, b, c, 1.0, 0.0); };
    for (size_t k = 0; k < deltas_deg.size(); ++k) {
      const double delta = deltas_deg[k] * kDegToRad;
      const double wx2 = w.x() * w.x();
      const double cos_gamma = (std::cos(delta) - wx2) / (1.0 - wx2);
      if (cos_gamma < -1.0) continue;  // the cone is narrower than delta
      const double gamma = std::acos(cos_gamma);
      for (const double sign : {-1.0, 1.0}) {
        const Vec3<double> on = test::rotate(w, x_axis, sign * gamma);
        ASSERT_NEAR(on.x(), -l.x(), 1e-14);
        ASSERT_NEAR(angle_between_degrees(on, w), deltas_deg[k], 1e-9);
        for (const double side : {-1.0, 1.0}) {
          const Vec3<double> off = std::cos(delta) * w + side * std::sin(delta) * t_off;
          if (on.z() <= 0.0 || off.z() <= 0.0) continue;
          ++compared;
          EXPECT_GT(lobe_t(on), lobe_t(off)) << "delta " << deltas_deg[k] << " L " << l.transpose()
                                             << " a " << a << " b " << b << " c " << c;
        }
        const Vec3<double> tangent = std::cos(delta) * w + sign * std::sin(delta) * t_cone;
        if (on.z() > 0.0 && tangent.z() > 0.0 && lobe_t(tangent) > 0.0 && lobe_o(tangent) > 0.0) {
          t_tangent[k].push_back(lobe_t(on) / lobe_t(tangent));
          o_tangent[k].push_back(lobe_o(on) / lobe_o(tangent));
        }
      }
    }
  }
  EXPECT_GT(compared, 10000);
  std::printf(
      "[ summary  ] cone: %d on/off-cone comparisons; median lobe(on cone) / lobe(on the "
      "tangent great circle) by delta:",
      compared);
  for (size_t k = 0; k < deltas_deg.size(); ++k) {
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    std::printf(" %.0f deg: T %.3g, O %.3g;", deltas_deg[k], median(t_tangent[k]),
                median(o_tangent[k]));
  }
  std::printf("\n");
}

}  // namespace
}  // namespace anisofit
