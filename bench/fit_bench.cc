// Speed and accuracy of the production fitter against the textbook Ceres formulation.
//
// Data: model T, a = 0.08, b = 0.3, c = 1, ks = 1, kd = 0.2, psi = 0 (held), random-hemisphere
// design (samples/synthetic.h) with 5% extra same-side grazing samples, 1% relative Gaussian noise,
// no sigma recorded (so both fits minimise the same unweighted linear intensity residuals).
//
// Contenders, run on the same data in the same process, interleaved repeat by repeat so that
// load on the shared machine hits all of them alike; each time is the median of the repeats:
//   production total   anisofit::fit() with default options: grid start by variable
//                      projection, subsample polish, full polish, covariance, diagnostics.
//   production, same   anisofit::fit() with --init a=0.2 b=0.2 (ks, kd solved linearly):
//   start              skips the grid and the subsample polish, still does covariance and
//                      diagnostics.
//   batched polish     the full-data polish alone from that same start: one Ceres problem of
//                      batched residual blocks exactly as fit/solver.cc builds it (BatchCost,
//                      same options), rebuilt here from fit/problem.h because solver.cc keeps
//                      it private. Its parameters are checked against fit() with that --init.
//   textbook           one ceres::AutoDiffCostFunction per sample on brdf/takagi.h with Jets,
//                      parameters (a, b, ks, kd), c = 1 held, bounds a, b in [1e-4, 1],
//                      ks, kd >= 0, the same start, Ceres default tolerances, at most 200
//                      iterations (the production default), the same thread count. DENSE_QR
//                      and DENSE_NORMAL_CHOLESKY are both tried on the first repeat and the
//                      faster one is kept. Its time includes building and freeing the
//                      problem (a million cost-function objects is part of the approach).
//   prototype          fit() rebuilt with the speedups that --profile measures (no projected
//                      line search, a pass specialised to this case, Gauss-Newton full polish,
//                      covariance from its last pass, one-pass diagnostics): same grid, same
//                      subsample, same decisions. Not what the library does today.
// Error: max over a/c, b/c, ks*c of |fitted / true - 1|.
//
// Usage: fit_bench [--sizes 10000,100000,1000000] [--repeats 3] [--seed 1] [--threads N]
//                  [--chart docs/figures/speed_accuracy.png] [--chart-time cpu|wall]
//                  [--profile] [--production-only]
//   --chart-time       x axis of the chart: process CPU time of all threads (default; steady
//                      on a shared machine) or wall time (what a user waits, on an idle machine).
//   --profile          phase breakdown of fit() at the largest size, rebuilt stage by stage
//                      from the public fit/ API, and prototypes of faster stages.
//   --production-only  only fit() with default options (for perf record).
// Numbers are printed, never asserted.
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "brdf/params.h"
#include "brdf/takagi.h"
#include "core/error.h"
#include "core/format.h"
#include "core/parallel.h"
#include "fit/batch_cost.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "io/atomic_file.h"
#include "report/charts.h"
#include "samples/dataset.h"
#include "samples/regions.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

// ---------------------------------------------------------------------------------------------
// Truth, data, error.

constexpr double kTrueA = 0.08, kTrueB = 0.3, kTrueC = 1.0, kTrueKs = 1.0, kTrueKd = 0.2;
constexpr double kStartShape = 0.2;      // a = b = 0.2 for the shared start
constexpr double kUsableCosine = 1e-12;  // fit/problem.cc leaves out cos theta_i <= this
constexpr double kRatioLower = kRatioLowerBound;

ModelParams truth() {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.channels = 1;
  p.s1 = kTrueA, p.s2 = kTrueB, p.s3 = kTrueC, p.psi = 0.0;
  p.ks = {kTrueKs, kTrueKs, kTrueKs};
  p.kd = {kTrueKd, kTrueKd, kTrueKd};
  p.ka = {0.0, 0.0, 0.0};
  return p;
}

Dataset make_data(std::size_t n, std::uint64_t seed) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.grazing = n / 20;
  design.count = n - design.grazing;
  Noise noise;
  noise.relative = 0.01;
  return synthesize(truth(), design, noise, seed);
}

// Max relative error of the gauge-invariant quantities.
double invariant_error(double a, double b, double c, double ks) {
  const double e1 = std::fabs((a / c) / (kTrueA / kTrueC) - 1.0);
  const double e2 = std::fabs((b / c) / (kTrueB / kTrueC) - 1.0);
  const double e3 = std::fabs((ks * c) / (kTrueKs * kTrueC) - 1.0);
  return std::max({e1, e2, e3});
}
double invariant_error(const ModelParams& p) { return invariant_error(p.s1, p.s2, p.s3, p.ks[0]); }

// ---------------------------------------------------------------------------------------------
// Timing.

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <typename F>
double time_of(F&& f) {
  const auto t0 = Clock::now();
  f();
  return since(t0);
}

// CPU seconds used by every thread of this process so far.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Wall time and process CPU time of f. On a loaded machine the wall time of a threaded stage
// grows with the load while its CPU time stays close to the work done.
struct Timing {
  double wall = 0.0, cpu = 0.0;
};

template <typename F>
Timing timed(F&& f) {
  const double c0 = process_cpu_seconds();
  const auto t0 = Clock::now();
  f();
  return {since(t0), process_cpu_seconds() - c0};
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string sci(double v, int digits = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", digits, v);
  return buf;
}

std::string ms(double seconds) {
  const double m = seconds * 1e3;
  return fixed(m, m < 10 ? 2 : (m < 100 ? 1 : 0));
}

// Runs f(begin, end, slot) over [0, n) split into `threads` contiguous ranges.
template <typename F>
void parallel_ranges(std::size_t n, int threads, F&& f) {
  const int t = std::max(1, threads);
  parallel_for(t, t, [&](int s) { f(s * n / t, (s + 1) * n / t, s); });
}

// ---------------------------------------------------------------------------------------------
// The shared start: a = b = 0.2, c = 1, (ks, kd) by non-negative least squares on every usable
// sample (unit weights), the same linear solve fit() does for --init values.

struct LinearFit {
  double ks = 0.0, kd = 0.0, cost = 0.0;
};

// min |ks lobe + kd cos_i - target|^2 over ks, kd >= 0, by the four active sets.
LinearFit linear_ks_kd(const std::vector<double>& lobe, const std::vector<double>& cos_i,
                       std::span<const double> target, std::span<const double> weight) {
  double ll = 0, lc = 0, cc = 0, lt = 0, ct = 0, tt = 0;
  for (std::size_t i = 0; i < lobe.size(); ++i) {
    const double w2 = weight[i] * weight[i];
    if (w2 == 0.0) continue;
    ll += w2 * lobe[i] * lobe[i], lc += w2 * lobe[i] * cos_i[i], cc += w2 * cos_i[i] * cos_i[i];
    lt += w2 * lobe[i] * target[i], ct += w2 * cos_i[i] * target[i],
        tt += w2 * target[i] * target[i];
  }
  auto cost = [&](double ks, double kd) {
    return tt - 2 * (ks * lt + kd * ct) + ks * ks * ll + 2 * ks * kd * lc + kd * kd * cc;
  };
  LinearFit best{0.0, 0.0, tt};
  auto consider = [&](double ks, double kd) {
    if (!(ks >= 0.0 && kd >= 0.0)) return;
    const double c = cost(ks, kd);
    if (c < best.cost) best = {ks, kd, c};
  };
  const double det = ll * cc - lc * lc;
  if (det > 0.0) consider((lt * cc - ct * lc) / det, (ct * ll - lt * lc) / det);
  if (ll > 0.0) consider(lt / ll, 0.0);
  if (cc > 0.0) consider(0.0, ct / cc);
  best.cost = 0.5 * std::max(best.cost, 0.0);
  return best;
}

std::vector<double> lobes(const Dataset& d, double a, double b, double c) {
  std::vector<double> out(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    out[i] = takagi_lobe(d.half(i), a, b, c, 1.0, 0.0);
  }
  return out;
}

struct StartPoint {
  double a, b, ks, kd;
};

StartPoint shared_start(const Dataset& d) {
  const ResidualData rd =
      make_residual_data(d, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
  const LinearFit lin =
      linear_ks_kd(lobes(d, kStartShape, kStartShape, 1.0), d.lz, rd.target[0], rd.weight[0]);
  return {kStartShape, kStartShape, lin.ks, lin.kd};
}

FitOptions same_start_options(int threads) {
  FitOptions o;
  o.threads = threads;
  apply_init("a=" + fixed(kStartShape, 3), FamilyMember::kTakagi, &o);
  apply_init("b=" + fixed(kStartShape, 3), FamilyMember::kTakagi, &o);
  return o;
}

// ---------------------------------------------------------------------------------------------
// The textbook formulation: one autodiff residual block per sample.

struct SampleResidual {
  double hx, hy, hz, cos_i, intensity;

  // x = (a, b, ks, kd), c = 1 held, psi = 0 held.
  template <typename T>
  bool operator()(const T* const x, T* residual) const {
    const Vec3<T> h{T(hx), T(hy), T(hz)};
    const T lobe = takagi_lobe(h, x[0], x[1], T(1.0), T(1.0), T(0.0));
    residual[0] = x[3] * T(cos_i) + x[2] * lobe - T(intensity);
    return true;
  }
};

struct TextbookRun {
  double seconds = 0.0;        // build + solve + free
  double solve_seconds = 0.0;  // ceres::Solve alone
  std::array<double, 4> x{};
  int iterations = 0;
  std::string termination;
};

TextbookRun textbook_fit(const Dataset& d, const StartPoint& s, ceres::LinearSolverType solver,
                         int threads) {
  TextbookRun run;
  const auto t0 = Clock::now();
  run.x = {s.a, s.b, s.ks, s.kd};
  {
    ceres::Problem problem;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!(d.lz[i] > kUsableCosine)) continue;
      auto* cost = new ceres::AutoDiffCostFunction<SampleResidual, 1, 4>(
          new SampleResidual{d.hx[i], d.hy[i], d.hz[i], d.lz[i], d.intensity(i, 0)});
      problem.AddResidualBlock(cost, nullptr, run.x.data());
    }
    for (int j : {0, 1}) {
      problem.SetParameterLowerBound(run.x.data(), j, kRatioLower);
      problem.SetParameterUpperBound(run.x.data(), j, 1.0);
    }
    for (int j : {2, 3}) problem.SetParameterLowerBound(run.x.data(), j, 0.0);
    ceres::Solver::Options so;
    so.linear_solver_type = solver;
    so.num_threads = threads;
    so.max_num_iterations = 200;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    run.solve_seconds = time_of([&] { ceres::Solve(so, &problem, &summary); });
    run.iterations = static_cast<int>(summary.iterations.size());
    run.termination = ceres::TerminationTypeToString(summary.termination_type);
  }
  run.seconds = since(t0);
  return run;
}

double textbook_error(const TextbookRun& r) { return invariant_error(r.x[0], r.x[1], 1.0, r.x[2]); }

// ---------------------------------------------------------------------------------------------
// The batched polish of fit/solver.cc, rebuilt from fit/problem.h: each block reduces its
// samples to k + 1 residuals with the same cost, gradient and Gauss-Newton model.

// The fitter's own batched block (fit/batch_cost.h).
using BatchBlock = BatchCost;

// A specialised pass for the common case (takagi, psi held, ordered shape y = (b/c, a/b, ks,
// kd), gauge c held, one channel, linear residuals, no loss): the same J^T J, J^T r, r^T r and
// meat as accumulate(), with fixed sizes, the reciprocals of the semi-axes taken once and one
// division per sample, over `threads` contiguous ranges.
struct Normal4 {
  Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero(), meat = Eigen::Matrix4d::Zero();
  Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
  double rtr = 0.0;
};

bool fast_pass_applies(const ResidualData& rd, const Parametrization& p) {
  return p.mode == ShapeMode::kOrdered && p.i_scale < 0 && p.i_psi < 0 && rd.channels == 1 &&
         rd.space == ResidualSpace::kLinear && rd.loss == nullptr && p.i_ka[0] < 0 && p.n() == 4;
}

Normal4 fast_pass(const ResidualData& rd, const Parametrization& p, const double* y,
                  std::size_t begin, std::size_t end, bool with_meat) {
  const Dataset& d = *rd.data;
  const double s = p.gauge.value;
  const double b = s * y[0], a = s * y[0] * y[1], c = s, ks = y[2], kd = y[3];
  const double ia = 1.0 / a, ib = 1.0 / b, ic = 1.0 / c;
  const double cp = std::cos(p.fixed_psi), sp = std::sin(p.fixed_psi);
  // d lobe / d y0 = d_a s y1 + d_b s, d lobe / d y1 = d_a s y0.
  const double ga0 = s * y[1], gb0 = s, ga1 = s * y[0];
  const double* w = rd.weight[0].data();
  const double* t = rd.target[0].data();
  double j00 = 0, j01 = 0, j02 = 0, j03 = 0, j11 = 0, j12 = 0, j13 = 0, j22 = 0, j23 = 0, j33 = 0;
  double g0 = 0, g1 = 0, g2 = 0, g3 = 0, rr = 0;
  Eigen::Matrix4d meat = Eigen::Matrix4d::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    const double wi = w[i];
    if (wi == 0.0) continue;
    const double hu = d.hx[i] * cp + d.hy[i] * sp, hv = -d.hx[i] * sp + d.hy[i] * cp, hw = d.hz[i];
    double lobe = 0.0, dl0 = 0.0, dl1 = 0.0;
    if (hw > 0.0) {
      const double q1 = hu * ia, q2 = hv * ib, q3 = hw * ic;
      const double inv = 1.0 / (q1 * q1 + q2 * q2 + q3 * q3);
      lobe = 2.0 * q3 * inv;
      const double k = 4.0 * q3 * inv * inv;
      const double da = k * q1 * q1 * ia, db = k * q2 * q2 * ib;
      dl0 = da * ga0 + db * gb0;
      dl1 = da * ga1;
    }
    const double cos_i = d.lz[i] > 0.0 ? d.lz[i] : 0.0;
    const double r = wi * (kd * cos_i + ks * lobe - t[i]);
    const double r0 = wi * ks * dl0, r1 = wi * ks * dl1, r2 = wi * lobe, r3 = wi * cos_i;
    j00 += r0 * r0, j01 += r0 * r1, j02 += r0 * r2, j03 += r0 * r3;
    j11 += r1 * r1, j12 += r1 * r2, j13 += r1 * r3;
    j22 += r2 * r2, j23 += r2 * r3, j33 += r3 * r3;
    g0 += r0 * r, g1 += r1 * r, g2 += r2 * r, g3 += r3 * r, rr += r * r;
    if (with_meat) {
      const Eigen::Vector4d row(r0 * r, r1 * r, r2 * r, r3 * r);
      meat.noalias() += row * row.transpose();
    }
  }
  Normal4 out;
  out.jtj << j00, j01, j02, j03, j01, j11, j12, j13, j02, j12, j22, j23, j03, j13, j23, j33;
  out.jtr << g0, g1, g2, g3;
  out.rtr = rr;
  out.meat = meat;
  return out;
}

Normal4 fast_pass_parallel(const ResidualData& rd, const Parametrization& p, const double* y,
                           int threads, bool with_meat) {
  std::vector<Normal4> parts(std::max(1, threads));
  parallel_ranges(rd.data->size(), threads, [&](std::size_t b, std::size_t e, int slot) {
    parts[slot] = fast_pass(rd, p, y, b, e, with_meat);
  });
  Normal4 total;
  for (const Normal4& n : parts) {
    total.jtj += n.jtj, total.jtr += n.jtr, total.meat += n.meat, total.rtr += n.rtr;
  }
  return total;
}

// The batched block with the specialised pass inside (same square-root form).
class FastBatchBlock final : public ceres::CostFunction {
 public:
  FastBatchBlock(const ResidualData* rd, const Parametrization* p, std::size_t begin,
                 std::size_t end)
      : rd_(rd), p_(p), begin_(begin), end_(end) {
    set_num_residuals(5);
    mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Normal4 n = fast_pass(*rd_, *p_, parameters[0], begin_, end_, false);
    if (!std::isfinite(n.rtr)) return false;
    std::fill(residuals, residuals + 5, 0.0);
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      residuals[4] = std::sqrt(n.rtr);
      return true;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(n.jtj);
    const Eigen::Vector4d vtr = es.eigenvectors().transpose() * n.jtr;
    const double tiny = std::max(es.eigenvalues().maxCoeff(), 0.0) * 1e-15 + 1e-300;
    Eigen::Map<Eigen::Matrix<double, 5, 4, Eigen::RowMajor>> jac(jacobians[0]);
    jac.setZero();
    double explained = 0.0;
    for (int i = 0; i < 4; ++i) {
      if (es.eigenvalues()[i] <= tiny) continue;
      const double root = std::sqrt(es.eigenvalues()[i]);
      jac.row(i) = root * es.eigenvectors().col(i).transpose();
      residuals[i] = vtr[i] / root;
      explained += residuals[i] * residuals[i];
    }
    residuals[4] = std::sqrt(std::max(n.rtr - explained, 0.0));
    return true;
  }

 private:
  const ResidualData* rd_;
  const Parametrization* p_;
  std::size_t begin_, end_;
};

void add_batches(ceres::Problem* problem, const ResidualData& rd, const Parametrization& p,
                 double* y, int threads, bool specialised = false) {
  const std::size_t n = rd.data->size();
  const std::size_t size = std::clamp<std::size_t>(n / (4 * threads) + 1, 2048, 32768);
  for (std::size_t b = 0; b < n; b += size) {
    const std::size_t e = std::min(n, b + size);
    ceres::CostFunction* cost =
        specialised ? static_cast<ceres::CostFunction*>(new FastBatchBlock(&rd, &p, b, e))
                    : new BatchBlock(&rd, &p, b, e);
    problem->AddResidualBlock(cost, nullptr, y);
  }
}

// fit/solver.cc's settings by default; the others are the prototypes measured by --profile.
struct PolishSettings {
  double function = 1e-15, gradient = 1e-16, parameter = 1e-13;
  // Ceres runs a projected Armijo line search after every trust-region step of a problem with
  // bounds (one more cost-and-gradient pass per iteration); 0 line-search iterations turns it off.
  bool line_search = true;
  bool specialised = false;  // blocks use fast_pass() instead of accumulate()
};

struct PolishRun {
  std::vector<double> y;
  double cost = 0.0;
  int iterations = 0;
  int jacobian_evaluations = 0, residual_evaluations = 0;
  double seconds = 0.0;
};

PolishRun batched_polish(const ResidualData& rd, const Parametrization& p, std::vector<double> y,
                         int threads, const PolishSettings& tol = {}) {
  PolishRun run;
  const auto t0 = Clock::now();
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  add_batches(&problem, rd, p, y.data(), threads, tol.specialised);
  for (int j = 0; j < p.n(); ++j) {
    if (std::isfinite(p.lower[j])) problem.SetParameterLowerBound(y.data(), j, p.lower[j]);
    if (std::isfinite(p.upper[j])) problem.SetParameterUpperBound(y.data(), j, p.upper[j]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = threads;
  so.max_num_iterations = 200;
  if (!tol.line_search) so.max_num_line_search_step_size_iterations = 0;
  so.function_tolerance = tol.function;
  so.gradient_tolerance = tol.gradient;
  so.parameter_tolerance = tol.parameter;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  run.y = y;
  run.cost = summary.final_cost;
  run.iterations = static_cast<int>(summary.iterations.size());
  run.jacobian_evaluations = summary.num_jacobian_evaluations;
  run.residual_evaluations = summary.num_residual_evaluations;
  run.seconds = since(t0);
  return run;
}

ModelParams params_of(const Parametrization& p, const std::vector<double>& y) {
  std::vector<double> x(num_full_params(p.channels));
  p.to_full(y.data(), x.data());
  return ModelParams::from_full_vector(p.lobe, p.channels, x.data());
}

std::vector<double> solver_variables(const Parametrization& p, const StartPoint& s) {
  ModelParams mp = truth();
  mp.s1 = s.a, mp.s2 = s.b, mp.s3 = 1.0, mp.ks[0] = s.ks, mp.kd[0] = s.kd;
  const std::vector<double> x = mp.full_vector();
  return p.from_full(x.data());
}

// ---------------------------------------------------------------------------------------------
// Phase breakdown of fit() with default options, stage by stage as fit/solver.cc runs them,
// and prototypes of faster stages.

constexpr std::size_t kGridSubsample = 4096;     // fit/solver.cc
constexpr std::size_t kPolishSubsample = 16384;  // fit/solver.cc
constexpr int kStarts = 4;                       // FitOptions::starts default

std::vector<std::size_t> evenly_spaced(std::size_t n, std::size_t m) {
  std::vector<std::size_t> idx;
  if (n <= m) {
    idx.resize(n);
    std::iota(idx.begin(), idx.end(), 0);
    return idx;
  }
  for (std::size_t k = 0; k < m; ++k) idx.push_back(k * n / m);
  return idx;
}

// The grid of fit/solver.cc for takagi with psi held: 9 log-spaced ratios in [0.012, 1],
// every pair r1 <= r2 (45 shapes), each scored at its best (ks, kd).
std::vector<std::vector<double>> grid_starts(const Dataset& data, const Parametrization& p) {
  const Dataset sub = data.subset(evenly_spaced(data.size(), kGridSubsample));
  const ResidualData rd =
      make_residual_data(sub, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
  std::vector<double> ratios;
  for (int i = 0; i < 9; ++i) ratios.push_back(0.012 * std::pow(1.0 / 0.012, i / 8.0));
  std::vector<std::pair<double, std::vector<double>>> scored;
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    for (std::size_t j = i; j < ratios.size(); ++j) {
      const LinearFit lin =
          linear_ks_kd(lobes(sub, ratios[i], ratios[j], 1.0), sub.lz, rd.target[0], rd.weight[0]);
      scored.push_back({lin.cost, solver_variables(p, {ratios[i], ratios[j], lin.ks, lin.kd})});
    }
  }
  std::sort(scored.begin(), scored.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::vector<double>> out;
  for (int s = 0; s < kStarts && s < static_cast<int>(scored.size()); ++s)
    out.push_back(scored[s].second);
  return out;
}

// Regions by dot products against cosines computed once (no atan2, fmod or degrees).
struct FastRegions {
  double cos_grazing = std::cos(kGrazingThetaDeg * kDegToRad);
  double cos_delta_phi = std::cos(kGrazingDeltaPhiDeg * kDegToRad);
  double cos_specular = std::cos(kSpecularConeDeg * kDegToRad);
  double cos_retro = std::cos(kRetroConeDeg * kDegToRad);

  Region operator()(const Dataset& d, std::size_t i) const {
    const double lz = d.lz[i], vz = d.vz[i];
    if (lz <= cos_grazing && vz <= cos_grazing) {
      const double horizontal = d.lx[i] * d.vx[i] + d.ly[i] * d.vy[i];
      const double norms = std::sqrt((1.0 - lz * lz) * (1.0 - vz * vz));
      if (horizontal >= cos_delta_phi * norms) return Region::kGrazingSameSide;
    }
    const double mirror = -d.lx[i] * d.vx[i] - d.ly[i] * d.vy[i] + lz * vz;
    if (mirror >= cos_specular) return Region::kSpecular;
    const double retro = d.lx[i] * d.vx[i] + d.ly[i] * d.vy[i] + lz * vz;
    if (retro >= cos_retro) return Region::kRetro;
    return Region::kOther;
  }
};

struct Diagnostics {
  std::array<double, kNumRegions> se{}, sd{};
  std::array<std::size_t, kNumRegions> count{};
  double se_all = 0.0;
  std::size_t shoulder = 0;  // samples where the lobe is within 20-80 % of its peak 2 s3
};

// What fit() computes after the covariance (region errors, rmse, shoulder count), as
// fit/solver.cc does it: predict(), classify_sample(), then a lobe pass.
Diagnostics diagnostics_as_fit(const Dataset& data, const ResidualData& rd, const ModelParams& mp) {
  Diagnostics g;
  const auto model_i = predict(data, FamilyMember::kTakagi, mp);
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (rd.weight[0][i] == 0.0) continue;
    const int region = static_cast<int>(classify_sample(data, i));
    const double measured = data.intensity(i, 0);
    const double e = model_i[0][i] - measured;
    g.se[region] += e * e, g.sd[region] += measured * measured, g.se_all += e * e;
    ++g.count[region];
  }
  const double cp = std::cos(mp.psi), sp = std::sin(mp.psi);
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (rd.weight[0][i] == 0.0) continue;
    const double lobe =
        lobe_value(mp.lobe, data.light(i), data.view(i), data.half(i), mp.s1, mp.s2, mp.s3, cp, sp);
    g.shoulder += lobe >= 0.4 * mp.s3 && lobe <= 1.6 * mp.s3;
  }
  return g;
}

// The same numbers in one pass over the data per thread: the lobe from the stored half vector
// (computed once per sample, not twice), regions by FastRegions.
Diagnostics diagnostics_fused(const Dataset& data, const ResidualData& rd, const ModelParams& mp,
                              int threads) {
  std::vector<Diagnostics> parts(std::max(1, threads));
  const FastRegions regions;
  const double cp = std::cos(mp.psi), sp = std::sin(mp.psi);
  parallel_ranges(data.size(), threads, [&](std::size_t b, std::size_t e, int slot) {
    Diagnostics& g = parts[slot];
    for (std::size_t i = b; i < e; ++i) {
      if (rd.weight[0][i] == 0.0) continue;
      const double lobe = takagi_lobe(data.half(i), mp.s1, mp.s2, mp.s3, cp, sp);
      const double cos_i = data.lz[i] > 0.0 ? data.lz[i] : 0.0;
      const double model = mp.ka[0] + mp.kd[0] * cos_i + mp.ks[0] * lobe;
      const double measured = data.intensity(i, 0);
      const double err = model - measured;
      const int region = static_cast<int>(regions(data, i));
      g.se[region] += err * err, g.sd[region] += measured * measured, g.se_all += err * err;
      ++g.count[region];
      g.shoulder += lobe >= 0.4 * mp.s3 && lobe <= 1.6 * mp.s3;
    }
  });
  Diagnostics total;
  for (const Diagnostics& g : parts) {
    for (int r = 0; r < kNumRegions; ++r) {
      total.se[r] += g.se[r], total.sd[r] += g.sd[r], total.count[r] += g.count[r];
    }
    total.se_all += g.se_all, total.shoulder += g.shoulder;
  }
  return total;
}

// The final Jacobian products (J^T J, J^T r, meat) split over threads.
Accumulation accumulate_parallel(const ResidualData& rd, const Parametrization& p, const double* y,
                                 int threads) {
  std::vector<Accumulation> parts(std::max(1, threads));
  parallel_ranges(rd.data->size(), threads, [&](std::size_t b, std::size_t e, int slot) {
    accumulate(rd, p, y, b, e, true, true, &parts[slot]);
  });
  Accumulation total = parts[0];
  for (std::size_t s = 1; s < parts.size(); ++s) {
    total.jtj += parts[s].jtj, total.jtr += parts[s].jtr, total.meat += parts[s].meat;
    total.rtr += parts[s].rtr;
  }
  return total;
}

// Covariance (J^T J)^+ from the accumulated normal matrix, by the same eigen decomposition the
// blocks use, with fit()'s reciprocal-condition cutoff.
Eigen::MatrixXd covariance_from_normal_matrix(const Eigen::MatrixXd& jtj) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(jtj);
  const double top = std::max(es.eigenvalues().maxCoeff(), 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(jtj.rows());
  for (int i = 0; i < jtj.rows(); ++i) {
    // DENSE_SVD's cutoff is on singular values of J: sigma_min / sigma_max >= 1e-14.
    if (es.eigenvalues()[i] > top * 1e-28) inv[i] = 1.0 / es.eigenvalues()[i];
  }
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

// The full polish as plain Gauss-Newton steps from the subsample solution: one pass per step,
// stopping when every step component is below 1e-3 of its standard error (a step that raises
// the cost is halved; the box is enforced by clamping). The last pass also returns the meat,
// so the covariance needs no further pass over the data.
struct NewtonRun {
  std::vector<double> y;
  Normal4 last;
  int passes = 0;
};

NewtonRun gauss_newton_polish(const ResidualData& rd, const Parametrization& p,
                              std::vector<double> y, int threads) {
  NewtonRun run;
  const double dof = std::max(static_cast<double>(rd.n_used) - p.n(), 1.0);
  Normal4 n = fast_pass_parallel(rd, p, y.data(), threads, true);
  ++run.passes;
  for (int step = 0; step < 20; ++step) {
    const Eigen::Vector4d delta = n.jtj.ldlt().solve(-n.jtr);
    const Eigen::Vector4d stderr_y = (n.jtj.inverse().diagonal() * (n.rtr / dof)).cwiseSqrt();
    std::vector<double> trial = y;
    if ((delta.cwiseAbs().array() <= 1e-3 * stderr_y.array()).all()) {
      // Converged: take the last step without another pass; the normal matrices of the previous
      // point differ from those at the result by terms of the order of that step.
      for (int j = 0; j < 4; ++j) trial[j] = std::clamp(y[j] + delta[j], p.lower[j], p.upper[j]);
      y = trial;
      break;
    }
    double scale = 1.0;
    Normal4 nt;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      for (int j = 0; j < 4; ++j)
        trial[j] = std::clamp(y[j] + scale * delta[j], p.lower[j], p.upper[j]);
      nt = fast_pass_parallel(rd, p, trial.data(), threads, true);
      ++run.passes;
      if (nt.rtr <= n.rtr) break;
    }
    y = trial, n = nt;
  }
  run.y = y;
  run.last = n;
  return run;
}

// fit() with every prototype below in place (same grid, same subsample, same decisions):
// subsample polish with specialised blocks and no line search, Gauss-Newton full polish,
// covariance and sandwich from its last pass, one-pass diagnostics.
struct ProposedRun {
  std::vector<double> y;
  Eigen::Matrix4d covariance;  // HC1 sandwich, as fit() reports without sigma
  Diagnostics diagnostics;
  int passes = 0;
};

ProposedRun proposed_fit(const Dataset& data, const Parametrization& p, int threads) {
  ProposedRun out;
  const ResidualData rd =
      make_residual_data(data, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
  const std::vector<std::vector<double>> starts = grid_starts(data, p);
  // As fit(): every start is polished on a subsample when the data is large, else on all data.
  std::vector<double> best_y = starts.front();
  PolishSettings fast;
  fast.line_search = false, fast.specialised = true;
  double best = std::numeric_limits<double>::infinity();
  if (data.size() > 2 * kPolishSubsample) {
    const Dataset sub = data.subset(evenly_spaced(data.size(), kPolishSubsample));
    const ResidualData rd_sub =
        make_residual_data(sub, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
    for (const auto& s : starts) {
      const PolishRun pol = batched_polish(rd_sub, p, s, threads, fast);
      if (pol.cost < best) best = pol.cost, best_y = pol.y;
    }
  } else {
    for (const auto& s : starts) {
      const PolishRun pol = batched_polish(rd, p, s, threads, fast);
      if (pol.cost < best) best = pol.cost, best_y = pol.y;
    }
  }
  const NewtonRun nr = gauss_newton_polish(rd, p, best_y, threads);
  out.y = nr.y;
  out.passes = nr.passes;
  const double n = static_cast<double>(rd.n_used);
  const Eigen::Matrix4d bread = covariance_from_normal_matrix(nr.last.jtj);
  out.covariance = bread * nr.last.meat * bread * (n / std::max(n - p.n(), 1.0));
  out.diagnostics = diagnostics_fused(data, rd, params_of(p, out.y), threads);
  return out;
}

struct Phase {
  std::vector<double> wall, cpu;
};

void profile(std::size_t n, std::uint64_t seed, int repeats, int threads) {
  std::fprintf(stderr, "[profile, %zu samples] synthesising...\n", n);
  const Dataset data = make_data(n, seed);
  FitOptions options;
  options.threads = threads;
  const Parametrization p(FamilyMember::kTakagi, 1, options, 0.0);

  std::map<std::string, Phase> t;
  std::vector<std::string> order;
  auto record = [&](const std::string& name, Timing s) {
    if (!t.count(name)) order.push_back(name);
    t[name].wall.push_back(s.wall);
    t[name].cpu.push_back(s.cpu);
  };
  int sub_iterations = 0, full_iterations = 0, full_jacobians = 0, full_residuals = 0;
  int loose_iterations = 0, fast_iterations = 0, newton_passes = 0, no_ls_passes = 0;
  int proposed_passes = 0;
  double no_ls_vs_full = 0.0, proposed_vs_fit = 0.0, proposed_rmse_diff = 0.0;
  double proposed_stderr_diff = 0.0;
  double fused_vs_fit_rmse = 0.0, loose_err = 0.0, tight_err = 0.0, cov_diff = 0.0;
  double fast_vs_full = 0.0, newton_vs_full = 0.0, newton_cov_diff = 0.0, pass_diff = 0.0;
  std::size_t region_mismatch = 0, fused_shoulder = 0, fit_shoulder = 0;
  for (int r = 0; r < repeats; ++r) {
    std::fprintf(stderr, "[profile, %zu samples] repeat %d/%d\n", n, r + 1, repeats);
    FitResult whole;
    record("fit() total (measured)", timed([&] { whole = fit(data, options); }));

    const double c_all = process_cpu_seconds();
    const auto t_all = Clock::now();
    ResidualData rd;
    record("residual data (targets, weights)", timed([&] {
             rd = make_residual_data(data, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr,
                                     nullptr);
           }));
    std::vector<std::vector<double>> starts;
    record("grid: 45 shapes x 4096 samples, linear solve each",
           timed([&] { starts = grid_starts(data, p); }));
    std::vector<double> best_y;
    record("subsample polish: 4 starts x 16384 samples", timed([&] {
             const Dataset sub = data.subset(evenly_spaced(data.size(), kPolishSubsample));
             const ResidualData rd_sub = make_residual_data(
                 sub, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
             double best = std::numeric_limits<double>::infinity();
             sub_iterations = 0;
             for (const auto& s : starts) {
               const PolishRun pol = batched_polish(rd_sub, p, s, threads);
               sub_iterations += pol.iterations;
               if (pol.cost < best) best = pol.cost, best_y = pol.y;
             }
           }));
    PolishRun full;
    record("full polish: all samples (Ceres LM, batched blocks)",
           timed([&] { full = batched_polish(rd, p, best_y, threads); }));
    full_iterations = full.iterations;
    full_jacobians = full.jacobian_evaluations;
    full_residuals = full.residual_evaluations;
    tight_err = invariant_error(params_of(p, full.y));
    const ModelParams mp = params_of(p, full.y);
    Accumulation acc;
    record("final J^T J, J^T r, meat: accumulate(), 1 thread",
           timed([&] { accumulate(rd, p, full.y.data(), 0, data.size(), true, true, &acc); }));
    Eigen::MatrixXd cov(p.n(), p.n());
    record("ceres::Covariance (DENSE_SVD; evaluates every block again)", timed([&] {
             std::vector<double> yc = full.y;
             ceres::Problem problem;
             add_batches(&problem, rd, p, yc.data(), threads);
             ceres::Covariance::Options co;
             co.algorithm_type = ceres::DENSE_SVD;
             co.null_space_rank = -1;
             co.min_reciprocal_condition_number = 1e-14;
             co.num_threads = threads;
             ceres::Covariance covariance(co);
             std::vector<std::pair<const double*, const double*>> blocks = {{yc.data(), yc.data()}};
             if (covariance.Compute(blocks, &problem)) {
               Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(p.n(),
                                                                                        p.n());
               covariance.GetCovarianceBlock(yc.data(), yc.data(), c.data());
               cov = c;
             }
           }));
    std::array<std::vector<double>, kMaxChannels> model_i;
    record("predict(): model_intensity per sample, 1 thread",
           timed([&] { model_i = predict(data, FamilyMember::kTakagi, mp); }));
    double sink = 0.0;
    record("classify_sample() per sample, 1 thread", timed([&] {
             for (std::size_t i = 0; i < data.size(); ++i)
               sink += static_cast<int>(classify_sample(data, i));
           }));
    benchmark::DoNotOptimize(sink);
    std::size_t shoulder = 0;
    record("lobe shoulder count: lobe_value per sample, 1 thread", timed([&] {
             const double cp = std::cos(mp.psi), sp = std::sin(mp.psi);
             for (std::size_t i = 0; i < data.size(); ++i) {
               const double lobe = lobe_value(mp.lobe, data.light(i), data.view(i), data.half(i),
                                              mp.s1, mp.s2, mp.s3, cp, sp);
               shoulder += lobe >= 0.4 * mp.s3 && lobe <= 1.6 * mp.s3;
             }
           }));
    benchmark::DoNotOptimize(shoulder);
    record("sum of stages (rebuilt pipeline)", {since(t_all), process_cpu_seconds() - c_all});

    // Prototypes.
    if (!fast_pass_applies(rd, p)) throw Error("the specialised pass does not cover this fit");
    Diagnostics as_fit, fused;
    record("[proto] diagnostics as fit() does them (predict + classify + lobe pass)",
           timed([&] { as_fit = diagnostics_as_fit(data, rd, mp); }));
    record("[proto] diagnostics in one pass, dot-product regions, threads",
           timed([&] { fused = diagnostics_fused(data, rd, mp, threads); }));
    fused_vs_fit_rmse = std::fabs(std::sqrt(fused.se_all) / std::sqrt(as_fit.se_all) - 1.0);
    fused_shoulder = fused.shoulder, fit_shoulder = as_fit.shoulder;
    region_mismatch = 0;
    {
      const FastRegions fast;
      for (std::size_t i = 0; i < data.size(); ++i)
        region_mismatch += fast(data, i) != classify_sample(data, i);
    }
    Accumulation acc_par;
    record("[proto] accumulate() with meat split over threads",
           timed([&] { acc_par = accumulate_parallel(rd, p, full.y.data(), threads); }));
    Normal4 fast_final;
    record("[proto] specialised pass with meat, 1 thread",
           timed([&] { fast_final = fast_pass(rd, p, full.y.data(), 0, data.size(), true); }));
    record("[proto] specialised pass without meat, 1 thread", timed([&] {
             benchmark::DoNotOptimize(fast_pass(rd, p, full.y.data(), 0, data.size(), false));
           }));
    record("[proto] specialised pass with meat, threads",
           timed([&] { fast_final = fast_pass_parallel(rd, p, full.y.data(), threads, true); }));
    pass_diff = (fast_final.jtj - acc.jtj).cwiseAbs().maxCoeff() / acc.jtj.cwiseAbs().maxCoeff();
    Eigen::MatrixXd cov_fast;
    record("[proto] covariance from the accumulated J^T J (4 x 4 eigen)",
           timed([&] { cov_fast = covariance_from_normal_matrix(acc_par.jtj); }));
    cov_diff = ((cov_fast - cov).cwiseAbs().maxCoeff()) / cov.cwiseAbs().maxCoeff();
    PolishSettings loose;
    loose.function = 1e-10, loose.gradient = 1e-12, loose.parameter = 1e-8;
    PolishRun lp;
    record("[proto] full polish, Ceres tolerances 1e-10 / 1e-12 / 1e-8",
           timed([&] { lp = batched_polish(rd, p, best_y, threads, loose); }));
    loose_iterations = lp.iterations;
    loose_err = invariant_error(params_of(p, lp.y));
    PolishSettings no_ls;
    no_ls.line_search = false;
    PolishRun nl;
    record("[proto] full polish, no projected line search",
           timed([&] { nl = batched_polish(rd, p, best_y, threads, no_ls); }));
    no_ls_passes = nl.jacobian_evaluations + nl.residual_evaluations;
    PolishSettings special;
    special.specialised = true;
    PolishRun fp;
    record("[proto] full polish, blocks with the specialised pass",
           timed([&] { fp = batched_polish(rd, p, best_y, threads, special); }));
    fast_iterations = fp.iterations;
    special.line_search = false;
    PolishRun fnl;
    record("[proto] full polish, specialised pass, no line search",
           timed([&] { fnl = batched_polish(rd, p, best_y, threads, special); }));
    NewtonRun nr;
    record("[proto] full polish, Gauss-Newton steps, specialised pass (+ meat)",
           timed([&] { nr = gauss_newton_polish(rd, p, best_y, threads); }));
    newton_passes = nr.passes;
    {
      const Dataset sub = data.subset(evenly_spaced(data.size(), kPolishSubsample));
      const ResidualData rd_sub =
          make_residual_data(sub, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
      record("[proto] subsample polish, specialised pass, no line search", timed([&] {
               for (const auto& s : starts)
                 benchmark::DoNotOptimize(batched_polish(rd_sub, p, s, threads, special));
             }));
    }
    ProposedRun proposed;
    record("[proto] fit() with all of the above (grid as now)",
           timed([&] { proposed = proposed_fit(data, p, threads); }));
    proposed_passes = proposed.passes;
    // Differences from the Ceres full polish, in units of the standard errors of y.
    const Eigen::VectorXd se =
        cov.diagonal().cwiseSqrt() * std::sqrt(acc.rtr / (rd.n_used - p.n()));
    fast_vs_full = newton_vs_full = no_ls_vs_full = proposed_vs_fit = 0.0;
    const std::vector<double> fit_y = p.from_full(whole.params.full_vector().data());
    for (int j = 0; j < p.n(); ++j) {
      fast_vs_full = std::max(fast_vs_full, std::fabs(fp.y[j] - full.y[j]) / se[j]);
      no_ls_vs_full = std::max({no_ls_vs_full, std::fabs(nl.y[j] - full.y[j]) / se[j],
                                std::fabs(fnl.y[j] - full.y[j]) / se[j]});
      newton_vs_full = std::max(newton_vs_full, std::fabs(nr.y[j] - full.y[j]) / se[j]);
      proposed_vs_fit = std::max(proposed_vs_fit, std::fabs(proposed.y[j] - fit_y[j]) / se[j]);
    }
    newton_cov_diff = (covariance_from_normal_matrix(nr.last.jtj) - cov).cwiseAbs().maxCoeff() /
                      cov.cwiseAbs().maxCoeff();
    proposed_rmse_diff =
        std::fabs(std::sqrt(proposed.diagnostics.se_all / rd.n_used) / whole.rmse - 1.0);
    proposed_stderr_diff = 0.0;
    for (const NamedValue& v : whole.stderrs) {
      double mine = std::numeric_limits<double>::quiet_NaN();
      const Eigen::MatrixXd dx = p.full_jacobian(proposed.y.data());
      const Eigen::MatrixXd cx = dx * proposed.covariance * dx.transpose();
      if (v.name == "a") mine = std::sqrt(cx(kIndexS1, kIndexS1));
      if (v.name == "b") mine = std::sqrt(cx(kIndexS2, kIndexS2));
      if (v.name == "ks") mine = std::sqrt(cx(index_ks(1, 0), index_ks(1, 0)));
      if (v.name == "kd") mine = std::sqrt(cx(index_kd(1, 0), index_kd(1, 0)));
      if (!std::isnan(mine))
        proposed_stderr_diff = std::max(proposed_stderr_diff, std::fabs(mine / v.values[0] - 1.0));
    }
  }

  std::printf(
      "\nPhase breakdown of fit() at %zu samples, %d threads (median of %d; stages rebuilt "
      "from fit/problem.h in fit/solver.cc's order; CPU = all threads of the process):\n\n",
      n, threads, repeats);
  std::printf("| stage | wall ms | CPU ms | share of pipeline CPU |\n|:---|---:|---:|---:|\n");
  const double total_cpu = median(t["sum of stages (rebuilt pipeline)"].cpu);
  for (const std::string& name : order) {
    const double w = median(t[name].wall), c = median(t[name].cpu);
    const bool part =
        name.rfind("[proto]", 0) != 0 && name.rfind("fit()", 0) != 0 && name.rfind("sum", 0) != 0;
    std::printf("| %s | %s | %s | %s |\n", name.c_str(), ms(w).c_str(), ms(c).c_str(),
                part ? (fixed(100.0 * c / total_cpu, 0) + "%").c_str() : "");
  }
  std::printf(
      "\nsubsample polish: %d iterations over 4 starts; full polish: %d iterations "
      "(%d Jacobian, %d residual evaluations), error %s\n",
      sub_iterations, full_iterations, full_jacobians, full_residuals, sci(tight_err, 2).c_str());
  std::printf("looser Ceres tolerances: %d iterations, error %s\n", loose_iterations,
              sci(loose_err, 2).c_str());
  std::printf(
      "no projected line search: %d passes over the data instead of %d, result within %s "
      "standard errors of the full polish\n",
      no_ls_passes, full_jacobians + full_residuals, sci(no_ls_vs_full).c_str());
  std::printf(
      "specialised pass vs accumulate(): max |J^T J difference| / max |J^T J| = %s; Ceres "
      "LM with it: %d iterations, result within %s standard errors of the full polish\n",
      sci(pass_diff).c_str(), fast_iterations, sci(fast_vs_full).c_str());
  std::printf(
      "Gauss-Newton polish: %d passes over the data, result within %s standard errors of the "
      "full polish, its covariance within %s (relative) of ceres::Covariance's\n",
      newton_passes, sci(newton_vs_full).c_str(), sci(newton_cov_diff).c_str());
  std::printf(
      "fit() with all prototypes: %d full passes in the polish; parameters within %s "
      "standard errors of fit()'s, rmse within %s and standard errors within %s (relative)\n",
      proposed_passes, sci(proposed_vs_fit).c_str(), sci(proposed_rmse_diff).c_str(),
      sci(proposed_stderr_diff).c_str());
  std::printf(
      "one-pass diagnostics: rmse differs from fit()'s way by %s (relative), shoulder "
      "count %zu vs %zu; dot-product regions disagree with classify_sample() on %zu of %zu "
      "samples\n",
      sci(fused_vs_fit_rmse).c_str(), fused_shoulder, fit_shoulder, region_mismatch, n);
  std::printf("covariance from J^T J vs ceres::Covariance: max |difference| / max |entry| = %s\n",
              sci(cov_diff).c_str());
}

// ---------------------------------------------------------------------------------------------
// Measurements per size.

struct SizeResult {
  std::size_t n = 0;
  double production_s = 0, same_start_s = 0, polish_s = 0, textbook_s = 0, textbook_solve_s = 0;
  double production_cpu = 0, polish_cpu = 0, textbook_cpu = 0;  // process CPU seconds
  double proposed_s = 0, proposed_cpu = 0, proposed_err = 0;    // fit() with the prototypes
  double production_stderr = 0;  // largest relative standard error fit() reports for the invariants
  double qr_first_s = 0, cholesky_first_s = 0;
  std::string textbook_solver;
  double production_err = 0, same_start_err = 0, polish_err = 0, textbook_err = 0;
  int production_iterations = 0, polish_iterations = 0, textbook_iterations = 0;
  double polish_vs_fit_param_diff = 0;  // max |replica - fit(--init)| over a/c, b/c, ks*c
  std::string textbook_termination;
};

SizeResult measure_size(std::size_t n, std::uint64_t seed, int repeats, int threads,
                        bool production_only) {
  SizeResult out;
  out.n = n;
  std::fprintf(stderr, "[%zu samples] synthesising...\n", n);
  const Dataset data = make_data(n, seed);
  const StartPoint start = shared_start(data);
  FitOptions defaults;
  defaults.threads = threads;
  const FitOptions same = same_start_options(threads);
  const ResidualData rd =
      make_residual_data(data, FamilyMember::kTakagi, ResidualSpace::kLinear, nullptr, nullptr);
  const Parametrization p(FamilyMember::kTakagi, 1, defaults, 0.0);
  const std::vector<double> y0 = solver_variables(p, start);

  std::vector<double> t_prod, t_same, t_polish, t_text, t_text_solve, c_prod, c_polish, c_text;
  std::vector<double> t_prop, c_prop;
  ceres::LinearSolverType chosen = ceres::DENSE_QR;
  for (int r = 0; r < repeats; ++r) {
    std::fprintf(stderr, "[%zu samples] repeat %d/%d\n", n, r + 1, repeats);
    FitResult prod;
    const Timing tp = timed([&] { prod = fit(data, defaults); });
    t_prod.push_back(tp.wall);
    c_prod.push_back(tp.cpu);
    out.production_err = invariant_error(prod.params);
    out.production_iterations = prod.iterations;
    const std::array<double, 3> truths = {kTrueA / kTrueC, kTrueB / kTrueC, kTrueKs * kTrueC};
    out.production_stderr = 0.0;
    for (std::size_t k = 0; k < prod.invariant_stderrs.size() && k < truths.size(); ++k) {
      out.production_stderr =
          std::max(out.production_stderr, prod.invariant_stderrs[k].values[0] / truths[k]);
    }
    if (production_only) continue;

    ProposedRun proposed;
    const Timing tprop = timed([&] { proposed = proposed_fit(data, p, threads); });
    out.proposed_err = invariant_error(params_of(p, proposed.y));
    t_prop.push_back(tprop.wall);
    c_prop.push_back(tprop.cpu);

    FitResult same_fit;
    t_same.push_back(time_of([&] { same_fit = fit(data, same); }));
    out.same_start_err = invariant_error(same_fit.params);

    PolishRun pol;
    const Timing tpol = timed([&] { pol = batched_polish(rd, p, y0, threads); });
    t_polish.push_back(tpol.wall);
    c_polish.push_back(tpol.cpu);
    const ModelParams pp = params_of(p, pol.y);
    out.polish_err = invariant_error(pp);
    out.polish_iterations = pol.iterations;
    out.polish_vs_fit_param_diff =
        std::max({std::fabs(pp.s1 / pp.s3 - same_fit.params.s1 / same_fit.params.s3),
                  std::fabs(pp.s2 / pp.s3 - same_fit.params.s2 / same_fit.params.s3),
                  std::fabs(pp.ks[0] * pp.s3 - same_fit.params.ks[0] * same_fit.params.s3)});

    TextbookRun tb;
    Timing ttb;
    if (r == 0) {
      TextbookRun qr, ch;
      const Timing tqr = timed([&] { qr = textbook_fit(data, start, ceres::DENSE_QR, threads); });
      const Timing tch =
          timed([&] { ch = textbook_fit(data, start, ceres::DENSE_NORMAL_CHOLESKY, threads); });
      out.qr_first_s = qr.seconds, out.cholesky_first_s = ch.seconds;
      chosen = ch.seconds < qr.seconds ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
      tb = chosen == ceres::DENSE_QR ? qr : ch;
      ttb = chosen == ceres::DENSE_QR ? tqr : tch;
    } else {
      ttb = timed([&] { tb = textbook_fit(data, start, chosen, threads); });
    }
    t_text.push_back(tb.seconds);
    c_text.push_back(ttb.cpu);
    t_text_solve.push_back(tb.solve_seconds);
    out.textbook_err = textbook_error(tb);
    out.textbook_iterations = tb.iterations;
    out.textbook_termination = tb.termination;
  }
  out.production_s = median(t_prod);
  out.same_start_s = median(t_same);
  out.polish_s = median(t_polish);
  out.textbook_s = median(t_text);
  out.textbook_solve_s = median(t_text_solve);
  out.production_cpu = median(c_prod);
  out.polish_cpu = median(c_polish);
  out.textbook_cpu = median(c_text);
  out.proposed_s = median(t_prop);
  out.proposed_cpu = median(c_prop);
  out.textbook_solver = ceres::LinearSolverTypeToString(chosen);
  return out;
}

void print_table(const std::vector<SizeResult>& results, bool production_only) {
  if (production_only) {
    std::printf(
        "| samples | production total, wall ms | CPU ms | error |\n|---:|---:|---:|---:|\n");
    for (const SizeResult& r : results) {
      std::printf("| %zu | %s | %s | %s |\n", r.n, ms(r.production_s).c_str(),
                  ms(r.production_cpu).c_str(), sci(r.production_err).c_str());
    }
    return;
  }
  std::printf("Times (median; wall ms, process CPU ms in brackets):\n\n");
  std::printf(
      "| samples | production total | production, same start | batched polish alone | "
      "textbook | textbook solver | textbook / production total | textbook / batched "
      "polish | prototype: fit() with the speedups below |\n");
  std::printf("|---:|---:|---:|---:|---:|:---|---:|---:|---:|\n");
  for (const SizeResult& r : results) {
    std::printf("| %zu | %s (%s) | %s | %s (%s) | %s (%s) | %s | %s (%s) | %s (%s) | %s (%s) |\n",
                r.n, ms(r.production_s).c_str(), ms(r.production_cpu).c_str(),
                ms(r.same_start_s).c_str(), ms(r.polish_s).c_str(), ms(r.polish_cpu).c_str(),
                ms(r.textbook_s).c_str(), ms(r.textbook_cpu).c_str(), r.textbook_solver.c_str(),
                fixed(r.textbook_s / r.production_s, 1).c_str(),
                fixed(r.textbook_cpu / r.production_cpu, 1).c_str(),
                fixed(r.textbook_s / r.polish_s, 1).c_str(),
                fixed(r.textbook_cpu / r.polish_cpu, 1).c_str(), ms(r.proposed_s).c_str(),
                ms(r.proposed_cpu).c_str());
  }
  std::printf(
      "\nErrors (max relative error of a/c, b/c, ks*c; one noise draw) and iterations:\n\n");
  std::printf(
      "| samples | production total | production, same start | batched polish alone | "
      "textbook | prototype | largest relative standard error fit() reports | "
      "iterations: production full polish / batched polish / textbook |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const SizeResult& r : results) {
    std::printf("| %zu | %s | %s | %s | %s | %s | %s | %d / %d / %d |\n", r.n,
                sci(r.production_err, 2).c_str(), sci(r.same_start_err, 2).c_str(),
                sci(r.polish_err, 2).c_str(), sci(r.textbook_err, 2).c_str(),
                sci(r.proposed_err, 2).c_str(), sci(r.production_stderr, 2).c_str(),
                r.production_iterations, r.polish_iterations, r.textbook_iterations);
  }
  std::printf(
      "\nTextbook details (first repeat, build + solve + free: DENSE_QR vs "
      "DENSE_NORMAL_CHOLESKY; median ceres::Solve alone; termination) and the check of the "
      "batched polish against fit() with the same start:\n");
  for (const SizeResult& r : results) {
    std::printf(
        "  %8zu samples: DENSE_QR %s ms, DENSE_NORMAL_CHOLESKY %s ms, Solve alone %s ms, "
        "%s; max |difference| of invariants, batched polish vs fit(--init) %s\n",
        r.n, ms(r.qr_first_s).c_str(), ms(r.cholesky_first_s).c_str(),
        ms(r.textbook_solve_s).c_str(), r.textbook_termination.c_str(),
        sci(r.polish_vs_fit_param_diff).c_str());
  }
}

// ---------------------------------------------------------------------------------------------
// The chart: fit time (log x) against parameter error (log y), drawn with the report's chart
// module (report/charts.h) as an SVG file; each marker says its size, time and error on hover.

struct Series {
  std::string name;
  charts::Colour colour;
  bool square;      // marker: square or circle
  double label_dy;  // vertical offset of the size labels from the markers (< 0: above)
  bool dashed;      // dashed line: a prototype, not what the library does today
  std::vector<std::pair<double, double>> points;  // (ms, error)
  std::vector<std::size_t> sizes;
};

std::string size_label(std::size_t n) {
  int e = 0;
  std::size_t m = n;
  while (m >= 10 && m % 10 == 0) m /= 10, ++e;
  if (m == 1) return charts::tick_label(std::pow(10.0, e), charts::Scale::kLog, 10.0);
  return std::to_string(n);
}

void write_chart(const std::string& path, const std::vector<Series>& series, int threads,
                 const std::string& x_label) {
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const Series& s : series) {
    for (auto [x, y] : s.points) {
      xmin = std::min(xmin, x), xmax = std::max(xmax, x);
      const double yy = std::max(y, 1e-12);
      ymin = std::min(ymin, yy), ymax = std::max(ymax, yy);
    }
  }
  const double ex0 = std::floor(std::log10(xmin)),
               ex1 = std::max(ex0 + 1, std::ceil(std::log10(xmax)));
  const double ey0 = std::floor(std::log10(ymin)),
               ey1 = std::max(ey0 + 1, std::ceil(std::log10(ymax)));
  charts::Plot plot;
  plot.width = 1000, plot.height = 680;
  plot.title = "Model T fit: time against parameter error (" + std::to_string(threads) +
               " threads, 1% noise)";
  plot.notes = {"labels: number of samples"};
  plot.x = {x_label, std::pow(10.0, ex0), std::pow(10.0, ex1), charts::Scale::kLog, {}, {}};
  plot.y = {"max relative error of a/c, b/c, ks·c (log scale)",
            std::pow(10.0, ey0),
            std::pow(10.0, ey1),
            charts::Scale::kLog,
            {},
            {}};
  plot.legend = charts::LegendPlace::kTopRight;
  for (const Series& s : series) {
    charts::Series line;
    line.name = s.name;
    line.colour = s.colour;
    line.stroke = s.dashed ? charts::Stroke::kDashed : charts::Stroke::kSolid;
    line.thickness = 2;
    line.marker = s.square ? charts::Marker::kSquare : charts::Marker::kCircle;
    line.marker_radius = 6;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      line.x.push_back(s.points[i].first);
      line.y.push_back(std::max(s.points[i].second, 1e-12));
      line.point_titles.push_back(s.name + ": " + std::to_string(s.sizes[i]) + " samples, " +
                                  format_sig(s.points[i].first, 3) + " ms, error " +
                                  format_sig(s.points[i].second, 2));
      // The size label beside the marker, `label_dy` drawing units above or below it.
      const double factor = std::pow(10.0, -s.label_dy / (plot.height - 150) * (ey1 - ey0));
      plot.labels.push_back({s.points[i].first, std::max(s.points[i].second, 1e-12) * factor,
                             size_label(s.sizes[i]), s.colour, 11.5, charts::Align::kCentre});
    }
    plot.series.push_back(std::move(line));
  }
  const std::string svg = charts::draw(plot).document();
  write_file_atomically(path, [&](std::ostream& out) { out << svg; });
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

// ---------------------------------------------------------------------------------------------

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

// The 1-minute load average: on a shared machine, how many other runnable threads competed.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one.empty() ? "unknown" : one;
}

int run(int argc, char** argv) {
  std::vector<std::size_t> sizes = {10000, 100000, 1000000};
  int repeats = 3;
  std::uint64_t seed = 1;
  int threads = hardware_threads();
  std::string chart;
  bool chart_cpu = true;
  bool with_profile = false, production_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(value());
      std::string item;
      while (std::getline(ss, item, ','))
        sizes.push_back(static_cast<std::size_t>(std::stod(item)));
    } else if (a == "--repeats") {
      repeats = std::max(1, std::stoi(value()));
    } else if (a == "--seed") {
      seed = std::stoull(value());
    } else if (a == "--threads") {
      threads = std::max(1, std::stoi(value()));
    } else if (a == "--chart") {
      chart = value();
    } else if (a == "--chart-time") {
      const std::string v = value();
      if (v != "cpu" && v != "wall") throw Error("--chart-time takes cpu or wall, got '" + v + "'");
      chart_cpu = v == "cpu";
    } else if (a == "--profile") {
      with_profile = true;
    } else if (a == "--production-only") {
      production_only = true;
    } else {
      throw Error("unknown argument '" + a + "' (see the top of bench/fit_bench.cc)");
    }
  }
  std::printf(
      "machine: %u hardware threads, %s; fits use %d threads; %d repeats, median; "
      "1-minute load average at start %s\n",
      std::thread::hardware_concurrency(), cpu_model().c_str(), threads, repeats,
      load_average().c_str());
  std::printf(
      "truth: takagi a=%g b=%g c=%g ks=%g kd=%g psi=0 (held); random design + 5%% grazing, "
      "1%% relative noise, seed %llu; shared start a=b=%g, (ks, kd) linear\n\n",
      kTrueA, kTrueB, kTrueC, kTrueKs, kTrueKd, static_cast<unsigned long long>(seed), kStartShape);
  std::vector<SizeResult> results;
  for (std::size_t n : sizes)
    results.push_back(measure_size(n, seed, repeats, threads, production_only));
  print_table(results, production_only);
  std::printf("\n1-minute load average after the table: %s\n", load_average().c_str());
  if (with_profile) {
    profile(*std::max_element(sizes.begin(), sizes.end()), seed, repeats, threads);
    std::printf("\n1-minute load average after the profile: %s\n", load_average().c_str());
  }
  if (!chart.empty() && !production_only) {
    // Label offsets differ per series so that labels of nearby points stack instead of overlap.
    Series prod{
        "anisofit::fit, default options", charts::rgb(20, 90, 180), false, -16, false, {}, {}};
    Series polish{
        "batched polish alone, shared start", charts::rgb(60, 160, 60), false, 20, false, {}, {}};
    Series text{
        "textbook: autodiff block per sample", charts::rgb(200, 40, 40), true, -12, false, {}, {}};
    Series proto{"prototype: fit() with measured speedups",
                 charts::rgb(150, 60, 150),
                 true,
                 24,
                 true,
                 {},
                 {}};
    for (const SizeResult& r : results) {
      prod.points.push_back(
          {(chart_cpu ? r.production_cpu : r.production_s) * 1e3, r.production_err});
      prod.sizes.push_back(r.n);
      polish.points.push_back({(chart_cpu ? r.polish_cpu : r.polish_s) * 1e3, r.polish_err});
      polish.sizes.push_back(r.n);
      text.points.push_back({(chart_cpu ? r.textbook_cpu : r.textbook_s) * 1e3, r.textbook_err});
      text.sizes.push_back(r.n);
      proto.points.push_back({(chart_cpu ? r.proposed_cpu : r.proposed_s) * 1e3, r.proposed_err});
      proto.sizes.push_back(r.n);
    }
    write_chart(chart, {prod, polish, text, proto}, threads,
                chart_cpu ? "fit time: process CPU ms, all threads (median; log scale)"
                          : "fit time: wall ms (median; log scale)");
  }
  return 0;
}

}  // namespace
}  // namespace anisofit

int main(int argc, char** argv) {
  try {
    return anisofit::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit_bench: %s\n", e.what());
    return 1;
  }
}
