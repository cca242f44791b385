// Saturated samples: model T data clipped at 30 % of their largest value and quantised to
// 8 bits (a camera whose exposure saturated), found by the pile-up test, named in the
// `saturated` warning, and fitted as censored; the bias the censoring removes; the pile-up
// test itself on ties that are not saturation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/problem.h"
#include "fit/saturation.h"
#include "fit/solver.h"
#include "fit/vector_pass.h"
#include "samples/regions.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

ModelParams truth() {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.s1 = 0.1, t.s2 = 0.4, t.s3 = 1.0, t.ks[0] = 0.8, t.kd[0] = 0.1;
  return t;
}

Dataset clean(std::uint64_t seed, std::size_t count = 3000) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = count;
  Noise n;
  n.relative = 0.01;
  return synthesize(truth(), d, n, seed);
}

// The lobe's peak: the BRDF kd + 2 ks c at normal incidence, in the mirror direction.
double peak() { return truth().kd[0] + 2.0 * truth().ks[0] * truth().s3; }

// The values clipped at `share` of the lobe's peak, then quantised to `levels` steps of the
// ceiling V (an exposure whose top reading is V). Returns the ceiling as quantised.
double saturate(Dataset* d, double share, int levels) {
  const double ceiling = share * peak(), step = ceiling / levels;
  for (double& v : d->brdf[0]) v = std::round(std::min(v, ceiling) / step) * step;
  return std::round(ceiling / step) * step;
}

std::size_t count_at(const Dataset& d, double v) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < d.size(); ++i) n += d.usable(i) && d.brdf[0][i] == v;
  return n;
}

const Warning* find(const FitResult& r, WarningCode code) {
  for (const Warning& w : r.warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

// The gauge invariants a/c, b/c, ks*c of a fit and their standard errors.
struct Shape {
  double value[3], stderr_[3];
};
Shape shape_of(const FitResult& r) {
  Shape s{};
  for (int q = 0; q < 3; ++q) {
    s.value[q] = r.invariants[q].values[0];
    s.stderr_[q] = r.invariant_stderrs[q].values[0];
  }
  return s;
}
const double kTrue[3] = {0.1, 0.4, 0.8};
const char* const kNames[3] = {"a/c", "b/c", "ks*c"};

// Property (a): on the clipped, quantised data the default fit finds the pile-up and says
// how many samples sit at the ceiling (counted here directly), their share, and the ceiling.
TEST(Saturation, TheWarningNamesTheSamplesAtTheCeiling) {
  Dataset d = clean(7);
  const double ceiling = saturate(&d, 0.3, 255);
  const std::size_t at = count_at(d, ceiling);
  ASSERT_GE(at, 100u);  // the data the property is about: many samples clipped
  const FitResult r = fit(d, FitOptions{});
  const Warning* w = find(r, WarningCode::kSaturated);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->number("count"), static_cast<double>(at));
  EXPECT_DOUBLE_EQ(w->number("ceiling"), ceiling);
  EXPECT_NEAR(w->number("share"), static_cast<double>(at) / d.size(), 1e-12);
  EXPECT_EQ(w->text("source"), "detected");
  EXPECT_NE(warning_message(*w).find(std::to_string(at) + " samples"), std::string::npos)
      << warning_message(*w);
}

// Property (b) and (c): censored, the fit recovers a/c, b/c and ks*c within 4 of their
// standard errors on each of 5 seeds (the estimates are nearly Gaussian about the truth; 4
// standard errors is exceeded with probability 6e-5 an estimate, so 15 estimates all within
// it is what an unbiased fit gives); fitted as measured (--ceiling none), the same data give
// a lobe more than 20 standard errors and 50 % too wide, or a peak as far too low: the bias
// the censoring removes.
TEST(Saturation, CensoringRemovesTheBiasOfClippedData) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Dataset d = clean(seed);
    const double ceiling = saturate(&d, 0.3, 255);
    const FitResult censored_fit = fit(d, FitOptions{});
    const Shape censored = shape_of(censored_fit);
    FitOptions as_measured;
    as_measured.ceiling.kind = Ceiling::Kind::kNone;
    const FitResult biased_fit = fit(d, as_measured);
    EXPECT_EQ(find(biased_fit, WarningCode::kSaturated), nullptr);
    const Shape biased = shape_of(biased_fit);
    double worst_bias = 0.0, worst_relative = 0.0;
    for (int q = 0; q < 3; ++q) {
      EXPECT_NEAR(censored.value[q], kTrue[q], 4.0 * censored.stderr_[q])
          << kNames[q] << ", seed " << seed;
      worst_bias = std::max(worst_bias, std::fabs(biased.value[q] - kTrue[q]) / biased.stderr_[q]);
      worst_relative = std::max(worst_relative, std::fabs(biased.value[q] / kTrue[q] - 1.0));
    }
    // What the plateau does to the fit as measured: where its model stands against the
    // censored samples (above the ceiling where the true lobe is high, below at the edge).
    const auto model = predict(d, FamilyMember::kTakagi, biased_fit.params);
    std::size_t above = 0, censored_count = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.brdf[0][i] != ceiling) continue;
      ++censored_count;
      above += model[0][i] > d.intensity(i, 0);
    }
    std::printf(
        "seed %d: censored a/c %.4f b/c %.4f ks*c %.4f (se %.2g %.2g %.2g), rmse %.2g; "
        "as measured %.4f %.4f %.4f kd %.3f, %.0f standard errors off, rmse %.2g, "
        "specular relative error %.2f (other %.2f), model above %zu of the %zu samples "
        "at the ceiling\n",
        static_cast<int>(seed), censored.value[0], censored.value[1], censored.value[2],
        censored.stderr_[0], censored.stderr_[1], censored.stderr_[2], censored_fit.rmse,
        biased.value[0], biased.value[1], biased.value[2], biased_fit.params.kd[0], worst_bias,
        biased_fit.rmse, biased_fit.by_region[static_cast<int>(Region::kSpecular)].relative_error,
        biased_fit.by_region[static_cast<int>(Region::kOther)].relative_error, above,
        censored_count);
    EXPECT_GT(worst_bias, 20.0) << "seed " << seed;
    EXPECT_GT(worst_relative, 0.5) << "seed " << seed;
  }
}

// Property: a ceiling given by the user censors every sample at or above it (here the
// same ceiling as the detection's, so the fits agree), and `none` censors nothing.
TEST(Saturation, AGivenCeilingCensorsTheSamplesAtOrAboveIt) {
  Dataset d = clean(3);
  const double ceiling = saturate(&d, 0.3, 255);
  FitOptions given;
  given.ceiling.kind = Ceiling::Kind::kGiven;
  given.ceiling.value = ceiling;
  const FitResult r = fit(d, given);
  const Warning* w = find(r, WarningCode::kSaturated);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->text("source"), "given");
  EXPECT_EQ(w->number("count"), static_cast<double>(count_at(d, ceiling)));
  const FitResult detected = fit(d, FitOptions{});
  for (int q = 0; q < 3; ++q) {
    EXPECT_NEAR(shape_of(r).value[q], shape_of(detected).value[q], 1e-6) << kNames[q];
  }
  // A ceiling above every value censors nothing and says nothing.
  given.ceiling.value = 2.0 * ceiling;
  EXPECT_EQ(find(fit(d, given), WarningCode::kSaturated), nullptr);
}

// Property: the test and the censoring are per channel. RGB data (ks 0.8, 0.4, 0.2) with
// only the red channel clipped at 30 % of its peak: one warning, for channel 0 of 3, with the
// count of red samples at the ceiling; the shared lobe's a/c and b/c within 4 standard errors
// of the truth, and each channel's ks*c too (the general loop, not the vector pass, fits RGB).
TEST(Saturation, OnlyTheSaturatedChannelIsCensored) {
  ModelParams t = truth();
  t.channels = 3;
  t.ks = {0.8, 0.4, 0.2};
  t.kd = {0.1, 0.1, 0.1};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 3000;
  Noise n;
  n.relative = 0.01;
  Dataset d = synthesize(t, design, n, 9);
  const double ceiling = 0.3 * peak(), step = ceiling / 255;
  std::size_t at = 0;
  for (double& v : d.brdf[0]) {
    v = std::round(std::min(v, ceiling) / step) * step;
    at += v == 255 * step;
  }
  ASSERT_GE(at, 100u);
  const FitResult r = fit(d, FitOptions{});
  std::vector<const Warning*> found;
  for (const Warning& w : r.warnings) {
    if (w.code == WarningCode::kSaturated) found.push_back(&w);
  }
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0]->number("channel"), 0.0);
  EXPECT_EQ(found[0]->number("channels"), 3.0);
  EXPECT_EQ(found[0]->number("count"), static_cast<double>(at));
  EXPECT_NE(warning_message(*found[0]).find("of channel 0"), std::string::npos);
  for (int q = 0; q < 2; ++q) {
    EXPECT_NEAR(r.invariants[q].values[0], kTrue[q], 4.0 * r.invariant_stderrs[q].values[0])
        << kNames[q];
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r.invariants[2].values[c], t.ks[c], 4.0 * r.invariant_stderrs[2].values[c])
        << "ks*c of channel " << c;
  }
}

// Property: censoring keeps the analytic derivatives right. At parameters where some
// censored samples are below the ceiling and others above it, J^T r of the pass matches
// central differences of its cost, through accumulate() (which hands censored data to the
// general loop, not to the vector pass) on direct targets and on stored ones (a file with
// sigma), and through the general loop called directly.
TEST(Saturation, CensoredResidualsHaveTheirDerivatives) {
  Dataset plain = clean(5, 600);
  const double ceiling = saturate(&plain, 0.3, 255);
  Dataset with_sigma = plain;
  with_sigma.has_sigma = true;
  with_sigma.sigma[0] = plain.brdf[0];
  for (double& s : with_sigma.sigma[0]) s = 0.01 * s + 1e-3;
  for (const int variant : {0, 1, 2}) {
    const Dataset& d = variant == 1 ? with_sigma : plain;
    const bool general = variant == 2;
    FitOptions o;
    const Parametrization p(FamilyMember::kTakagi, 1, o, 0.0);
    ResidualData rd =
        make_residual_data(d, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr, 1.0);
    ASSERT_EQ(rd.direct, variant != 1);
    EXPECT_TRUE(vector_pass_applies(rd, p));
    rd.censor.from[0] = ceiling * (1.0 - kTieTolerance);
    rd.censor.ceiling[0] = ceiling;
    EXPECT_FALSE(vector_pass_applies(rd, p));
    // b/c, a/b, ks, kd: the peak 2 ks c = 1.4 crosses the ceiling's intensity at some of the
    // censored samples and not at others.
    const std::vector<double> y = {0.35, 0.3, 0.7, 0.12};
    auto pass = [&](const std::vector<double>& at, Accumulation* acc) {
      if (general) {
        accumulate_general(rd, p, at.data(), 0, d.size(), true, false, acc);
      } else {
        accumulate(rd, p, at.data(), 0, d.size(), true, false, acc);
      }
    };
    Accumulation acc;
    pass(y, &acc);
    std::size_t below = 0, above = 0;  // censored residuals on each side of the ceiling
    const auto model = predict(d, FamilyMember::kTakagi, [&] {
      std::vector<double> x(num_full_params(1));
      p.to_full(y.data(), x.data());
      return ModelParams::from_full_vector(Lobe::kTakagi, 1, x.data());
    }());
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!rd.censored_at(0, i)) continue;
      (model[0][i] > d.intensity(i, 0) ? above : below) += 1;
    }
    ASSERT_GT(below, 5u);
    ASSERT_GT(above, 5u);
    for (int j = 0; j < p.n(); ++j) {
      const double h = 1e-6 * std::max(1.0, std::fabs(y[j]));
      std::vector<double> up = y, down = y;
      up[j] += h, down[j] -= h;
      Accumulation a, b;
      pass(up, &a);
      pass(down, &b);
      const double numeric = (0.5 * a.rtr - 0.5 * b.rtr) / (2.0 * h);
      EXPECT_NEAR(acc.jtr[j], numeric, 1e-5 * std::max(1.0, std::fabs(numeric)))
          << p.names[j] << ", variant " << variant;
    }
  }
}

// Property: the pile-up test does not fire on ties that are not saturation: continuous data
// (no ties), quantised data whose top value is as common as the next (8 bits, no clipping),
// a constant BRDF (every sample tied: a plateau), and data whose largest value is 0.
TEST(Saturation, TiesThatAreNotAPileUpCensorNothing) {
  const Dataset continuous = clean(11);
  EXPECT_FALSE(find_saturation(continuous, Ceiling{}).any());
  Dataset quantised = clean(11);
  double top = 0.0;
  for (double v : quantised.brdf[0]) top = std::max(top, v);
  for (double& v : quantised.brdf[0]) v = std::round(v / top * 255.0) * top / 255.0;
  std::vector<ChannelSaturation> s;
  EXPECT_FALSE(find_saturation(quantised, Ceiling{}, 1, &s).any())
      << s[0].at_top << " at the top, " << s[0].at_next << " next";
  Dataset constant = clean(11);
  std::fill(constant.brdf[0].begin(), constant.brdf[0].end(), 0.25);
  EXPECT_FALSE(find_saturation(constant, Ceiling{}).any());
  Dataset zero = constant;
  std::fill(zero.brdf[0].begin(), zero.brdf[0].end(), 0.0);
  EXPECT_FALSE(find_saturation(zero, Ceiling{}).any());
}

// Property: the pile-up test's threshold is the binomial tail it states: 32 samples tied at
// the top over one next below is a pile-up (P = 9e-4 < 1e-3), 31 is not (P = 1.2e-3).
TEST(Saturation, ThePileUpThresholdIsTheBinomialTail) {
  EXPECT_NEAR(binomial_upper_tail(32, 33, 0.75), 9.04e-4, 1e-6);
  EXPECT_NEAR(binomial_upper_tail(31, 32, 0.75), 1.17e-3, 1e-5);
  EXPECT_DOUBLE_EQ(binomial_upper_tail(3, 4, 0.75), 1.0);  // at the mean: not tested
  Dataset d = clean(2, 400);
  std::vector<std::size_t> order(d.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return d.brdf[0][a] > d.brdf[0][b]; });
  for (const std::size_t tied : {31, 32}) {
    Dataset t = d;
    // The `tied` largest values set to the largest: one distinct value below them.
    for (std::size_t k = 0; k < tied; ++k) t.brdf[0][order[k]] = d.brdf[0][order[0]];
    EXPECT_EQ(find_saturation(t, Ceiling{}).any(), tied == 32) << tied << " tied";
  }
}

}  // namespace
}  // namespace anisofit
