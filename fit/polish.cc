#include "fit/polish.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <utility>

#include "core/angles.h"
#include "fit/batch_cost.h"
#include "fit/solver_log.h"
#include "fit/uncertainty.h"

namespace anisofit {
namespace {

// Blocks of about an eighth of the samples (2048 to 32768 each): enough for the threads to
// share, and the same whatever the thread count, so that the result does not depend on it.
std::vector<std::pair<std::size_t, std::size_t>> batches(std::size_t n) {
  const std::size_t target = std::clamp<std::size_t>(n / 8 + 1, 2048, 32768);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t b = 0; b < n; b += target) out.emplace_back(b, std::min(n, b + target));
  return out;
}

// One residual block over every batch, its batches summed in order on the fit's threads (so
// the same whatever their number: fit/batch_cost.h).
void add_blocks(ceres::Problem* problem, const ResidualData& rd, const Parametrization& p,
                double* y, int threads) {
  problem->AddResidualBlock(new BatchCost(&rd, &p, batches(rd.data->size()), threads), nullptr, y);
}

}  // namespace

int thread_count(const FitOptions& o) {
  if (o.threads > 0) return o.threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

bool needs_meat(const Dataset& data, const FitOptions& options) {
  if (options.essentials_only) return false;
  return !data.has_sigma || options.loss.kind != LossSpec::Kind::kNone;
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

ceres::Solver::Options polish_solver_options(const FitOptions& options) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = thread_count(options);
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-13;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  // With bounds, Ceres 2.1 follows each trust-region step by a projected line search that
  // costs a Jacobian pass; the trust region alone already controls the step.
  so.max_num_line_search_step_size_iterations = 0;
  return so;
}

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
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  add_blocks(&problem, rd, p, y.data(), thread_count(options));
  for (int j = 0; j < p.n(); ++j) {
    if (std::isfinite(p.lower[j])) problem.SetParameterLowerBound(y.data(), j, p.lower[j]);
    if (std::isfinite(p.upper[j])) problem.SetParameterUpperBound(y.data(), j, p.upper[j]);
  }
  ceres::Solver::Options so = polish_solver_options(options);
  StopWhenAsked stop(options.interrupted);
  if (options.interrupted) so.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  quiet_solver_log();
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::USER_FAILURE) throw Interrupted();
  Polish out;
  out.y = y;
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // without iteration 0
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.failed = summary.termination_type == ceres::FAILURE;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  if (out.failed) out.termination += ": " + solver_failure_text(summary.message);
  return out;
}

namespace {

// A Newton step relative to its variable (or to kStepSizeFloor for a variable near 0): within
// rounding below kStepAtRounding (converged on exact data), and negligible below
// kStepNegligible (no step lowers the cost: at the minimum to the cost's own rounding).
constexpr double kStepSizeFloor = 1e-3;
constexpr double kStepAtRounding = 1e-14;
constexpr double kStepNegligible = 1e-8;

bool finite(const Accumulation& acc) {
  return std::isfinite(acc.rtr) && acc.jtj.allFinite() && acc.jtr.allFinite();
}

}  // namespace

bool gauss_newton_finish(const ResidualData& rd, const Parametrization& p,
                         const std::vector<double>& y0, const FitOptions& options, bool with_meat,
                         Polish* out) {
  const int k = p.n();
  const int threads = thread_count(options);
  const double dof = std::max(static_cast<double>(rd.n_used) - k, 1.0);
  std::vector<double> y = y0;
  // Every pass accumulates the meat when it is asked for, so that the pass at the solution
  // (the last accepted step: a converged step is not taken) needs no repeat.
  Accumulation acc;
  accumulate_all(rd, p, y.data(), true, with_meat, threads, &acc);
  if (!finite(acc)) return false;
  bool converged = false;
  int steps = 0;
  for (; steps <= kNewtonSteps && !converged; ++steps) {
    stop_if_asked(options.interrupted);
    // A variable at a bound that the gradient pushes outwards stays there (its step is 0):
    // at a bound as the result reports it (bound_sides, kAtBoundTolerance).
    const std::vector<int> sides = bound_sides(p, y);
    std::vector<int> moving;
    for (int j = 0; j < k; ++j) {
      if (sides[j] < 0 && acc.jtr[j] > 0.0) continue;
      if (sides[j] > 0 && acc.jtr[j] < 0.0) continue;
      moving.push_back(j);
    }
    const int m = static_cast<int>(moving.size());
    if (m == 0) {
      converged = true;
      break;
    }
    Eigen::MatrixXd h(m, m);
    Eigen::VectorXd g(m);
    for (int a = 0; a < m; ++a) {
      g[a] = acc.jtr[moving[a]];
      for (int b = 0; b < m; ++b) h(a, b) = acc.jtj(moving[a], moving[b]);
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(h);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Eigen::VectorXd d = ldlt.solve(-g);
    const Eigen::VectorXd h_inv = ldlt.solve(Eigen::MatrixXd::Identity(m, m)).diagonal();
    if (!d.allFinite() || !h_inv.allFinite() || (h_inv.array() <= 0.0).any()) return false;
    // Converged when each step is below kNewtonTolerance of its standard error (the noise
    // scale from the residuals), or within rounding of the variable (exact data).
    bool small = true, negligible = true;
    for (int a = 0; a < m; ++a) {
      const double yj = y[moving[a]];
      const double se = std::sqrt(h_inv[a] * acc.rtr / dof);
      const double size = std::max(std::fabs(yj), kStepSizeFloor);
      small = small && (std::fabs(d[a]) <= kNewtonTolerance * se ||
                        std::fabs(d[a]) <= kStepAtRounding * size);
      negligible = negligible && std::fabs(d[a]) <= kStepNegligible * size;
    }
    if (small) {
      converged = true;
      break;
    }
    // The step, halved until the cost does not rise, clamped into the box.
    std::vector<double> trial(y);
    Accumulation next;
    bool lowered = false;
    double t = 1.0;
    for (int halving = 0; halving < 30 && !lowered; ++halving, t *= 0.5) {
      trial = y;
      for (int a = 0; a < m; ++a) {
        const int j = moving[a];
        trial[j] = std::clamp(y[j] + t * d[a], p.lower[j], p.upper[j]);
      }
      accumulate_all(rd, p, trial.data(), true, with_meat, threads, &next);
      lowered = finite(next) && next.rtr <= acc.rtr;
    }
    if (!lowered) {
      if (!negligible) return false;
      converged = true;  // at the minimum to rounding: no step lowers the cost
      break;
    }
    y = std::move(trial);
    acc = std::move(next);
  }
  if (!converged) return false;
  if (with_meat && !acc.meat.allFinite()) return false;
  out->y = std::move(y);
  out->cost = 0.5 * acc.rtr;
  out->iterations = steps;
  out->converged = true;
  out->failed = false;
  out->termination = "CONVERGENCE";
  out->has_accumulation = true;
  out->accumulation = std::move(acc);
  return true;
}

Polish polish_starts(const Dataset& data, const ResidualData& rd, const Parametrization& p,
                     const std::vector<Start>& starts_in, const FitOptions& options,
                     const ceres::LossFunction* loss, bool near_solution) {
  std::vector<Start> starts = starts_in;
  if (near_solution && starts.size() == 1) {
    Polish finished;
    if (gauss_newton_finish(rd, p, starts[0].y, options, needs_meat(data, options), &finished)) {
      return finished;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t m = std::max<std::size_t>(options.polish_subsample, 64);
  if (data.size() > 2 * m) {
    const Dataset sub = data.subset(subsample_indices(data.size(), m));
    ResidualData rd_sub =
        make_residual_data(sub, options.model, options.residual, loss, nullptr, rd.intensity_scale);
    rd_sub.censor = rd.censor;
    std::vector<double> best_y;
    double best = std::numeric_limits<double>::infinity();
    for (const Start& s : starts) {
      const Polish pol = polish(rd_sub, p, s.y, options);
      if (pol.cost < best) best = pol.cost, best_y = pol.y;
    }
    if (!best_y.empty()) {
      const double subsample_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Polish finished;
      const bool meat = needs_meat(data, options);
      if (gauss_newton_finish(rd, p, best_y, options, meat, &finished)) {
        finished.subsample_seconds = subsample_seconds;
        return finished;
      }
      starts = {{0.0, best_y}};
    }
  }
  Polish winner;
  winner.cost = std::numeric_limits<double>::infinity();
  for (const Start& s : starts) {
    Polish pol = polish(rd, p, s.y, options);
    if (pol.cost < winner.cost || winner.y.empty()) winner = std::move(pol);
  }
  // Levenberg-Marquardt's projected steps can stop short where a bound is active; the
  // Gauss-Newton finish holds the bound variables and goes on with the others.
  Polish finished;
  const bool meat = needs_meat(data, options);
  if (!winner.failed && std::isfinite(winner.cost) &&
      gauss_newton_finish(rd, p, winner.y, options, meat, &finished) &&
      finished.cost <= winner.cost) {
    finished.iterations += winner.iterations;
    return finished;
  }
  return winner;
}

Optimality first_order_check(const Parametrization& p, const std::vector<double>& y,
                             const Accumulation& acc, std::size_t n_used) {
  const int k = p.n();
  Optimality out;
  if (k == 0) return out;
  const std::vector<int> side = bound_sides(p, y);
  // Held: at a bound with the descent direction -g pointing outwards.
  std::vector<bool> held(k, false);
  for (int j = 0; j < k; ++j) {
    held[j] = (side[j] < 0 && acc.jtr[j] >= 0.0) || (side[j] > 0 && acc.jtr[j] <= 0.0);
  }
  // The rounding level of r^T r: the residuals of an exact fit are ~1e-16 of the model's
  // terms, whose squares sum to about sum_j jtj_jj y_j^2 (the linear coefficients' columns).
  double terms = 0.0;
  for (int j = 0; j < k; ++j) terms += acc.jtj(j, j) * y[j] * y[j];
  const double dof = std::max(static_cast<double>(n_used) - k, 1.0);
  const double variance = std::max(acc.rtr / dof, 1e-20 * terms / std::max<double>(n_used, 1));
  for (int round = 0; round <= k; ++round) {
    std::vector<int> moving;
    for (int j = 0; j < k; ++j) {
      if (!held[j]) moving.push_back(j);
    }
    const int m = static_cast<int>(moving.size());
    if (m == 0) break;
    Eigen::MatrixXd h(m, m);
    Eigen::VectorXd g(m);
    for (int a = 0; a < m; ++a) {
      g[a] = acc.jtr[moving[a]];
      for (int b = 0; b < m; ++b) h(a, b) = acc.jtj(moving[a], moving[b]);
    }
    // The pseudo-inverse in correlation scaling: a direction the data do not determine (the
    // rank check reports it) neither moves nor counts.
    bool finite_ok = false;
    const Eigen::MatrixXd h_inv = covariance_from_normal(h, &finite_ok);
    if (!finite_ok || !g.allFinite()) {
      out.ok = false, out.decrement = std::numeric_limits<double>::infinity();
      return out;
    }
    const Eigen::VectorXd d = -(h_inv * g);
    // A variable at its bound that the step would push through it is held, and the rest
    // solved again.
    bool changed = false;
    for (int a = 0; a < m; ++a) {
      const int j = moving[a];
      if ((side[j] < 0 && d[a] < 0.0) || (side[j] > 0 && d[a] > 0.0))
        held[j] = true, changed = true;
    }
    if (changed) continue;
    // A variance of 0 means r = 0 (and so g = 0): the cost is at its least, 0.
    out.decrement = variance > 0.0 ? std::max(-g.dot(d), 0.0) / variance : 0.0;
    break;
  }
  out.ok = out.decrement <= kOptimalityTolerance;
  return out;
}

std::vector<double> canonical_form(const Parametrization& p, const std::vector<double>& y) {
  std::vector<double> x(num_full_params(p.channels));
  p.to_full(y.data(), x.data());
  if (p.i_psi >= 0) {
    if (p.model == FamilyMember::kTakagi && x[kIndexS1] > x[kIndexS2]) {
      std::swap(x[kIndexS1], x[kIndexS2]);
      x[kIndexPsi] += 0.5 * kPi;
    }
    x[kIndexPsi] = wrap_psi(x[kIndexPsi]);
  }
  return p.from_full(x.data());
}

}  // namespace anisofit
