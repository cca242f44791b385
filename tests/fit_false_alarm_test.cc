// The warnings that test the data (heavy_tails, residuals_concentrated, saturated,
// psi_held_misfits, ka_held_misfits, lobe_not_significant, light_scale_differs, angle_offset) on
// clean,
// correctly specified fits: they must fire on at most 5 % of them at every size, from 30
// samples up, and on the measurement designs, with noise proportional to the signal (the
// case where bright samples are far noisier than dark ones, which a noise level of the whole
// fit mistakes for outliers and for a misfit where the surface is bright).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/robust.h"
#include "fit/saturation.h"
#include "fit/solver.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

ModelParams truth() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.1, t.s2 = 0.4, t.s3 = 1.0, t.ks[0] = 0.8, t.kd[0] = 0.1;
  return t;
}

bool warns(const FitResult& r, WarningCode code) {
  return std::any_of(r.warnings.begin(), r.warnings.end(),
                     [&](const Warning& w) { return w.code == code; });
}

struct Rates {
  int fits = 0, heavy = 0, concentrated = 0, saturated = 0, psi_held = 0, ka_held = 0, no_lobe = 0,
      lights = 0, angle = 0;
  std::size_t most_tied = 0;  // the most samples tied at the largest value in one fit
};

// The values quantised to `levels` steps of the largest (an 8-bit camera whose exposure did
// not saturate: its top reading is the largest value, ties everywhere, no pile-up).
void quantise(Dataset* d, int levels) {
  double top = 0.0;
  for (double v : d->brdf[0]) top = std::max(top, v);
  for (double& v : d->brdf[0]) v = std::round(v / top * levels) * top / levels;
}

Rates over_seeds(const Design& design, double relative, int seeds, int levels = 0,
                 LossSpec loss = LossSpec{}, bool free_psi = false) {
  Rates out;
  FitOptions o;  // the default fit: model T, psi held, linear residuals, no robust loss
  o.loss = loss;
  o.free_psi = free_psi;
  for (int seed = 1; seed <= seeds; ++seed) {
    Noise n;
    n.relative = relative;
    Dataset d = synthesize(truth(), design, n, static_cast<std::uint64_t>(seed));
    if (levels > 0) quantise(&d, levels);
    std::vector<ChannelSaturation> tied;
    find_saturation(d, Ceiling{}, 1, &tied);
    out.most_tied = std::max(out.most_tied, tied[0].at_top);
    const FitResult r = fit(d, o);
    ++out.fits;
    out.heavy += warns(r, WarningCode::kHeavyTails);
    out.concentrated += warns(r, WarningCode::kResidualsConcentrated);
    out.saturated += warns(r, WarningCode::kSaturated);
    out.psi_held += warns(r, WarningCode::kPsiHeldMisfits);
    out.ka_held += warns(r, WarningCode::kKaHeldMisfits);
    out.no_lobe += warns(r, WarningCode::kLobeNotSignificant);
    out.lights += warns(r, WarningCode::kLightScaleDiffers);
    out.angle += warns(r, WarningCode::kAngleOffset);
  }
  return out;
}

// Every test of the data fires on at most 5 of 100 clean fits.
void expect_rare(const Rates& r, const std::string& cell) {
  EXPECT_LE(r.heavy, 5) << "heavy_tails at " << cell;
  EXPECT_LE(r.concentrated, 5) << "residuals_concentrated at " << cell;
  EXPECT_LE(r.saturated, 5) << "saturated at " << cell;
  EXPECT_LE(r.psi_held, 5) << "psi_held_misfits at " << cell;
  EXPECT_LE(r.ka_held, 5) << "ka_held_misfits at " << cell;
  EXPECT_LE(r.no_lobe, 5) << "lobe_not_significant at " << cell;
  EXPECT_LE(r.lights, 5) << "light_scale_differs at " << cell;
  EXPECT_LE(r.angle, 5) << "angle_offset at " << cell;
  std::printf(
      "%s: of %d fits heavy_tails %d, residuals_concentrated %d, saturated %d, "
      "psi_held_misfits %d, ka_held_misfits %d, lobe_not_significant %d, light_scale_differs %d, "
      "angle_offset %d\n",
      cell.c_str(), r.fits, r.heavy, r.concentrated, r.saturated, r.psi_held, r.ka_held, r.no_lobe,
      r.lights, r.angle);
}

// Property: over 100 seeds a cell, no warning fires on more than 5 % of clean fits of
// the random design at 30 to 2000 samples with 1 % to 5 % relative noise. (With the noise
// level taken in bins of 100 residuals, heavy_tails fired on 6 of 10 fits at 100 samples.)
TEST(FalseAlarms, ResidualWarningsAreRareOnCleanFitsOfAnySize) {
  for (const std::size_t count : {30, 60, 100, 300, 2000, 20000}) {
    for (const double relative : {0.01, 0.05}) {
      Design d;
      d.kind = DesignKind::kRandom;
      d.count = count;
      const Rates r = over_seeds(d, relative, 100);
      const std::string cell =
          std::to_string(count) + " samples, " + std::to_string(relative) + " relative noise";
      expect_rare(r, cell);
      EXPECT_EQ(r.lights, 0) << "light_scale_differs at " << cell;  // one light a sample
    }
  }
}

// Property: the same on the grid, planes and half/difference designs (their own sizes).
TEST(FalseAlarms, ResidualWarningsAreRareOnEveryDesign) {
  for (const DesignKind kind : {DesignKind::kGrid, DesignKind::kPlanes, DesignKind::kHalfDiff}) {
    Design d;
    d.kind = kind;
    d.rings = 8;
    const Rates r = over_seeds(d, 0.03, 100);
    expect_rare(r, std::string(design_kind_name(kind)));
  }
}

// Property: the tests of the held parameters keep their rate under a robust loss (their sums
// are then the robustified residuals'), with the scale found from the data.
TEST(FalseAlarms, HeldParameterTestsAreRareUnderARobustLoss) {
  for (const LossSpec::Kind kind : {LossSpec::Kind::kHuber, LossSpec::Kind::kCauchy}) {
    for (const std::size_t count : {60, 300}) {
      Design d;
      d.kind = DesignKind::kRandom;
      d.count = count;
      LossSpec loss;
      loss.kind = kind, loss.auto_scale = true;
      const Rates r = over_seeds(d, 0.03, 100, 0, loss);
      const std::string cell = std::string(kind == LossSpec::Kind::kHuber ? "huber" : "cauchy") +
                               ":auto, " + std::to_string(count) + " samples";
      EXPECT_LE(r.psi_held, 5) << "psi_held_misfits at " << cell;
      EXPECT_LE(r.ka_held, 5) << "ka_held_misfits at " << cell;
      EXPECT_LE(r.angle, 5) << "angle_offset at " << cell;
      std::printf("%s: of %d fits psi_held_misfits %d, ka_held_misfits %d\n", cell.c_str(), r.fits,
                  r.psi_held, r.ka_held);
    }
  }
}

// Property: light_scale_differs fires on at most 5 % of clean fits of a few fixed lights
// whose lamps are equally bright: 4 lights at 60 (too few a light: no test), 200 and 2000
// samples, 8 lights at 400, psi held and free, relative noise 1 % and 5 %.
TEST(FalseAlarms, EqualLightsAreNotTakenForMiscalibrated) {
  struct Cell {
    std::vector<double> theta;
    std::vector<double> phi;
    std::size_t count;
  };
  for (const Cell& cell : {Cell{{30, 50}, {0, 90}, 60}, Cell{{30, 50}, {0, 90}, 200},
                           Cell{{30, 50}, {0, 90}, 2000}, Cell{{20, 40, 60, 70}, {45, 135}, 400}}) {
    for (const bool free_psi : {false, true}) {
      for (const double relative : {0.01, 0.05}) {
        Design d;
        d.kind = DesignKind::kLights;
        d.light_theta = cell.theta;
        d.plane_phi_i = cell.phi;
        d.count = cell.count;
        const Rates r = over_seeds(d, relative, 100, 0, LossSpec{}, free_psi);
        expect_rare(r, std::to_string(cell.count) + " samples under " +
                           std::to_string(cell.theta.size() * cell.phi.size()) + " lights, psi " +
                           (free_psi ? "free" : "held") + ", " + std::to_string(relative) +
                           " noise");
      }
    }
  }
}

// Property: the pile-up test takes quantised values that did not saturate for what they are:
// values quantised to 8 and to 4 bits of the largest (the top reading the largest value, ties
// at every level, up to 10 at the top at 4 bits) of 300 and 2000 random samples and of
// the grid, planes and half/difference designs give `saturated` on at most 5 of 100 fits (its
// rate by construction is at most 1e-3 a fit: fit/saturation.h).
TEST(FalseAlarms, QuantisedValuesAreNotTakenForSaturation) {
  for (const int levels : {255, 15}) {
    for (const DesignKind kind :
         {DesignKind::kRandom, DesignKind::kGrid, DesignKind::kPlanes, DesignKind::kHalfDiff}) {
      for (const std::size_t count : {300, 2000}) {
        if (kind != DesignKind::kRandom && count != 300) continue;  // their own sizes
        Design d;
        d.kind = kind;
        d.count = count;
        d.rings = 8;
        const Rates r = over_seeds(d, 0.03, 100, levels);
        std::printf(
            "%d levels, %s, %zu samples: saturated on %d of %d fits (at most %zu tied "
            "at the top)\n",
            levels, std::string(design_kind_name(kind)).c_str(), count, r.saturated, r.fits,
            r.most_tied);
        EXPECT_LE(r.saturated, 5) << "saturated on " << levels << " levels, "
                                  << design_kind_name(kind) << ", " << count << " samples";
      }
    }
  }
}

// The curve follows the noise the residuals have: a floor alone, relative noise alone, and
// both, recovered from 2000 residuals to 10 % (a consistent estimate of its two terms).
TEST(NoiseCurve, RecoversAFloorAndARelativeTerm) {
  std::uint64_t state = 12345;
  auto normal = [&] {  // Box-Muller on a 64-bit LCG: deterministic everywhere
    auto uniform = [&] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return ((state >> 11) + 0.5) / 9007199254740992.0;
    };
    const double u = uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
  };
  for (const auto& [floor, relative] : {std::pair{0.01, 0.0}, {0.0, 0.05}, {0.01, 0.05}}) {
    std::vector<double> r, level;
    for (int i = 0; i < 2000; ++i) {
      const double I = 0.02 + 2.0 * i / 2000.0;
      level.push_back(I);
      r.push_back(std::sqrt(floor * floor + relative * relative * I * I) * normal());
    }
    const NoiseCurve c = robust_noise_curve(r, level);
    for (const double I : {0.05, 0.5, 2.0}) {
      const double want = std::sqrt(floor * floor + relative * relative * I * I);
      EXPECT_NEAR(c.at(I), want, 0.10 * want) << floor << " " << relative << " at " << I;
    }
  }
}

}  // namespace
}  // namespace anisofit
