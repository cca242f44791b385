// The vector pass (fit/vector_pass.h) is the general loop's pass, written another way: for
// every shape of problem it takes (models T, its isotropic member, and O; psi held or free, ka
// free, the ks gauge; a file with sigma, whose residuals are stored, and one without, whose
// targets are read from the file; one channel or three; linear or log residuals; no loss,
// Huber's or Cauchy's, and Cauchy's curvature rows), over ranges that end inside a group of
// lanes, with samples at theta_i = 90 (left out) among them, accumulate() gives the sums of
// accumulate_general() to rounding. Residuals without sigma are the file's values: the
// direct targets are I / F and the weights 1, 0 where a sample is left out.
#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/sums.h"
#include "fit/vector_pass.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

// kCauchyCurvature: the M-estimator's curvature rows (ResidualData::curvature_rows). Cauchy's:
// beyond Huber's scale psi' = rho' + 2 r^2 rho'' is 0 up to the rounding of its two terms, and
// the row's factor sqrt(psi') ~ 1e-8 then differs between any two orders of evaluation.
enum class Loss { kNone, kHuber, kCauchy, kCauchyCurvature };

struct Case {
  std::string name;
  FamilyMember model;
  bool free_psi, free_ka, sigma;
  Gauge::Kind gauge = Gauge::Kind::kShapeScale;
  int channels = 1;
  ResidualSpace space = ResidualSpace::kLinear;
  Loss loss = Loss::kNone;
};

const Case kCases[] = {
    {"takagi, psi held", FamilyMember::kTakagi, false, false, false},
    {"takagi, psi and ka free", FamilyMember::kTakagi, true, true, false},
    {"takagi, sigma, psi free", FamilyMember::kTakagi, true, false, true},
    {"takagi, ks gauge, psi free", FamilyMember::kTakagi, true, false, false,
     Gauge::Kind::kSpecular},
    {"takagi-iso, sigma, ka free", FamilyMember::kTakagiIso, false, true, true},
    {"ohira, psi held", FamilyMember::kOhira, false, false, false},
    {"ohira, sigma, psi and ka free", FamilyMember::kOhira, true, true, true},
    {"ohira, ks gauge, psi free", FamilyMember::kOhira, true, false, false, Gauge::Kind::kSpecular},
    {"takagi RGB, psi held", FamilyMember::kTakagi, false, false, false, Gauge::Kind::kShapeScale,
     3},
    {"takagi RGB, sigma, psi free", FamilyMember::kTakagi, true, false, true,
     Gauge::Kind::kShapeScale, 3},
    {"ohira RGB, ks gauge, psi free", FamilyMember::kOhira, true, false, false,
     Gauge::Kind::kSpecular, 3},
    {"takagi, log, psi held", FamilyMember::kTakagi, false, false, false, Gauge::Kind::kShapeScale,
     1, ResidualSpace::kLog},
    {"takagi RGB, log, sigma", FamilyMember::kTakagi, false, false, true, Gauge::Kind::kShapeScale,
     3, ResidualSpace::kLog},
    {"takagi, log, sigma, ka free", FamilyMember::kTakagi, false, true, true,
     Gauge::Kind::kShapeScale, 1, ResidualSpace::kLog},
    {"ohira, log, psi free", FamilyMember::kOhira, true, false, false, Gauge::Kind::kShapeScale, 1,
     ResidualSpace::kLog},
    {"takagi, huber, psi held", FamilyMember::kTakagi, false, false, false,
     Gauge::Kind::kShapeScale, 1, ResidualSpace::kLinear, Loss::kHuber},
    {"takagi, cauchy, sigma, psi free", FamilyMember::kTakagi, true, false, true,
     Gauge::Kind::kShapeScale, 1, ResidualSpace::kLinear, Loss::kCauchy},
    {"takagi RGB, log, cauchy", FamilyMember::kTakagi, false, false, false,
     Gauge::Kind::kShapeScale, 3, ResidualSpace::kLog, Loss::kCauchy},
    {"ohira, cauchy's curvature rows, psi free", FamilyMember::kOhira, true, false, false,
     Gauge::Kind::kShapeScale, 1, ResidualSpace::kLinear, Loss::kCauchyCurvature},
    {"takagi RGB, cauchy's curvature rows", FamilyMember::kTakagi, false, false, true,
     Gauge::Kind::kShapeScale, 3, ResidualSpace::kLinear, Loss::kCauchyCurvature},
};

// A scale within the residuals' range (internal units: intensities of order 1, relative noise
// 2 %, the point of comparison away from the truth), so that some residuals are beyond it.
std::unique_ptr<ceres::LossFunction> loss_of(Loss loss) {
  switch (loss) {
    case Loss::kNone:
      return nullptr;
    case Loss::kHuber:
      return std::make_unique<ceres::HuberLoss>(0.05);
    case Loss::kCauchy:
    case Loss::kCauchyCurvature:
      return std::make_unique<ceres::CauchyLoss>(0.05);
  }
  return nullptr;
}

// psi where the sums are compared, when it is free (held, it is 0).
constexpr double kPsiAt = 0.25;

Dataset dataset_for(const Case& c) {
  const bool ohira = c.model == FamilyMember::kOhira;
  ModelParams truth = ModelParams::defaults(ohira ? Lobe::kOhira : Lobe::kTakagi);
  truth.s1 = c.model == FamilyMember::kTakagiIso ? 0.2 : 0.1;
  truth.s2 = 0.2, truth.s3 = 1.0, truth.psi = c.free_psi ? 0.4 : 0.0;
  truth.channels = c.channels;
  truth.ks = {0.9, 0.7, 0.5}, truth.kd = {0.2, 0.3, 0.1};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 2001;  // not a multiple of the lanes
  design.grazing = 150;
  Noise noise;
  noise.relative = 0.02;
  noise.record_sigma = c.sigma;
  Dataset d = synthesize(truth, design, noise, 5);
  if (ohira) {
    // Light along the scratches (at the psi of the comparison) at grazing incidence, where
    // model O's frame is singular (|m| ~ cos theta_i = 5e-11: its fallback frame, d/d psi 0),
    // and near it (|m| ~ 1e-3, the formulas), both used by the fit (cos theta_i >
    // Dataset::kMinUsableCos). Nearer still, d lobe / d psi amplifies rounding by ~1/|m|^2
    // (1e-5 gives 1e-6 of the lobe, which central differences cannot resolve either): the
    // two passes agree there only to that.
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t i = 11 + k;
      double value[kMaxChannels], sigma[kMaxChannels];
      for (int ch = 0; ch < c.channels; ++ch)
        value[ch] = d.brdf[ch][i], sigma[ch] = c.sigma ? d.sigma[ch][i] : 0.0;
      const double psi_deg = (c.free_psi ? kPsiAt : 0.0) * 180.0 / 3.141592653589793;
      d.set_sample(i, k == 0 ? 90.0 - 2.9e-9 : 90.0 - 0.06, psi_deg + 180.0, 60.0, 40.0, value,
                   c.sigma ? sigma : nullptr);
      if (!d.usable(i)) throw std::logic_error("the singular sample must be used");
    }
  }
  // Samples the fit leaves out (theta_i = 90 deg), at the start, inside and at the end.
  for (std::size_t i : {std::size_t{0}, std::size_t{7}, d.size() / 2, d.size() - 1}) {
    double value[kMaxChannels], sigma[kMaxChannels];
    for (int ch = 0; ch < c.channels; ++ch)
      value[ch] = d.brdf[ch][i], sigma[ch] = c.sigma ? d.sigma[ch][i] : 0.0;
    d.set_sample(i, 90.0, d.phi_i[i], d.theta_o[i], d.phi_o[i], value, c.sigma ? sigma : nullptr);
  }
  return d;
}

void expect_close(double a, double b, double scale, const std::string& what) {
  EXPECT_NEAR(a, b, 1e-12 * scale) << what;
}

TEST(VectorPass, GivesTheGeneralLoopsSums) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const Dataset d = dataset_for(c);
    FitOptions o;
    o.model = c.model, o.free_psi = c.free_psi, o.free_ka = c.free_ka, o.gauge.kind = c.gauge;
    if (c.gauge == Gauge::Kind::kSpecular) o.gauge.value = 1.0;
    const std::unique_ptr<ceres::LossFunction> loss = loss_of(c.loss);
    ResidualData rd = make_residual_data(d, c.model, c.space, loss.get(), nullptr, 0.7);
    rd.curvature_rows = c.loss == Loss::kCauchyCurvature;
    EXPECT_EQ(rd.direct, !c.sigma && c.space == ResidualSpace::kLinear);
    const Parametrization p(c.model, c.channels, o, 0.0);
    ASSERT_TRUE(vector_pass_applies(rd, p));
    // A point away from the truth, so that the residuals and the gradient are not small, and
    // anisotropic (s1 != s2), so that the lobe turns with psi.
    std::vector<double> y(p.n());
    for (int j = 0; j < p.n(); ++j) {
      y[j] = std::isfinite(p.upper[j]) ? (0.3 + 0.25 * j) * p.upper[j] : 0.3 + 0.1 * j;
    }
    if (p.i_psi >= 0) y[p.i_psi] = kPsiAt;
    for (auto [begin, end] :
         {std::pair<std::size_t, std::size_t>{0, d.size()}, {3, 1002}, {1001, 1002}, {5, 5}}) {
      for (bool meat : {false, true}) {
        Accumulation fast, general;
        accumulate(rd, p, y.data(), begin, end, true, meat, &fast);
        accumulate_general(rd, p, y.data(), begin, end, true, meat, &general);
        const std::string where = "samples " + std::to_string(begin) + " to " + std::to_string(end);
        expect_close(fast.rtr, general.rtr, general.rtr + 1e-300, where + ": r^T r");
        ASSERT_EQ(fast.jtj.rows(), p.n());
        // Each sum to rounding of its own size, |sum_k x_k y_k| <= sqrt(sum x^2 sum y^2) (one
        // sample's huge weight must not hide the others' terms of another entry).
        const Eigen::MatrixXd& jtj = general.jtj;
        for (int a = 0; a < p.n(); ++a) {
          const std::string name = where + ": " + p.names[a];
          expect_close(fast.jtr[a], general.jtr[a], std::sqrt(jtj(a, a) * general.rtr) + 1e-300,
                       name + ": J^T r");
          for (int b = 0; b < p.n(); ++b) {
            expect_close(fast.jtj(a, b), jtj(a, b), std::sqrt(jtj(a, a) * jtj(b, b)) + 1e-300,
                         name + ", " + p.names[b] + ": J^T J");
            if (meat) {
              const Eigen::MatrixXd& m = general.meat;
              expect_close(fast.meat(a, b), m(a, b), std::sqrt(m(a, a) * m(b, b)) + 1e-300,
                           name + ", " + p.names[b] + ": meat");
            }
          }
        }
        Accumulation cost_only;
        accumulate(rd, p, y.data(), begin, end, false, false, &cost_only);
        expect_close(cost_only.rtr, general.rtr, general.rtr + 1e-300, where + ": cost alone");
      }
    }
  }
}

TEST(VectorPass, DirectResidualsAreTheFilesValues) {
  const Dataset d = dataset_for(kCases[0]);
  const double scale = 0.7;
  const ResidualData rd =
      make_residual_data(d, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr, scale);
  ASSERT_TRUE(rd.direct);
  EXPECT_TRUE(rd.target[0].empty());  // no arrays made
  std::size_t used = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(rd.weight_at(0, i), d.usable(i) ? 1.0 : 0.0);
    EXPECT_NEAR(rd.target_at(0, i), d.intensity(i, 0) / scale, 1e-15 * d.intensity(i, 0) / scale);
    used += d.usable(i);
  }
  EXPECT_EQ(rd.n_used, used);
  EXPECT_EQ(used, d.size() - 4);
}

// Lambert's model (no lobe), and more free variables than the fixed-size sums take (three
// channels with psi and ka free: 12), keep the general loop.
TEST(VectorPass, LeavesOtherProblemsToTheGeneralLoop) {
  const Dataset d = dataset_for(kCases[0]);
  FitOptions lambert;
  lambert.model = FamilyMember::kLambert;
  EXPECT_FALSE(vector_pass_applies(
      make_residual_data(d, FamilyMember::kLambert, ResidualSpace::kLinear, nullptr, nullptr),
      Parametrization(FamilyMember::kLambert, 1, lambert, 0.0)));
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 100;
  ModelParams rgb = ModelParams::defaults(Lobe::kTakagi);
  rgb.channels = 3;
  const Dataset d3 = synthesize(rgb, design, Noise{}, 1);
  FitOptions wide;
  wide.model = FamilyMember::kTakagi, wide.free_psi = true, wide.free_ka = true;
  const Parametrization p3(FamilyMember::kTakagi, 3, wide, 0.0);
  ASSERT_GT(p3.n(), kMaxFixedSize);
  EXPECT_FALSE(vector_pass_applies(
      make_residual_data(d3, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr), p3));
}

}  // namespace
}  // namespace anisofit
