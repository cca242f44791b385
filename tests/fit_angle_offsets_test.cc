// Angle zero errors (fit/angle_offsets.h): the offsets' geometry, their columns against the
// cost's own derivative, the angle_offset warning on the stability map's clean reference with
// theta_i read 0.5 deg high, and --free dtheta-i recovering the offset and ks*c.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "core/angles.h"
#include "core/error.h"
#include "fit/angle_offsets.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "fit_test_util.h"

namespace anisofit {
namespace {

std::array<double, kAngleOffsetCount> radians(double dti, double dto, double dphi) {
  return {dti * kDegToRad, dto * kDegToRad, dphi * kDegToRad};
}

// The samples of `truth` as an instrument whose encoders read (dti, dto, dphi) deg above the
// truth records them: the recorded angles are the true ones plus the offsets, and the samples
// whose recorded polar angles would reach 90 deg are not in its file.
Dataset recorded_with_offsets(const Dataset& truth, double dti, double dto, double dphi) {
  const Dataset shifted = with_angle_offsets(truth, radians(-dti, -dto, -dphi));
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < shifted.size(); ++i) {
    if (shifted.theta_i[i] < 90.0 && shifted.theta_o[i] < 90.0) rows.push_back(i);
  }
  return shifted.subset(rows);
}

const NamedValue& invariant(const FitResult& r, const std::string& name, bool stderr_of) {
  const auto& list = stderr_of ? r.invariant_stderrs : r.invariants;
  for (const NamedValue& v : list) {
    if (v.name == name) return v;
  }
  throw Error("no invariant " + name);
}

// Property: the offsets move directions as the encoders would: theta_i - dtheta_i, the
// azimuth difference less dphi split evenly, a polar angle through the normal taken to the
// other side, a normal direction and an unusable light left where they are.
TEST(AngleOffsets, CorrectTheAnglesOfEverySample) {
  Dataset d;
  const double zero = 0.0;
  d.add_sample(30.0, 10.0, 40.0, 200.0, &zero);
  d.add_sample(0.2, 50.0, 0.0, 0.0, &zero);  // light 0.2 deg off the normal, view normal
  d.add_sample(90.0, 0.0, 89.8, 90.0, &zero);
  const Dataset c = with_angle_offsets(d, radians(0.5, -0.5, 2.0));
  EXPECT_NEAR(c.theta_i[0], 29.5, 1e-12);
  EXPECT_NEAR(c.theta_o[0], 40.5, 1e-12);
  EXPECT_NEAR(c.phi_i[0], 11.0, 1e-12);
  EXPECT_NEAR(c.phi_o[0], 199.0, 1e-12);
  EXPECT_NEAR(c.theta_i[1], 0.3, 1e-12);  // 0.2 - 0.5 through the normal
  EXPECT_NEAR(c.phi_i[1], 231.0, 1e-12);
  EXPECT_EQ(c.theta_o[1], 0.0);  // a normal view has no arm plane to tilt in
  EXPECT_EQ(c.theta_i[2], 90.0);
  EXPECT_FALSE(c.usable(2));
  EXPECT_EQ(c.theta_o[2], 90.0);  // 89.8 + 0.5, held at the horizon
  const Vec3<double> l = direction_from_degrees(29.5, 11.0);
  EXPECT_NEAR((c.light(0) - l).norm(), 0.0, 1e-15);
  const Vec3<double> h = half_vector(c.light(0), c.view(0));
  EXPECT_NEAR((c.half(0) - h).norm(), 0.0, 1e-15);
}

// Property: each offset's column is the derivative of the residuals with respect to it, so
// that sum r z_offset is the derivative of the cost 1/2 sum r^2 of the corrected samples (the
// measured intensity f cos theta_i moving with theta_i too), in linear and log residuals, for
// models T and O, at offsets already applied (central differences, step 1e-5 rad).
TEST(AngleOffsets, ColumnsAreTheCostsDerivative) {
  Noise noise;
  noise.relative = 0.02;
  const Dataset data = testing::reference_samples(300, noise, 7);
  for (const FamilyMember model : {FamilyMember::kTakagi, FamilyMember::kOhira}) {
    for (const ResidualSpace space : {ResidualSpace::kLinear, ResidualSpace::kLog}) {
      FitOptions o;
      o.model = model;
      const Parametrization p(model, 1, o, 0.1);
      ModelParams mp = ModelParams::defaults(member_lobe(model));
      mp.s1 = 0.08, mp.s2 = 0.3, mp.s3 = 1.0, mp.ks[0] = 0.4, mp.kd[0] = 0.12, mp.psi = 0.1;
      const std::vector<double> x = mp.full_vector();
      const std::vector<double> y = p.from_full(x.data());
      const std::array<double, kAngleOffsetCount> at = radians(0.3, -0.2, 0.4);
      auto cost = [&](const std::array<double, kAngleOffsetCount>& a) {
        const Dataset c = with_angle_offsets(data, a);
        const ResidualData rd = make_residual_data(c, model, space, nullptr, nullptr);
        Accumulation acc;
        accumulate_all(rd, p, y.data(), false, false, 1, &acc);
        return 0.5 * acc.rtr;
      };
      const Dataset corrected = with_angle_offsets(data, at);
      const ResidualData rd = make_residual_data(corrected, model, space, nullptr, nullptr);
      const OffsetSums s = angle_offset_sums(data, at, rd, p, y, 2);
      for (int j = 0; j < kAngleOffsetCount; ++j) {
        const double h = 1e-5;
        std::array<double, kAngleOffsetCount> up = at, down = at;
        up[j] += h, down[j] -= h;
        const double numeric = (cost(up) - cost(down)) / (2.0 * h);
        EXPECT_NEAR(s.jtr[p.n() + j], numeric, 1e-5 * (std::fabs(numeric) + 1e-3))
            << member_name(model) << " " << residual_space_name(space) << " offset " << j;
      }
      // The fitted variables' rows are the fit's own: their sums are accumulate()'s.
      Accumulation acc;
      accumulate_all(rd, p, y.data(), true, false, 1, &acc);
      EXPECT_NEAR((s.jtr.head(p.n()) - acc.jtr).norm(), 0.0, 1e-9 * acc.jtr.norm());
    }
  }
}

// Property: on the stability map's clean reference (2000 random samples, 1 % noise) with
// theta_i read 0.5 deg high, the default fit warns angle_offset in at least 9 of 10 seeds, its
// estimate of dtheta-i within 3 of its errors of 0.5 where it does; without the offset it
// warns in none of the 10.
TEST(AngleOffsets, TheDefaultFitFindsAThetaIOffset) {
  Noise noise;
  noise.relative = 0.01;
  int found = 0, clean_warned = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Dataset truth = testing::reference_samples(2000, noise, seed);
    const FitResult clean = fit(truth, FitOptions{});
    clean_warned += testing::has_warning(clean, WarningCode::kAngleOffset);
    const FitResult r = fit(recorded_with_offsets(truth, 0.5, 0.0, 0.0), FitOptions{});
    for (const Warning& w : r.warnings) {
      if (w.code != WarningCode::kAngleOffset) continue;
      ++found;
      EXPECT_LT(std::fabs(w.number("dtheta_i_deg") - 0.5), 3.0 * w.number("dtheta_i_se_deg"))
          << "seed " << seed << ": " << warning_message(w);
      EXPECT_NE(warning_message(w).find("--free dtheta-i"), std::string::npos);
    }
  }
  EXPECT_GE(found, 9);
  EXPECT_EQ(clean_warned, 0);
  std::printf("angle_offset on %d of 10 seeds with the offset, %d of 10 without\n", found,
              clean_warned);
}

// Property: --free dtheta-i on the same data recovers the offset within 3 of its errors and
// ks*c within 3 of its errors in each of 10 seeds, where the held fit's ks*c is more than 3 of
// those errors off in at least 4 (the remedy corrects a bias the default fit had).
TEST(AngleOffsets, FreeingThetaIRecoversTheOffsetAndKsC) {
  Noise noise;
  noise.relative = 0.01;
  int biased = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Dataset truth = testing::reference_samples(2000, noise, seed);
    const Dataset recorded = recorded_with_offsets(truth, 0.5, 0.0, 0.0);
    FitOptions o;
    free_parameter("dtheta-i", FamilyMember::kTakagi, &o);
    const FitResult freed = fit(recorded, o);
    const FitResult held = fit(recorded, FitOptions{});
    const AngleOffsetFit& a = freed.angle_offsets;
    ASSERT_TRUE(a.free[0] && !a.free[1] && !a.free[2]);
    EXPECT_TRUE(a.converged) << "seed " << seed;
    EXPECT_LT(std::fabs(a.deg[0] - 0.5), 3.0 * a.se_deg[0])
        << "seed " << seed << ": " << a.deg[0] << " +- " << a.se_deg[0];
    const double ksc = invariant(freed, "ks*c", false).values[0];
    const double se = invariant(freed, "ks*c", true).values[0];
    EXPECT_LT(std::fabs(ksc - 0.5), 3.0 * se) << "seed " << seed;
    const double held_ksc = invariant(held, "ks*c", false).values[0];
    biased += std::fabs(held_ksc - 0.5) > 3.0 * se;
    EXPECT_FALSE(testing::has_warning(freed, WarningCode::kAngleOffset)) << "seed " << seed;
    std::printf("seed %d: dtheta-i %.4f +- %.4f deg (%d refits), ks*c %.5f +- %.5f, held %.5f\n",
                static_cast<int>(seed), a.deg[0], a.se_deg[0], a.rounds, ksc, se, held_ksc);
  }
  EXPECT_GE(biased, 4);
}

// Property: all three offsets freed together on data with all three are recovered within 3
// of their errors; with the file's sigma (errors from the bread alone) every invariant's error
// is at least that of the fit which applies the same offsets as known: the offsets'
// uncertainty is in the model's errors.
TEST(AngleOffsets, FreeingAllThreeRecoversEach) {
  Noise noise;
  noise.relative = 0.01;
  noise.record_sigma = true;
  const Dataset truth = testing::reference_samples(2000, noise, 11);
  const Dataset recorded = recorded_with_offsets(truth, 0.4, -0.3, 1.0);
  FitOptions o;
  for (const char* name : {"dtheta-i", "dtheta-o", "dphi"})
    free_parameter(name, FamilyMember::kTakagi, &o);
  const FitResult r = fit(recorded, o);
  const double want[kAngleOffsetCount] = {0.4, -0.3, 1.0};
  for (int j = 0; j < kAngleOffsetCount; ++j) {
    EXPECT_LT(std::fabs(r.angle_offsets.deg[j] - want[j]), 3.0 * r.angle_offsets.se_deg[j])
        << angle_offset_name(j) << " = " << r.angle_offsets.deg[j] << " +- "
        << r.angle_offsets.se_deg[j];
  }
  FitOptions known;
  for (int j = 0; j < kAngleOffsetCount; ++j)
    known.angles.at[j] = r.angle_offsets.deg[j] * kDegToRad;
  const FitResult held = fit(recorded, known);
  for (std::size_t q = 0; q < r.invariants.size(); ++q) {
    EXPECT_GE(r.invariant_stderrs[q].values[0], held.invariant_stderrs[q].values[0] * (1 - 1e-6))
        << r.invariants[q].name;
  }
}

// Property: the offsets lambert cannot see are refused by name, with the reason; a robust loss
// with a freed offset is refused before any fit.
TEST(AngleOffsets, RefusesOffsetsTheFitCannotDetermine) {
  FitOptions o;
  EXPECT_NO_THROW(free_parameter("dtheta-i", FamilyMember::kLambert, &o));
  try {
    free_parameter("dphi", FamilyMember::kLambert, &o);
    FAIL() << "dphi of lambert accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lambert"), std::string::npos) << e.what();
  }
  FitOptions robust;
  free_parameter("dtheta-o", FamilyMember::kTakagi, &robust);
  robust.loss = parse_loss("huber:1");
  Noise noise;
  noise.relative = 0.01;
  EXPECT_THROW(fit(testing::reference_samples(200, noise, 1), robust), Error);
}

}  // namespace
}  // namespace anisofit
