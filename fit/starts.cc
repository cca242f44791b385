#include "fit/starts.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

// Linear coefficients (ks, kd, ka) of each channel for a fixed lobe, by non-negative least
// squares on weighted data: ks, kd >= 0, ka free (when freed).
struct LinearSolution {
  double cost = 0.0;
  std::array<double, kMaxChannels> ks{}, kd{}, ka{};
};

LinearSolution solve_linear(const std::vector<double>& lobe, const std::vector<double>& cos_i,
                            const std::array<std::vector<double>, kMaxChannels>& target,
                            const std::array<std::vector<double>, kMaxChannels>& weight,
                            int channels, bool has_lobe, bool free_ka) {
  LinearSolution sol;
  const std::size_t n = cos_i.size();
  for (int c = 0; c < channels; ++c) {
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double dd = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w2 = weight[c][i] * weight[c][i];
      if (w2 == 0.0) continue;
      const Eigen::Vector3d f(has_lobe ? lobe[i] : 0.0, cos_i[i], 1.0);
      a.noalias() += w2 * f * f.transpose();
      b.noalias() += w2 * target[c][i] * f;
      dd += w2 * target[c][i] * target[c][i];
    }
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_theta = Eigen::Vector3d::Zero();
    // Active sets: which of ks (0), kd (1) are held at 0; ka (2) is in only when freed.
    for (int mask = 0; mask < 4; ++mask) {
      std::vector<int> idx;
      if (has_lobe && !(mask & 1)) idx.push_back(0);
      if (!(mask & 2)) idx.push_back(1);
      if (free_ka) idx.push_back(2);
      Eigen::Vector3d theta = Eigen::Vector3d::Zero();
      if (!idx.empty()) {
        const int m = static_cast<int>(idx.size());
        Eigen::MatrixXd as(m, m);
        Eigen::VectorXd bs(m);
        for (int i = 0; i < m; ++i) {
          bs[i] = b[idx[i]];
          for (int j = 0; j < m; ++j) as(i, j) = a(idx[i], idx[j]);
        }
        const Eigen::VectorXd t = as.completeOrthogonalDecomposition().solve(bs);
        for (int i = 0; i < m; ++i) theta[idx[i]] = t[i];
      }
      if (theta[0] < 0.0 || theta[1] < 0.0) continue;
      const double cost = dd - 2.0 * b.dot(theta) + theta.dot(a * theta);
      if (cost < best) best = cost, best_theta = theta;
    }
    sol.cost += 0.5 * std::max(best, 0.0);
    sol.ks[c] = best_theta[0], sol.kd[c] = best_theta[1], sol.ka[c] = best_theta[2];
  }
  return sol;
}

struct GridShape {
  double r1, r2, psi;  // s1/s3, s2/s3, psi (radians) in the gauge s3 = 1
};

std::vector<GridShape> grid_shapes(FamilyMember m, bool free_psi, double fixed_psi) {
  std::vector<double> ratios;
  const int nr = 9;
  for (int i = 0; i < nr; ++i) ratios.push_back(0.012 * std::pow(1.0 / 0.012, i / double(nr - 1)));
  std::vector<double> psis = {fixed_psi};
  if (free_psi) {
    psis.clear();
    for (int i = -5; i <= 6; ++i) psis.push_back(i * 15.0 * kDegToRad);
  }
  std::vector<GridShape> out;
  switch (m) {
    case FamilyMember::kLambert:
      out.push_back({1, 1, 0});
      break;
    case FamilyMember::kTakagiIso:
      for (int i = 0; i < 12; ++i) {
        const double r = 0.01 * std::pow(100.0, i / 11.0);
        out.push_back({r, r, 0.0});
      }
      break;
    case FamilyMember::kTakagi:
      for (double psi : psis) {
        for (std::size_t i = 0; i < ratios.size(); ++i) {
          for (std::size_t j = i; j < ratios.size(); ++j)
            out.push_back({ratios[i], ratios[j], psi});
        }
      }
      break;
    case FamilyMember::kOhira:
      for (double psi : psis) {
        for (double r1 : ratios) {
          for (double r2 : ratios) out.push_back({r1, r2, psi});
        }
      }
      break;
  }
  return out;
}

// Linear-space targets and weights for scoring shapes (log residuals are scored by their
// first-order form (I_m - I_d) / (1 + I_d)).
void scoring_arrays(const ResidualData& rd, std::array<std::vector<double>, kMaxChannels>* t,
                    std::array<std::vector<double>, kMaxChannels>* w) {
  const std::size_t n = rd.data->size();
  for (int c = 0; c < rd.channels; ++c) {
    (*t)[c].resize(n), (*w)[c].resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      (*t)[c][i] = rd.target_at(c, i), (*w)[c][i] = rd.weight_at(c, i);
      if (rd.space == ResidualSpace::kLog) {
        const double intensity = std::expm1((*t)[c][i]);
        (*t)[c][i] = intensity;
        (*w)[c][i] /= 1.0 + intensity;
      }
    }
  }
}

std::vector<double> lobe_at(const Dataset& d, Lobe lobe, double s1, double s2, double s3,
                            double psi) {
  std::vector<double> out(d.size());
  const double cp = std::cos(psi), sp = std::sin(psi);
  for (std::size_t i = 0; i < d.size(); ++i) {
    out[i] = lobe_value(lobe, d.light(i), d.view(i), d.half(i), s1, s2, s3, cp, sp);
  }
  return out;
}

// Full parameters in the requested gauge from a shape scored in the gauge s3 = 1.
std::vector<double> to_gauge(const GridShape& s, const LinearSolution& lin, int channels,
                             const Gauge& gauge, bool has_lobe) {
  ModelParams p;
  p.channels = channels;
  p.s1 = s.r1, p.s2 = s.r2, p.s3 = 1.0, p.psi = s.psi;
  p.ks = lin.ks, p.kd = lin.kd, p.ka = lin.ka;
  double scale = gauge.value;
  if (gauge.kind == Gauge::Kind::kSpecular) scale = lin.ks[0] > 0.0 ? lin.ks[0] / gauge.value : 1.0;
  if (has_lobe) {
    p.s1 *= scale, p.s2 *= scale, p.s3 *= scale;
    for (int c = 0; c < channels; ++c) p.ks[c] /= scale;
  }
  return p.full_vector();
}

}  // namespace

std::vector<std::size_t> subsample_indices(std::size_t n, std::size_t m) {
  std::vector<std::size_t> idx;
  if (n <= m) {
    idx.resize(n);
    std::iota(idx.begin(), idx.end(), 0);
    return idx;
  }
  idx.reserve(m);
  for (std::size_t k = 0; k < m; ++k) idx.push_back(k * n / m);
  return idx;
}

std::vector<Start> grid_starts(const Dataset& data, const ResidualData& rd_full,
                               const Parametrization& p, const FitOptions& options) {
  const Dataset sub = data.subset(subsample_indices(data.size(), kGridSubsample));
  const ResidualData rd =
      make_residual_data(sub, p.model, rd_full.space, nullptr, nullptr, rd_full.intensity_scale);
  std::array<std::vector<double>, kMaxChannels> t, w;
  scoring_arrays(rd, &t, &w);
  const bool has_lobe = member_has_lobe(p.model);
  std::vector<Start> starts;
  // The lobe's frame depends on psi only, so the components of H (takagi) or V (ohira) in it
  // are computed once per psi and each shape costs one chord per sample.
  const std::size_t n = sub.size();
  std::vector<double> x1(n), x2(n), x3(n), lobe(n, 0.0);
  double frame_psi = std::numeric_limits<double>::quiet_NaN();
  for (const GridShape& s : grid_shapes(p.model, options.free_psi, p.fixed_psi)) {
    if (has_lobe && !(s.psi == frame_psi)) {
      frame_psi = s.psi;
      // The frame depends on psi alone: any semi-axes will do.
      with_lobe(p.lobe, 1.0, 1.0, 1.0, s.psi, [&](const auto& frame) {
        for (std::size_t i = 0; i < n; ++i) {
          frame.chord_components(sub.light(i), sub.view(i), sub.half(i), &x1[i], &x2[i], &x3[i]);
        }
      });
    }
    if (has_lobe) {
      for (std::size_t i = 0; i < n; ++i) lobe[i] = chord(x1[i], x2[i], x3[i], s.r1, s.r2, 1.0);
    }
    const LinearSolution lin =
        solve_linear(lobe, sub.lz, t, w, data.channels, has_lobe, options.free_ka);
    const std::vector<double> x = to_gauge(s, lin, data.channels, p.gauge, has_lobe);
    starts.push_back({lin.cost, p.from_full(x.data())});
  }
  std::sort(starts.begin(), starts.end(),
            [](const Start& a, const Start& b) { return a.score < b.score; });
  starts.resize(std::min<std::size_t>(starts.size(), std::max(1, options.starts)));
  return starts;
}

std::vector<double> user_start(const Dataset& data, const ResidualData& rd,
                               const Parametrization& p, const FitOptions& options) {
  ModelParams mp = ModelParams::defaults(p.lobe);
  mp.channels = data.channels;
  if (p.gauge.kind == Gauge::Kind::kShapeScale) mp.s3 = p.gauge.value;
  for (const auto& [name, values] : options.init) {
    for (int c = 0; c < kMaxChannels; ++c)
      mp.set(name, c, values.size() == 1 ? values[0] : values[c]);
  }
  const bool has_lobe = member_has_lobe(p.model);
  const bool all_linear = options.init.count("kd") && (!has_lobe || options.init.count("ks")) &&
                          (!options.free_ka || options.init.count("ka"));
  if (!all_linear) {
    std::array<std::vector<double>, kMaxChannels> t, w;
    scoring_arrays(rd, &t, &w);
    const std::vector<double> lobe = has_lobe ? lobe_at(data, p.lobe, mp.s1, mp.s2, mp.s3, mp.psi)
                                              : std::vector<double>(data.size());
    const LinearSolution lin =
        solve_linear(lobe, data.lz, t, w, data.channels, has_lobe, options.free_ka);
    for (int c = 0; c < data.channels; ++c) {
      if (!options.init.count("ks")) mp.ks[c] = lin.ks[c];
      if (!options.init.count("kd")) mp.kd[c] = lin.kd[c];
      if (!options.init.count("ka")) mp.ka[c] = lin.ka[c];
    }
  }
  if (p.model == FamilyMember::kTakagiIso) mp.s2 = mp.s1;
  const std::vector<double> x = mp.full_vector();
  return p.from_full(x.data());
}

std::vector<Start> find_starts(const Dataset& data, const ResidualData& rd,
                               const Parametrization& p, const FitOptions& options) {
  if (!options.init.empty()) return {{0.0, user_start(data, rd, p, options)}};
  return grid_starts(data, rd, p, options);
}

}  // namespace anisofit
