// The errors by region a fit reports, formed four samples at a time (fit/vector_pass.h), against
// the plain definition: every sample classified by classify_sample() and its model intensity
// from predict(), summed one by one.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "brdf/family.h"
#include "brdf/model.h"
#include "fit/diagnostics.h"
#include "fit/problem.h"
#include "samples/regions.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

Dataset design_data(DesignKind kind, const ModelParams& truth, std::uint64_t seed,
                    bool with_sigma) {
  Design design;
  design.kind = kind;
  design.count = 1003;  // not a multiple of the four lanes
  design.grazing = 61;
  design.theta_step = 10.0;  // the grid then holds theta = 70 exactly
  design.phi_step = 20.0;    // and azimuth differences of 60 exactly
  Noise noise;
  noise.relative = 0.02;
  noise.record_sigma = with_sigma;
  return synthesize(truth, design, noise, seed);
}

ModelParams truth_of(FamilyMember m, int channels) {
  ModelParams p = ModelParams::defaults(member_lobe(m));
  p.channels = channels;
  p.s1 = 0.07, p.s2 = 0.3, p.s3 = 1.0, p.psi = 0.3;
  p.ks = {1.0, 0.7, 0.4}, p.kd = {0.2, 0.3, 0.1}, p.ka = {0.01, 0.0, 0.02};
  return member_params(m, p);
}

// Property: classify_samples() gives classify_sample()'s region for every sample of every
// design, the grid's samples at theta = 70 and at an azimuth difference of 60 (the grazing
// region's edges) included, and for samples whose azimuth difference crosses 0/360.
TEST(RegionSums, BatchClassificationIsClassifySamples) {
  const ModelParams truth = truth_of(FamilyMember::kTakagi, 1);
  for (DesignKind kind :
       {DesignKind::kGrid, DesignKind::kPlanes, DesignKind::kRandom, DesignKind::kHalfDiff}) {
    Dataset d = design_data(kind, truth, 3, false);
    const double one = 1.0;
    for (double dphi : {-60.0, 60.0, 59.999999, 60.000001, 300.0, -300.0}) {
      d.add_sample(75.0, 350.0, 80.0, 350.0 + dphi, &one);
      d.add_sample(70.0, 10.0, 70.0, 10.0 + dphi, &one);
    }
    std::vector<Region> batch(d.size());
    classify_samples(d, 0, d.size(), batch.data());
    std::size_t grazing = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      ASSERT_EQ(batch[i], classify_sample(d, i)) << design_kind_name(kind) << " sample " << i;
      grazing += batch[i] == Region::kGrazingSameSide;
    }
    EXPECT_GT(grazing, 0u) << design_kind_name(kind);
    // A range that starts inside the data.
    std::vector<Region> part(d.size() - 5);
    classify_samples(d, 5, d.size(), part.data());
    for (std::size_t i = 5; i < d.size(); ++i) ASSERT_EQ(part[i - 5], classify_sample(d, i));
  }
}

struct Reference {
  double rmse = 0.0;
  std::array<RegionError, kNumRegions> region{};
  std::size_t shoulder = 0;
};

// The definition: unweighted I_model - I_data of the samples the fit used, by region.
Reference reference_errors(const Dataset& d, const ResidualData& rd, FamilyMember m,
                           const ModelParams& params) {
  const auto model = predict(d, m, params);
  ModelParams mp = in_unit_gauge(params);
  mp.channels = d.channels;
  mp = member_params(m, mp);
  const double cp = std::cos(mp.psi), sp = std::sin(mp.psi);
  std::array<double, kNumRegions> se{}, sd{};
  double se_all = 0.0;
  std::size_t used = 0;
  Reference out;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (rd.weight_at(0, i) == 0.0) continue;
    const int g = static_cast<int>(classify_sample(d, i));
    if (member_has_lobe(m)) {
      const double lobe =
          lobe_value(mp.lobe, d.light(i), d.view(i), d.half(i), mp.s1, mp.s2, mp.s3, cp, sp);
      out.shoulder += lobe >= kShoulderLow * mp.s3 && lobe <= kShoulderHigh * mp.s3;
    }
    ++out.region[g].count;
    for (int c = 0; c < d.channels; ++c) {
      const double e = model[c][i] - d.intensity(i, c);
      se[g] += e * e, sd[g] += d.intensity(i, c) * d.intensity(i, c), se_all += e * e;
      ++used;
    }
  }
  out.rmse = std::sqrt(se_all / static_cast<double>(used));
  for (int g = 0; g < kNumRegions; ++g) {
    const double n = static_cast<double>(out.region[g].count * d.channels);
    out.region[g].rmse = n > 0 ? std::sqrt(se[g] / n) : 0.0;
    out.region[g].relative_error = sd[g] > 0 ? std::sqrt(se[g] / sd[g]) : 0.0;
  }
  return out;
}

// Property: region_errors() gives the definition's rmse overall and by region (to rounding:
// the lanes add the same terms in another order), the same counts and the same number of
// samples on the lobe's shoulder, for models T and O and lambert, one and three channels,
// residuals with and without sigma (weights read from the arrays, or direct), samples at
// theta_i = 90 (left out) among them, and the same sums on one thread or two.
TEST(RegionSums, RegionErrorsAreTheDefinitions) {
  for (FamilyMember m : {FamilyMember::kTakagi, FamilyMember::kOhira, FamilyMember::kLambert}) {
    for (int channels : {1, 3}) {
      for (bool with_sigma : {false, true}) {
        const ModelParams truth = truth_of(m, channels);
        Dataset d = design_data(DesignKind::kRandom, truth, 11, with_sigma);
        const double values[3] = {0.5, 0.5, 0.5}, sigmas[3] = {0.1, 0.1, 0.1};
        d.add_sample(90.0, 0.0, 30.0, 180.0, values, with_sigma ? sigmas : nullptr);
        ModelParams fitted = truth;  // a model near the data, not at it
        fitted.s1 *= 1.1, fitted.psi += 0.05;
        for (int c = 0; c < channels; ++c) fitted.kd[c] *= 0.9;
        fitted = member_params(m, fitted);
        std::size_t excluded = 0;
        const ResidualData rd =
            make_residual_data(d, m, ResidualSpace::kLinear, nullptr, &excluded, 1.0, 1);
        ASSERT_EQ(excluded, 1u);
        const Reference ref = reference_errors(d, rd, m, fitted);
        for (int threads : {1, 2}) {
          FitResult r;
          r.model = m;
          r.params = fitted;
          std::size_t shoulder = 0;
          region_errors(d, rd, &r, threads, &shoulder);
          const std::string label = std::string(member_name(m)) + " channels " +
                                    std::to_string(channels) + (with_sigma ? " sigma" : "");
          EXPECT_NEAR(r.rmse, ref.rmse, 1e-13 * ref.rmse) << label;
          EXPECT_EQ(shoulder, ref.shoulder) << label;
          if (member_has_lobe(m)) {
            EXPECT_GT(ref.shoulder, 0u) << label;
          }
          for (int g = 0; g < kNumRegions; ++g) {
            EXPECT_EQ(r.by_region[g].count, ref.region[g].count) << label << " region " << g;
            EXPECT_NEAR(r.by_region[g].rmse, ref.region[g].rmse, 1e-13 * ref.region[g].rmse)
                << label << " region " << g;
            EXPECT_NEAR(r.by_region[g].relative_error, ref.region[g].relative_error,
                        1e-13 * ref.region[g].relative_error)
                << label << " region " << g;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace anisofit
