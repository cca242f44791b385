#include "study/stability_conditions.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "brdf/family.h"
#include "brdf/params.h"
#include "core/angles.h"
#include "fit/angle_offsets.h"

namespace anisofit::study {
namespace {

ModelParams takagi(double a, double b, double ks, double kd, double psi_deg = 0.0) {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.s1 = a, p.s2 = b, p.s3 = 1.0, p.ks[0] = ks, p.kd[0] = kd, p.psi = psi_deg * kDegToRad;
  return p;
}

Design random_design(std::size_t count) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = count;
  return d;
}

double half_angle_deg(const Dataset& d, std::size_t i) { return std::acos(d.hz[i]) * kRadToDeg; }

// Appends a condition made as the reference "clean" (T with a/c 0.05, b/c 0.25, ks 0.5,
// kd 0.1, 2000 random samples, 1 % relative noise), for the caller to change where it
// differs.
Condition& add(std::vector<Condition>& out, std::string name, std::string what) {
  Condition c;
  c.name = std::move(name), c.what = std::move(what);
  c.truth.model = takagi(0.05, 0.25, 0.5, 0.1);
  c.design = random_design(2000);
  c.noise.relative = 0.01;
  out.push_back(std::move(c));
  return out.back();
}

// The reference, bad starts, and questions the data cannot answer.
void add_starts_and_identifiability(std::vector<Condition>& out) {
  add(out, "clean",
      "the reference: T with a/c 0.05, b/c 0.25, ks 0.5, kd 0.1, 2000 random samples, "
      "1 % noise");
  add(out, "far start",
      "as clean, methods with a start begin far off: a and b x10 (at most 0.95), "
      "ks / 100, kd + 0.5 (psi + 40 deg when free)")
      .start = Start::kFarOff;
  add(out, "bound start",
      "as clean, methods with a start begin at the bounds: a = b = c, ks and kd "
      "at their lower bound")
      .start = Start::kAtBound;
  {
    Condition& c = add(out, "near-isotropic",
                       "a/c 0.1, b/c 0.105, psi 20 deg, psi free for every "
                       "method: psi is barely identifiable");
    c.truth.model = takagi(0.1, 0.105, 0.5, 0.1, 20.0);
    c.force_free_psi = true;
  }
  add(out, "a,b,c,ks free",
      "as clean, asking for all four of a, b, c and ks free (the gauge: "
      "rank-deficient by construction)")
      .free_everything = true;
}

// Designs that leave out part of the lobe or of the hemisphere.
void add_partial_designs(std::vector<Condition>& out) {
  {
    Condition& c = add(out, "grazing only",
                       "only samples with light and view at theta >= 70 deg "
                       "(600 grazing same-side samples and random ones)");
    c.design = random_design(3000);
    c.design.grazing = 600;
    c.keep = [](const Dataset& d, std::size_t i) {
      return d.theta_i[i] >= 70.0 && d.theta_o[i] >= 70.0;
    };
  }
  add(out, "no peak",
      "as clean without the samples whose half vector is within 10 deg of the normal")
      .keep = [](const Dataset& d, std::size_t i) { return half_angle_deg(d, i) >= 10.0; };
  add(out, "half hemisphere", "as clean without the views on one side (view y < 0)").keep =
      [](const Dataset& d, std::size_t i) { return d.vy[i] >= 0.0; };
  {
    Condition& c = add(out, "in-plane",
                       "a/c 0.003, b/c 0.06, ks 0.5, kd 0.1, psi 30 deg free; only "
                       "the incidence planes of lights at azimuths 0, 45, 90 deg, "
                       "0.5 % noise");
    c.truth.model = takagi(0.003, 0.06, 0.5, 0.1, 30.0);
    c.design.kind = DesignKind::kPlanes;
    c.design.theta_step = 5.0;
    c.design.scan_step = 1.0;
    c.design.theta_max = 85.0;
    c.noise.relative = 0.005;
    c.force_free_psi = true;
    c.keep = [](const Dataset& d, std::size_t i) {
      const double dphi = std::fabs(std::remainder(d.phi_o[i] - d.phi_i[i], 360.0));
      return dphi < 1e-6 || std::fabs(dphi - 180.0) < 1e-6 || d.theta_i[i] == 0.0 ||
             d.theta_o[i] == 0.0;
    };
  }
  {
    Condition& c = add(out, "O singular frame",
                       "model O (p/r 0.1, q/r 0.3) fitted by O, lights "
                       "within 12 deg of the scratch azimuth at theta_i >= "
                       "75 deg, where O's frame is singular");
    c.fitted = FamilyMember::kOhira;
    ModelParams o = ModelParams::defaults(Lobe::kOhira);
    o.s1 = 0.1, o.s2 = 0.3, o.s3 = 1.0, o.ks[0] = 0.5, o.kd[0] = 0.1, o.psi = 0.0;
    c.truth.model = o;
    c.design = random_design(30000);
    c.keep = [](const Dataset& d, std::size_t i) {
      return d.theta_i[i] >= 75.0 && std::fabs(d.ly[i]) <= std::sin(12.0 * kDegToRad);
    };
  }
}

// Dirty data (outliers, noise) and few samples.
void add_weak_data(std::vector<Condition>& out) {
  add(out, "outliers 1%", "as clean with 1 % of the samples x10").noise.outlier_fraction = 0.01;
  add(out, "outliers 10%", "as clean with 10 % of the samples x10").noise.outlier_fraction = 0.10;
  add(out, "noise 10%", "as clean with 10 % relative noise").noise.relative = 0.10;
  add(out, "noise 30%", "as clean with 30 % relative noise").noise.relative = 0.30;
  add(out, "N = 10", "as clean with 10 random samples").design.count = 10;
  add(out, "N = 50", "as clean with 50 random samples").design.count = 50;
  add(out, "N = 200", "as clean with 200 random samples").design.count = 200;
  add(out, "saturated 30%",
      "as clean, the values clipped at 30 % of the lobe's peak kd + 2 ks c and quantised to 8 "
      "bits of that ceiling (an exposure that saturated): the samples at the ceiling share "
      "one value whatever their geometry, a plateau the lobe fitted as measured would widen "
      "and lower (--ceiling none); the fit finds the pile-up, warns saturated and fits them as "
      "censored, the model only asked to reach the ceiling there")
      .saturate_at = 0.3;
  add(out, "offset 0.03",
      "as clean with 0.03 added to every intensity (a dark level or stray light not "
      "subtracted, 3 % of the lobe's peak): the fits that hold ka at 0 take it into kd and "
      "the lobe's tails; the score test of the held ka warns ka_held_misfits and says --free ka")
      .truth.model.ka[0] = 0.03;
  add(out, "theta_i +0.5 deg",
      "as clean with every theta_i recorded 0.5 deg above the truth (an encoder's zero error): "
      "the narrow lobe moves against the samples and ks c comes out a few per cent low; the "
      "score test of the angle offsets warns angle_offset and says --free dtheta-i")
      .theta_i_offset_deg = 0.5;
  Condition& bright = add(
      out, "one light 5% bright",
      "model T with a weak lobe (a/c 0.1, b/c 0.4, ks 0.1, kd 0.5, psi 20 deg) under four fixed "
      "lights (theta_i 30 and 50, phi_i 0 and 90; 400 samples, 1 % noise), the light at "
      "theta_i 30, phi_i 0 5 % brighter than the others: fitted with one calibration the "
      "excess is read as reflectance; the fit warns light_scale_differs, naming the light, and "
      "--free light-scale fits one scale per light");
  bright.truth.model.s1 = 0.1, bright.truth.model.s2 = 0.4, bright.truth.model.s3 = 1.0;
  bright.truth.model.ks[0] = 0.1, bright.truth.model.kd[0] = 0.5;
  bright.truth.model.psi = 20.0 * kDegToRad;
  bright.design.kind = DesignKind::kLights;
  bright.design.light_theta = {30.0, 50.0};
  bright.design.plane_phi_i = {0.0, 90.0};
  bright.design.count = 400;
  bright.force_free_psi = true;
  bright.bright_light = 0.05;
  Condition& weak = add(out, "weak lobe, 4 lights",
                        "model T with a weak lobe (a/c 0.1, b/c 0.4, ks 0.01, kd 0.5: ks c is 2 % "
                        "of kd) under four fixed lights (theta_i 30 and 50, phi_i 0 and 90; 400 "
                        "samples, 1 % noise), the lights equally bright: few samples see the "
                        "lobe, whose shape the data barely determine");
  weak.truth.model.ks[0] = 0.01, weak.truth.model.kd[0] = 0.5;
  weak.truth.model.s1 = 0.1, weak.truth.model.s2 = 0.4;
  weak.design.kind = DesignKind::kLights;
  weak.design.light_theta = {30.0, 50.0};
  weak.design.plane_phi_i = {0.0, 90.0};
  weak.design.count = 400;
}

// Lobes at the edges of what the model and the sampling resolve, and data made by other
// models.
void add_hard_truths(std::vector<Condition>& out) {
  add(out, "peak 1e4 x diffuse", "as clean with the peak 2 ks c = 10^4 kd (kd 5e-5)")
      .truth.model.kd[0] = 5e-5;
  {
    Condition& c = add(out, "peak 1e-2 x diffuse",
                       "as clean with the peak 2 ks c = 10^-2 kd (kd 5, "
                       "ks 0.025): a weak lobe");
    c.truth.model.kd[0] = 5.0, c.truth.model.ks[0] = 0.025;
  }
  add(out, "narrow a/c 0.003",
      "a/c 0.003, b/c 0.015, 2000 random samples: narrower than the "
      "sampling")
      .truth.model = takagi(0.003, 0.015, 0.5, 0.1);
  add(out, "broad b/c 0.95", "a/c 0.3, b/c 0.95: a lobe almost as broad as the hemisphere")
      .truth.model = takagi(0.3, 0.95, 0.5, 0.1);
  add(out, "psi 5 deg held",
      "a/c 0.01, b/c 0.2 (b/a 20) with the scratches at psi 5 deg; methods "
      "that hold psi hold it at 0")
      .truth.model = takagi(0.01, 0.2, 0.5, 0.1, 5.0);
  {
    Condition& c = add(out, "Ward data",
                       "Ward's rolled aluminium (rho_d 0.1, rho_s 0.21, alpha_x "
                       "0.04, alpha_y 0.09), fitted by T");
    c.truth.kind = TruthKind::kWard;
    c.truth.ward = WardParams{0.1, 0.21, 0.04, 0.09, 0.0};
  }
  {
    Condition& c = add(out, "GGX data",
                       "anisotropic GGX (kd 0.1, ks 0.5, alpha_x 0.05, alpha_y "
                       "0.2, Smith masking), fitted by T");
    c.truth.kind = TruthKind::kGgx;
    c.truth.ggx = GgxParams{0.1, 0.5, 0.05, 0.2, 0.0};
  }
}

}  // namespace

std::vector<Condition> conditions() {
  std::vector<Condition> out;
  add_starts_and_identifiability(out);
  add_partial_designs(out);
  add_weak_data(out);
  add_hard_truths(out);
  return out;
}

Dataset make_data(const Condition& c, std::uint64_t seed) {
  Dataset all;
  switch (c.truth.kind) {
    case TruthKind::kModel:
      all = synthesize(c.truth.model, c.design, c.noise, seed);
      break;
    case TruthKind::kWard:
      all = synthesize_ward(c.truth.ward, c.design, c.noise, seed);
      break;
    case TruthKind::kGgx:
      all = synthesize_ggx(c.truth.ggx, c.design, c.noise, seed);
      break;
  }
  if (c.saturate_at > 0.0 && c.truth.kind == TruthKind::kModel) {
    const ModelParams& t = c.truth.model;
    const double ceiling = c.saturate_at * (t.kd[0] + 2.0 * t.ks[0] * t.s3), step = ceiling / 255;
    for (int ch = 0; ch < all.channels; ++ch) {
      for (double& v : all.brdf[ch]) v = std::round(std::min(v, ceiling) / step) * step;
    }
  }
  if (c.bright_light > 0.0 && c.design.kind == DesignKind::kLights) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (all.theta_i[i] != c.design.light_theta[0] || all.phi_i[i] != c.design.plane_phi_i[0])
        continue;
      for (int ch = 0; ch < all.channels; ++ch) all.brdf[ch][i] *= 1.0 + c.bright_light;
    }
  }
  if (c.theta_i_offset_deg != 0.0) {
    // The recorded angles are the truth plus the offset: the correction of the offset's negative.
    all = with_angle_offsets(all, {-c.theta_i_offset_deg * kDegToRad, 0.0, 0.0});
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (all.theta_i[i] < 89.9) rows.push_back(i);
    }
    all = all.subset(rows);
  }
  if (!c.keep) return all;
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (c.keep(all, i)) rows.push_back(i);
  }
  return all.subset(rows);
}

std::vector<Method> methods() {
  using K = LossSpec::Kind;
  return {
      {"default", ResidualSpace::kLinear, K::kNone, false, false},
      {"log", ResidualSpace::kLog, K::kNone, false, false},
      {"huber", ResidualSpace::kLinear, K::kHuber, false, false},
      {"cauchy", ResidualSpace::kLinear, K::kCauchy, false, false},
      {"psi free", ResidualSpace::kLinear, K::kNone, true, false},
      {"start", ResidualSpace::kLinear, K::kNone, false, true},
      {"log+huber+psi", ResidualSpace::kLog, K::kHuber, true, false},
      {"compare", ResidualSpace::kLinear, K::kNone, false, false, true},
  };
}

bool applies(const Condition& c, const Method& m) { return !(m.compare && c.free_everything); }

std::map<std::string, std::vector<double>> start_values(const Condition& c, bool free_psi) {
  const TruthInvariants t = truth_invariants(c.truth, c.fitted);
  const bool ohira = c.fitted == FamilyMember::kOhira;
  const Lobe lobe = member_lobe(c.fitted);
  double r1 = t.values.at(shape_ratio_name(lobe, 0)), r2 = t.values.at(shape_ratio_name(lobe, 1));
  double ks = 0.5, kd = 0.1;
  if (c.truth.kind == TruthKind::kModel) ks = c.truth.model.ks[0], kd = c.truth.model.kd[0];
  if (c.truth.kind == TruthKind::kWard) kd = c.truth.ward.rho_d / kPi;
  if (c.truth.kind == TruthKind::kGgx) kd = c.truth.ggx.kd / kPi;
  double psi = t.psi_deg;
  switch (c.start) {
    case Start::kNearTruth:  // a plausible user guess: 30 % off, 3 deg off
      r1 *= 1.3, r2 *= 0.8, ks *= 1.3, kd *= 1.2, psi += 3.0;
      break;
    case Start::kFarOff:
      r1 = std::min(10 * r1, 0.95), r2 = std::min(10 * r2, 0.95), ks /= 100, kd += 0.5;
      psi += 40.0;
      break;
    case Start::kAtBound:
      r1 = 1.0, r2 = 1.0, ks = 0.0, kd = 0.0;
      break;
  }
  if (!ohira && r1 > r2) std::swap(r1, r2);
  std::map<std::string, std::vector<double>> init = {{std::string(shape_param_name(lobe, 0)), {r1}},
                                                     {std::string(shape_param_name(lobe, 1)), {r2}},
                                                     {"ks", {ks}},
                                                     {"kd", {kd}}};
  if (free_psi) init["psi"] = {psi};
  return init;
}

}  // namespace anisofit::study
