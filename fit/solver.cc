#include "fit/solver.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>
#include <thread>

#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"
#include "fit/batch_cost.h"
#include "fit/problem.h"

namespace anisofit {
namespace {

constexpr std::size_t kGridSubsample = 4096;
constexpr std::size_t kPolishSubsample = 16384;

// A residual block whose Jacobian R satisfies R^T R = N for a given normal matrix N (the
// residuals themselves are 0: only the Jacobian matters to ceres::Covariance).
class NormalMatrixCost final : public ceres::CostFunction {
 public:
  explicit NormalMatrixCost(const Eigen::MatrixXd& normal) {
    const int k = static_cast<int>(normal.rows());
    set_num_residuals(k);
    mutable_parameter_block_sizes()->push_back(k);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(normal);
    root_ = es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  }
  bool Evaluate(double const* const* /*parameters*/, double* residuals,
                double** jacobians) const override {
    const int k = static_cast<int>(root_.rows());
    std::fill(residuals, residuals + k, 0.0);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], k, k) = root_;
    }
    return true;
  }

 private:
  Eigen::MatrixXd root_;
};

int thread_count(const FitOptions& o) {
  if (o.threads > 0) return o.threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

std::vector<std::pair<std::size_t, std::size_t>> batches(std::size_t n, int threads) {
  const std::size_t target = std::clamp<std::size_t>(n / (4 * threads) + 1, 2048, 32768);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t b = 0; b < n; b += target) out.emplace_back(b, std::min(n, b + target));
  return out;
}

void add_blocks(ceres::Problem* problem, const ResidualData& rd, const Parametrization& p,
                double* y, int threads) {
  for (auto [b, e] : batches(rd.data->size(), threads)) {
    problem->AddResidualBlock(new BatchCost(&rd, &p, b, e), nullptr, y);
  }
}

struct Polish {
  std::vector<double> y;
  double cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string termination;
};

// Ends a solve when the caller asks (FitOptions::interrupted).
class StopWhenAsked final : public ceres::IterationCallback {
 public:
  explicit StopWhenAsked(const std::function<bool()>& asked) : asked_(asked) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return asked_() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<bool()>& asked_;
};

Polish polish(const ResidualData& rd, const Parametrization& p, std::vector<double> y,
              const FitOptions& options) {
  const int threads = thread_count(options);
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  add_blocks(&problem, rd, p, y.data(), threads);
  for (int j = 0; j < p.n(); ++j) {
    if (std::isfinite(p.lower[j])) problem.SetParameterLowerBound(y.data(), j, p.lower[j]);
    if (std::isfinite(p.upper[j])) problem.SetParameterUpperBound(y.data(), j, p.upper[j]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = threads;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-13;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  // With bounds, Ceres 2.1 follows each trust-region step by a projected line search that
  // costs a Jacobian pass; the trust region alone already controls the step.
  so.max_num_line_search_step_size_iterations = 0;
  StopWhenAsked stop(options.interrupted);
  if (options.interrupted) so.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::USER_FAILURE) throw Interrupted();
  Polish out;
  out.y = y;
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // without iteration 0
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  if (summary.termination_type == ceres::FAILURE) out.termination += ": " + summary.message;
  return out;
}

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
  for (int c = 0; c < rd.channels; ++c) {
    (*t)[c] = rd.target[c];
    (*w)[c] = rd.weight[c];
    if (rd.space == ResidualSpace::kLog) {
      for (std::size_t i = 0; i < (*t)[c].size(); ++i) {
        const double intensity = std::expm1(rd.target[c][i]);
        (*t)[c][i] = intensity;
        (*w)[c][i] = rd.weight[c][i] / (1.0 + intensity);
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

struct Start {
  double score;
  std::vector<double> y;
};

std::vector<Start> grid_starts(const Dataset& data, const ResidualData& rd_full,
                               const Parametrization& p, const FitOptions& options) {
  const Dataset sub = data.subset(subsample_indices(data.size(), kGridSubsample));
  const ResidualData rd = make_residual_data(sub, p.model, rd_full.space, nullptr, nullptr);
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
      const double cp = std::cos(s.psi), sp = std::sin(s.psi);
      for (std::size_t i = 0; i < n; ++i) {
        if (p.lobe == Lobe::kTakagi) {
          takagi_frame_components(sub.half(i), cp, sp, &x1[i], &x2[i], &x3[i]);
        } else {
          Vec3<double> u, vo, mirror;
          ohira_frame(sub.light(i), cp, sp, &u, &vo, &mirror);
          const Vec3<double> v = sub.view(i);
          x1[i] = v.dot(u), x2[i] = v.dot(vo), x3[i] = v.dot(mirror);
        }
      }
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
  if (p.gauge.kind == Gauge::Kind::kShapeScale &&
      options.init.count(p.lobe == Lobe::kOhira ? "r" : "c")) {
    throw Error("--init " + std::string(p.lobe == Lobe::kOhira ? "r" : "c") +
                " conflicts with the gauge, which holds it at " + format_sig(p.gauge.value));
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

std::unique_ptr<ceres::LossFunction> make_loss(const LossSpec& spec) {
  switch (spec.kind) {
    case LossSpec::Kind::kNone:
      return nullptr;
    case LossSpec::Kind::kHuber:
      return std::make_unique<ceres::HuberLoss>(spec.scale);
    case LossSpec::Kind::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(spec.scale);
  }
  return nullptr;
}

// Named parameters of the member, with their index in the full vector and a factor for
// display (psi in degrees).
struct NamedIndex {
  std::string name;
  std::vector<int> full;  // per channel for ks/kd/ka
  double factor = 1.0;
  bool free = true;
};

std::vector<NamedIndex> named_indices(const Parametrization& p, const FitOptions& o) {
  const int ch = p.channels;
  std::vector<NamedIndex> out;
  const bool ohira = p.model == FamilyMember::kOhira;
  const bool specular_gauge = p.gauge.kind == Gauge::Kind::kSpecular;
  auto per_channel = [&](int (*idx)(int, int)) {
    std::vector<int> v;
    for (int c = 0; c < ch; ++c) v.push_back(idx(ch, c));
    return v;
  };
  if (p.mode != ShapeMode::kNone) {
    out.push_back({ohira ? "p" : "a", {kIndexS1}, 1.0, true});
    if (p.model != FamilyMember::kTakagiIso)
      out.push_back({ohira ? "q" : "b", {kIndexS2}, 1.0, true});
    out.push_back({ohira ? "r" : "c", {kIndexS3}, 1.0, specular_gauge});
    out.push_back({"ks", per_channel(index_ks), 1.0, true});
  }
  out.push_back({"kd", per_channel(index_kd), 1.0, true});
  if (o.free_ka) out.push_back({"ka", per_channel(index_ka), 1.0, true});
  if (p.model == FamilyMember::kTakagi || p.model == FamilyMember::kOhira) {
    out.push_back({"psi", {kIndexPsi}, kRadToDeg, o.free_psi});
  }
  return out;
}

}  // namespace

FitResult fit(const Dataset& data, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (data.empty()) throw Error("cannot fit " + data.source + ": the dataset has no samples");
  if (data.channels != 1 && data.channels != 3)
    throw Error("the dataset must have 1 or 3 channels");
  if (options.starts < 1) throw Error("--starts must be at least 1");
  FitResult result;
  result.model = options.model;
  result.gauge = gauge_name(options.gauge, options.model);
  result.residual = residual_space_name(options.residual);
  result.loss = loss_name(options.loss);
  result.n_samples = data.size();

  const std::unique_ptr<ceres::LossFunction> loss = make_loss(options.loss);
  std::size_t excluded = 0;
  const ResidualData rd =
      make_residual_data(data, options.model, options.residual, loss.get(), &excluded);
  if (excluded > 0) {
    result.warnings.push_back(std::to_string(excluded) +
                              " samples at theta_i = 90 deg carry no intensity (I = f cos "
                              "theta_i = 0) and were left out of the fit");
  }
  double fixed_psi = 0.0;
  if (auto it = options.init.find("psi"); it != options.init.end())
    fixed_psi = it->second[0] * kDegToRad;
  const Parametrization p(options.model, data.channels, options, fixed_psi);
  const int k = p.n();
  if (rd.n_used <= static_cast<std::size_t>(k)) {
    throw Error("cannot fit " + std::string(member_name(options.model)) + ": " +
                std::to_string(rd.n_used) + " usable residuals for " + std::to_string(k) +
                " free parameters");
  }

  // Starts: the user's, or the best shapes of the grid.
  std::vector<Start> starts;
  if (!options.init.empty()) {
    starts.push_back({0.0, user_start(data, rd, p, options)});
  } else {
    starts = grid_starts(data, rd, p, options);
  }
  result.starts_tried = static_cast<int>(starts.size());
  stop_if_asked(options.interrupted);

  // Polish every start (on a subsample first when the data is large), keep the best.
  std::vector<double> best_y;
  if (data.size() > 2 * kPolishSubsample) {
    const Dataset sub = data.subset(subsample_indices(data.size(), kPolishSubsample));
    const ResidualData rd_sub =
        make_residual_data(sub, options.model, options.residual, loss.get(), nullptr);
    double best = std::numeric_limits<double>::infinity();
    for (const Start& s : starts) {
      const Polish pol = polish(rd_sub, p, s.y, options);
      if (pol.cost < best) best = pol.cost, best_y = pol.y;
    }
    starts = {{0.0, best_y}};
  }
  Polish winner;
  winner.cost = std::numeric_limits<double>::infinity();
  for (const Start& s : starts) {
    Polish pol = polish(rd, p, s.y, options);
    if (pol.cost < winner.cost || winner.y.empty()) winner = std::move(pol);
  }

  // Canonical form: psi in (-90, 90]; for takagi a <= b (swap with psi + 90).
  std::vector<double> x(num_full_params(data.channels));
  p.to_full(winner.y.data(), x.data());
  if (p.i_psi >= 0) {
    if (p.model == FamilyMember::kTakagi && x[kIndexS1] > x[kIndexS2]) {
      std::swap(x[kIndexS1], x[kIndexS2]);
      x[kIndexPsi] += 0.5 * kPi;
    }
    x[kIndexPsi] = wrap_psi(x[kIndexPsi]);
  }
  std::vector<double> y = p.from_full(x.data());
  p.to_full(y.data(), x.data());
  result.params = ModelParams::from_full_vector(p.lobe, data.channels, x.data());
  if (!member_has_lobe(options.model)) result.params.ks = {0.0, 0.0, 0.0};
  result.iterations = winner.iterations;
  result.converged = winner.converged;
  result.termination = winner.termination;

  // Cost, Jacobian products and the covariance at the solution.
  Accumulation acc;
  accumulate_all(rd, p, y.data(), true, true, thread_count(options), &acc);
  result.cost = 0.5 * acc.rtr;
  result.n_residuals = rd.n_used;
  result.n_free = k;
  const double n = static_cast<double>(rd.n_used);

  Eigen::MatrixXd cov_y = Eigen::MatrixXd::Constant(k, k, std::numeric_limits<double>::quiet_NaN());
  {
    // ceres::Covariance needs only the Jacobian, and J^T J of all samples is already at hand:
    // a single block whose Jacobian R has R^T R = J^T J gives it the same problem without
    // another pass over the data.
    std::vector<double> yc = y;
    ceres::Problem problem;
    problem.AddResidualBlock(new NormalMatrixCost(acc.jtj), nullptr, yc.data());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    co.min_reciprocal_condition_number = 1e-14;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{yc.data(), yc.data()}};
    if (covariance.Compute(blocks, &problem)) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(k, k);
      covariance.GetCovarianceBlock(yc.data(), yc.data(), c.data());
      cov_y = c;
    } else {
      result.warnings.push_back(
          "the covariance could not be computed; standard errors are unknown");
    }
  }
  // Rank: eigenvalues of J^T J in correlation scaling (unit-free).
  {
    // A parameter the data does not feel: the change of the residuals for a relative change
    // of the parameter (|column| * max(|y|, 0.01)) is negligible against the largest one.
    Eigen::VectorXd dscale(k), sensitivity(k);
    for (int j = 0; j < k; ++j) {
      sensitivity[j] = std::sqrt(std::max(acc.jtj(j, j), 0.0)) * std::max(std::fabs(y[j]), 0.01);
    }
    std::vector<bool> unfelt(k, false);
    bool zero_column = false;
    for (int j = 0; j < k; ++j) {
      const double dj = acc.jtj(j, j);
      unfelt[j] = !(sensitivity[j] > 1e-9 * sensitivity.maxCoeff());
      zero_column |= unfelt[j];
      dscale[j] = !unfelt[j] ? 1.0 / std::sqrt(dj) : 0.0;
    }
    Eigen::MatrixXd scaled = dscale.asDiagonal() * acc.jtj * dscale.asDiagonal();
    for (int j = 0; j < k; ++j) {
      if (unfelt[j]) scaled(j, j) = 1.0;  // judged above; keep it out of the collinearity test
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
    const double ratio = es.eigenvalues()[0] / std::max(es.eigenvalues()[k - 1], 1e-300);
    if (zero_column || ratio < 1e-10) {
      result.rank_deficient = true;
      std::string involved;
      const Eigen::VectorXd v = es.eigenvectors().col(0);
      for (int j = 0; j < k; ++j) {
        if ((ratio < 1e-10 && std::fabs(v[j]) > 0.2) || unfelt[j]) {
          involved += (involved.empty() ? "" : ", ") + p.names[j];
        }
      }
      result.warnings.push_back(
          "rank deficient: the data cannot determine " + involved +
          " separately (smallest/largest eigenvalue of the scaled normal matrix " +
          format_sig(ratio, 3) + "); their standard errors are reported as unknown");
      for (int j = 0; j < k; ++j) {
        if ((ratio < 1e-10 && std::fabs(v[j]) > 0.2) || unfelt[j]) {
          cov_y.row(j).setConstant(std::numeric_limits<double>::quiet_NaN());
          cov_y.col(j).setConstant(std::numeric_limits<double>::quiet_NaN());
        }
      }
    }
  }
  const double dof = std::max(n - k, 1.0);
  if (data.has_sigma) {
    result.covariance_kind = "from the sigma in the file: (J^T W J)^-1, not rescaled";
    const double reduced_chi2 = 2.0 * result.cost / dof;
    if (reduced_chi2 > 2.0 || reduced_chi2 < 0.5) {
      result.warnings.push_back("the residuals are " + format_sig(std::sqrt(reduced_chi2), 3) +
                                " times what the sigma in the file predicts (reduced chi^2 " +
                                format_sig(reduced_chi2, 3) +
                                "): either the model misses the data or sigma is wrong, and the "
                                "standard errors inherit that");
    }
  } else {
    // Heteroscedasticity-robust (HC1 sandwich): B M B n/(n-k), B = (J^T J)^-1.
    cov_y = cov_y * acc.meat * cov_y * (n / dof);
    result.covariance_kind =
        "heteroscedasticity-robust sandwich (HC1): the file gives no sigma, so the errors make "
        "no assumption about how the noise varies between samples";
  }

  // Named parameters, standard errors, correlation, gauge-invariant quantities.
  const Eigen::MatrixXd dx_dy = p.full_jacobian(y.data());
  const Eigen::MatrixXd cov_x = dx_dy * cov_y * dx_dy.transpose();
  const auto named = named_indices(p, options);
  std::vector<int> free_rows;
  for (const NamedIndex& ni : named) {
    NamedValue value{ni.name, {}}, err{ni.name, {}};
    for (std::size_t c = 0; c < ni.full.size(); ++c) {
      const int idx = ni.full[c];
      value.values.push_back(x[idx] * ni.factor);
      bool held = !ni.free || (ni.name == "ks" && c == 0 && p.gauge.kind == Gauge::Kind::kSpecular);
      err.values.push_back(held ? 0.0 : std::sqrt(std::max(cov_x(idx, idx), 0.0)) * ni.factor);
      if (std::isnan(cov_x(idx, idx))) err.values.back() = std::numeric_limits<double>::quiet_NaN();
      if (!held) {
        free_rows.push_back(idx);
        result.free_names.push_back(ni.full.size() > 1 ? ni.name + "[" + std::to_string(c) + "]"
                                                       : ni.name);
      }
    }
    result.values.push_back(value);
    if (ni.free) result.stderrs.push_back(err);
  }
  const int nf = static_cast<int>(free_rows.size());
  result.correlation.assign(nf, std::vector<double>(nf));
  for (int i = 0; i < nf; ++i) {
    for (int j = 0; j < nf; ++j) {
      const double cij = cov_x(free_rows[i], free_rows[j]);
      result.correlation[i][j] =
          cij / std::sqrt(cov_x(free_rows[i], free_rows[i]) * cov_x(free_rows[j], free_rows[j]));
    }
  }
  if (p.mode != ShapeMode::kNone) {
    const bool ohira = p.model == FamilyMember::kOhira;
    const int nx = num_full_params(data.channels);
    auto invariant = [&](const std::string& name, const std::vector<Eigen::VectorXd>& grads,
                         const std::vector<double>& values) {
      NamedValue v{name, values}, e{name, {}};
      for (const Eigen::VectorXd& g : grads)
        e.values.push_back(std::sqrt(std::max(g.dot(cov_x * g), 0.0)));
      for (std::size_t c = 0; c < grads.size(); ++c) {
        if (std::isnan(grads[c].dot(cov_x * grads[c])))
          e.values[c] = std::numeric_limits<double>::quiet_NaN();
      }
      result.invariants.push_back(v);
      result.invariant_stderrs.push_back(e);
    };
    const double s3 = x[kIndexS3];
    auto ratio_grad = [&](int idx) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(nx);
      g[idx] = 1.0 / s3;
      g[kIndexS3] = -x[idx] / (s3 * s3);
      return g;
    };
    invariant(ohira ? "p/r" : "a/c", {ratio_grad(kIndexS1)}, {x[kIndexS1] / s3});
    if (p.model != FamilyMember::kTakagiIso) {
      invariant(ohira ? "q/r" : "b/c", {ratio_grad(kIndexS2)}, {x[kIndexS2] / s3});
    }
    std::vector<Eigen::VectorXd> g;
    std::vector<double> v;
    for (int c = 0; c < data.channels; ++c) {
      Eigen::VectorXd gc = Eigen::VectorXd::Zero(nx);
      gc[index_ks(data.channels, c)] = s3;
      gc[kIndexS3] = x[index_ks(data.channels, c)];
      g.push_back(gc);
      v.push_back(x[index_ks(data.channels, c)] * s3);
    }
    invariant(ohira ? "ks*r" : "ks*c", g, v);
  }

  // Errors in intensity units, overall and by region.
  const auto model_i = predict(data, options.model, result.params);
  std::array<double, kNumRegions> se{}, sd{};
  double se_all = 0.0;
  std::size_t used = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (rd.weight[0][i] == 0.0) continue;
    const int region = static_cast<int>(classify_sample(data, i));
    for (int c = 0; c < data.channels; ++c) {
      const double measured = data.intensity(i, c);
      const double e = model_i[c][i] - measured;
      se[region] += e * e, sd[region] += measured * measured, se_all += e * e;
      ++result.by_region[region].count;
      ++used;
    }
  }
  result.rmse = std::sqrt(se_all / std::max<std::size_t>(used, 1));
  for (int r = 0; r < kNumRegions; ++r) {
    RegionError& re = result.by_region[r];
    re.rmse = re.count ? std::sqrt(se[r] / re.count) : 0.0;
    re.relative_error = sd[r] > 0.0 ? std::sqrt(se[r] / sd[r]) : (se[r] > 0.0 ? INFINITY : 0.0);
    re.count /= data.channels;
  }

  // Information criteria from the Gaussian likelihood of the fitted residuals.
  const double rss = std::max(2.0 * result.cost, 1e-300);
  double m2loglik;
  int kk = k;
  if (data.has_sigma) {
    m2loglik = rss;  // + sum log(2 pi sigma^2), the same for every model of this data
  } else {
    m2loglik = n * (std::log(2.0 * kPi * rss / n) + 1.0);
    kk += 1;  // the noise variance
  }
  result.aic = m2loglik + 2.0 * kk;
  result.bic = m2loglik + kk * std::log(n);

  // Warnings in words.
  if (!result.converged) {
    result.warnings.push_back("the solver stopped without converging (" + result.termination +
                              "); the parameters may not be at the optimum");
  }
  for (int j = 0; j < k; ++j) {
    const double tol = 1e-7 * std::max(1.0, std::fabs(y[j]));
    std::string side;
    if (std::isfinite(p.upper[j]) && p.upper[j] - y[j] <= tol) side = "upper";
    if (std::isfinite(p.lower[j]) && y[j] - p.lower[j] <= tol) side = "lower";
    if (side.empty()) continue;
    const double bound = side == "upper" ? p.upper[j] : p.lower[j];
    result.active_bounds.push_back(p.names[j] + " at its " + side + " bound " + format_sig(bound));
    std::string why;
    if (side == "upper" && (p.names[j] == "b/c" || p.names[j] == "a/c" || p.names[j] == "a/b" ||
                            p.names[j] == "p/r" || p.names[j] == "q/r")) {
      why = " (the paper's domain " +
            std::string(p.model == FamilyMember::kOhira ? "p, q < r" : "a <= b <= c") +
            "; the data would like to leave it)";
    } else if (side == "lower" && (p.names[j].rfind("ks", 0) == 0)) {
      why = " (no specular term: the lobe shape is then undetermined)";
    } else if (side == "lower" && (p.names[j].rfind("kd", 0) == 0)) {
      why = " (no diffuse term)";
    }
    result.warnings.push_back("bound active at the solution: " + p.names[j] + " = " +
                              format_sig(bound) + why);
  }
  if (member_has_lobe(options.model)) {
    // The samples that carry the lobe's shape are those on its shoulder, between 20 % and
    // 80 % of its peak 2 s3: samples at the very peak only tell its height, samples far
    // outside only its tails.
    const ModelParams& mp = result.params;
    const double cp = std::cos(mp.psi), sp = std::sin(mp.psi);
    std::size_t shoulder = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
      if (rd.weight[0][i] == 0.0) continue;
      const double lobe = lobe_value(mp.lobe, data.light(i), data.view(i), data.half(i), mp.s1,
                                     mp.s2, mp.s3, cp, sp);
      if (lobe >= 0.4 * mp.s3 && lobe <= 1.6 * mp.s3) ++shoulder;
    }
    const std::size_t needed = std::max<std::size_t>(10, 2 * k);
    if (shoulder < needed) {
      const bool ohira = options.model == FamilyMember::kOhira;
      result.warnings.push_back(
          "the lobe is narrower than the sampling: only " + std::to_string(shoulder) +
          " samples lie on the fitted lobe's shoulder (20-80 % of its peak; half-widths about " +
          format_sig(std::atan(mp.s1 / mp.s3) * kRadToDeg, 3) + " and " +
          format_sig(std::atan(mp.s2 / mp.s3) * kRadToDeg, 3) + " deg " +
          (ohira ? "around the mirror direction" : "in the half vector") +
          "), so the lobe's width is not reliably determined; sample more finely near the "
          "specular peak");
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace anisofit
