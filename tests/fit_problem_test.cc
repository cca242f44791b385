// The residual passes every polish and the covariance rest on (fit/problem.h): for each kind
// of problem (models T and O, one and three channels, psi and ka free, log residuals, a robust
// loss; 4 to 12 solver variables, so both the fixed-size and the general sums), J^T r is half
// the gradient of r^T r (central differences), and on exact data at the truth, where every
// residual is 0, J^T J is half its Hessian. The variables' mapping (Parametrization) is
// checked the same way: d x / d y against central differences of to_full().
#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fit/batch_cost.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

struct Case {
  std::string name;
  FamilyMember model;
  int channels;
  bool free_psi, free_ka;
  ResidualSpace space;
  bool huber;
  Gauge::Kind gauge = Gauge::Kind::kShapeScale;
};

const Case kCases[] = {
    {"takagi, 1 channel", FamilyMember::kTakagi, 1, false, false, ResidualSpace::kLinear, false},
    {"takagi-iso, rgb", FamilyMember::kTakagiIso, 3, false, false, ResidualSpace::kLinear, false},
    {"takagi, rgb, psi and ka free", FamilyMember::kTakagi, 3, true, true, ResidualSpace::kLinear,
     false},
    {"ohira, rgb, psi free", FamilyMember::kOhira, 3, true, false, ResidualSpace::kLinear, false},
    {"takagi, log residual, psi free", FamilyMember::kTakagi, 1, true, false, ResidualSpace::kLog,
     false},
    {"takagi, huber loss, ks gauge", FamilyMember::kTakagi, 1, true, false, ResidualSpace::kLinear,
     true, Gauge::Kind::kSpecular},
    {"lambert, rgb, ka free", FamilyMember::kLambert, 3, false, true, ResidualSpace::kLinear,
     false},
};

ModelParams truth_for(const Case& c) {
  ModelParams t =
      ModelParams::defaults(c.model == FamilyMember::kOhira ? Lobe::kOhira : Lobe::kTakagi);
  t.channels = c.channels;
  t.s1 = c.model == FamilyMember::kTakagiIso ? 0.2 : 0.12;
  t.s2 = 0.2, t.s3 = 1.0, t.psi = c.free_psi ? 0.3 : 0.0;
  t.ks = {1.0, 0.8, 0.6}, t.kd = {0.2, 0.3, 0.25};
  t.ka = c.free_ka ? std::array<double, 3>{0.01, 0.02, 0.03} : std::array<double, 3>{0, 0, 0};
  if (c.model == FamilyMember::kLambert) t.ks = {0.0, 0.0, 0.0};
  return t;
}

struct Setup {
  Dataset data;
  FitOptions options;
  std::unique_ptr<ceres::LossFunction> loss;
  ResidualData rd;
  Parametrization p;
  std::vector<double> y_truth;
};

std::unique_ptr<Setup> setup(const Case& c, double noise) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 3000;
  design.grazing = 100;
  Noise n;
  n.relative = noise;
  FitOptions o;
  o.model = c.model, o.free_psi = c.free_psi, o.free_ka = c.free_ka, o.residual = c.space;
  o.gauge.kind = c.gauge;
  const ModelParams truth = truth_for(c);
  Dataset data = synthesize(truth, design, n, 11);
  auto loss = c.huber ? std::make_unique<ceres::HuberLoss>(0.05) : nullptr;
  auto s = std::unique_ptr<Setup>(new Setup{
      std::move(data), o, std::move(loss), {}, Parametrization(c.model, c.channels, o, 0.0), {}});
  s->rd = make_residual_data(s->data, c.model, c.space, s->loss.get(), nullptr, 1.0, 2);
  ModelParams in_gauge = truth;
  if (c.gauge == Gauge::Kind::kSpecular) {  // ks[0] = 1 held: scale the shape instead
    for (int ch = 0; ch < 3; ++ch) in_gauge.ks[ch] /= truth.ks[0];
    in_gauge.s1 *= truth.ks[0], in_gauge.s2 *= truth.ks[0], in_gauge.s3 *= truth.ks[0];
  }
  const std::vector<double> x = in_gauge.full_vector();
  s->y_truth = s->p.from_full(x.data());
  return s;
}

double half_rtr(const Setup& s, const std::vector<double>& y) {
  Accumulation acc;
  accumulate_all(s.rd, s.p, y.data(), false, false, 2, &acc);
  return 0.5 * acc.rtr;
}

TEST(ResidualPass, JtrIsHalfTheGradientOfTheSquaredResiduals) {
  for (const Case& c : kCases) {
    const auto s = setup(c, 0.02);
    std::vector<double> y = s->y_truth;
    for (double& v : y) v *= 1.03;  // off the minimum, where J^T r is not 0
    Accumulation acc;
    accumulate_all(s->rd, s->p, y.data(), true, true, 2, &acc);
    for (int j = 0; j < s->p.n(); ++j) {
      const double h = 1e-6 * std::max(std::fabs(y[j]), 1e-2);
      std::vector<double> up = y, down = y;
      up[j] += h, down[j] -= h;
      const double numeric = (half_rtr(*s, up) - half_rtr(*s, down)) / (2 * h);
      const double scale = std::sqrt(acc.jtj(j, j) * 2 * half_rtr(*s, y)) + 1e-300;
      EXPECT_NEAR(acc.jtr[j], numeric, 1e-6 * scale) << c.name << ", " << s->p.names[j];
    }
    // The meat is a sum of r^2 j j^T: positive semi-definite, symmetric.
    EXPECT_LE((acc.meat - acc.meat.transpose()).norm(), 1e-14 * acc.meat.norm()) << c.name;
  }
}

TEST(ResidualPass, JtjIsHalfTheHessianOnExactDataAtTheTruth) {
  for (const Case& c : kCases) {
    if (c.huber) continue;  // the robust loss bends the residuals near 0: not a plain sum
    const auto s = setup(c, 0.0);
    const std::vector<double>& y = s->y_truth;
    Accumulation acc;
    accumulate_all(s->rd, s->p, y.data(), true, false, 2, &acc);
    EXPECT_LE(acc.rtr, 1e-20 * (1 + acc.jtj.trace())) << c.name << ": not at the minimum";
    const int k = s->p.n();
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b <= a; ++b) {
        const double ha = 1e-4 * std::max(std::fabs(y[a]), 1e-2);
        const double hb = 1e-4 * std::max(std::fabs(y[b]), 1e-2);
        auto at = [&](double da, double db) {
          std::vector<double> z = y;
          z[a] += da, z[b] += db;
          return half_rtr(*s, z);
        };
        const double hessian =
            (at(ha, hb) - at(ha, -hb) - at(-ha, hb) + at(-ha, -hb)) / (4 * ha * hb);
        const double scale = std::sqrt(acc.jtj(a, a) * acc.jtj(b, b));
        EXPECT_NEAR(acc.jtj(a, b), hessian, 1e-5 * scale)
            << c.name << ", " << s->p.names[a] << " x " << s->p.names[b];
      }
    }
  }
}

TEST(Parametrization, FullJacobianMatchesCentralDifferences) {
  for (const Case& c : kCases) {
    const auto s = setup(c, 0.0);
    const Parametrization& p = s->p;
    std::vector<double> y = s->y_truth;
    for (double& v : y) v = v * 0.9 + 0.01;
    const Eigen::MatrixXd d = p.full_jacobian(y.data());
    const int nx = num_full_params(c.channels);
    for (int j = 0; j < p.n(); ++j) {
      const double h = 1e-6 * std::max(std::fabs(y[j]), 1e-2);
      std::vector<double> up = y, down = y;
      up[j] += h, down[j] -= h;
      std::vector<double> xu(nx), xd(nx);
      p.to_full(up.data(), xu.data());
      p.to_full(down.data(), xd.data());
      for (int r = 0; r < nx; ++r) {
        EXPECT_NEAR(d(r, j), (xu[r] - xd[r]) / (2 * h), 1e-7 * (1 + std::fabs(d(r, j))))
            << c.name << ": d x[" << r << "] / d " << p.names[j];
      }
    }
  }
}

// BatchCost hands Ceres k + 1 residuals for a whole block of samples: the property its
// compression must keep is that Ceres sees the block as the samples themselves. Against one
// block per sample (each sample's residuals and rows from the pass): the same cost, the same
// J^T r and the same J^T J, at a point off the solution (noisy data, perturbed variables), for
// every kind of problem.
TEST(BatchCost, IsTheSamplesThemselvesToCeres) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const auto s = setup(c, 0.02);
    std::vector<double> y = s->y_truth;
    for (std::size_t j = 0; j < y.size(); ++j) y[j] += 0.01 * (1.0 + 0.3 * j);
    const int k = s->p.n();
    const std::size_t begin = 100, end = 700;
    BatchCost block(&s->rd, &s->p, begin, end);
    std::vector<double> res(k + 1), jac((k + 1) * k);
    const double* params[] = {y.data()};
    double* jacs[] = {jac.data()};
    ASSERT_TRUE(block.Evaluate(params, res.data(), jacs));
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jb(
        jac.data(), k + 1, k);
    const Eigen::Map<const Eigen::VectorXd> rb(res.data(), k + 1);
    double rtr = 0.0;
    Eigen::VectorXd jtr = Eigen::VectorXd::Zero(k);
    Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(k, k);
    for (std::size_t i = begin; i < end; ++i) {
      Accumulation one;
      accumulate(s->rd, s->p, y.data(), i, i + 1, true, false, &one);
      rtr += one.rtr, jtr += one.jtr, jtj += one.jtj;
    }
    EXPECT_NEAR(rb.squaredNorm(), rtr, 1e-10 * rtr);
    const Eigen::VectorXd g = jb.transpose() * rb;
    EXPECT_LE((g - jtr).norm(), 1e-9 * (jtr.norm() + 1e-300)) << g.transpose() << "\n"
                                                              << jtr.transpose();
    const Eigen::MatrixXd h = jb.transpose() * jb;
    EXPECT_LE((h - jtj).norm(), 1e-9 * jtj.norm());
    // Without a Jacobian the block still reports the cost.
    std::vector<double> res2(k + 1);
    ASSERT_TRUE(block.Evaluate(params, res2.data(), nullptr));
    double sum2 = 0.0;
    for (double r : res2) sum2 += r * r;
    EXPECT_NEAR(sum2, rtr, 1e-10 * rtr);
  }
}

}  // namespace
}  // namespace anisofit
