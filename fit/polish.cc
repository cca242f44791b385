#include "fit/polish.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>
#include <utility>

#include "core/angles.h"
#include "fit/batch_cost.h"

namespace anisofit {
namespace {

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

}  // namespace

int thread_count(const FitOptions& o) {
  if (o.threads > 0) return o.threads;
  return std::max(1u, std::thread::hardware_concurrency());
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
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::USER_FAILURE) throw Interrupted();
  Polish out;
  out.y = y;
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;  // without iteration 0
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.failed = summary.termination_type == ceres::FAILURE;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  if (out.failed) out.termination += ": " + summary.message;
  return out;
}

Polish polish_starts(const Dataset& data, const ResidualData& rd, const Parametrization& p,
                     const std::vector<Start>& starts_in, const FitOptions& options,
                     const ceres::LossFunction* loss) {
  std::vector<Start> starts = starts_in;
  if (data.size() > 2 * kPolishSubsample) {
    const Dataset sub = data.subset(subsample_indices(data.size(), kPolishSubsample));
    const ResidualData rd_sub =
        make_residual_data(sub, options.model, options.residual, loss, nullptr, rd.intensity_scale);
    std::vector<double> best_y;
    double best = std::numeric_limits<double>::infinity();
    for (const Start& s : starts) {
      const Polish pol = polish(rd_sub, p, s.y, options);
      if (pol.cost < best) best = pol.cost, best_y = pol.y;
    }
    if (!best_y.empty()) starts = {{0.0, best_y}};
  }
  Polish winner;
  winner.cost = std::numeric_limits<double>::infinity();
  for (const Start& s : starts) {
    Polish pol = polish(rd, p, s.y, options);
    if (pol.cost < winner.cost || winner.y.empty()) winner = std::move(pol);
  }
  return winner;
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
