// Speed against accuracy: every way anisofit can fit model T, and the ways a Ceres user
// would write the fit from the textbook, run on the same data in the same process.
//
// Data: model T, a = 0.08, b = 0.3, c = 1, ks = 1, kd = 0.2, psi = 0 (held), the random
// design of samples/synthetic.h plus 5 % same-side grazing samples, 1 % relative Gaussian
// noise, no sigma recorded (every method minimises the same unweighted intensity residuals).
//
// Each method is timed (wall and process CPU of all threads) and scored by its parameter
// error: the largest relative error of the gauge invariants a/c, b/c, ks*c against the truth
// (at 1 % noise this is the noise's own error once a method has converged), and by its
// distance from the least-squares minimum in standard errors (how well it converged). The
// repeats are interleaved (every method once, then again), each number the median, so the
// load of a shared machine hits every method alike.
//
// Methods (names as in the CSV):
//   fit: ...           anisofit::fit() as a user calls it: its own start (grid), polish,
//                      covariance, diagnostics; "default" includes the alternatives' refits
//                      (lambert, psi free); the others vary one option.
//   LM ...             Levenberg-Marquardt (Ceres) on every sample from a shared start
//                      (a = b = 0.2, ks and kd solved linearly), derivatives: analytic in
//                      batched blocks (fit/batch_cost.h), ceres::Jet on blocks of 64 samples,
//                      central differences on blocks of 64 samples; linear solver DENSE_QR or
//                      DENSE_NORMAL_CHOLESKY.
//   textbook ...       one ceres::AutoDiffCostFunction<.., 1, 4> per sample on brdf/takagi.h
//                      (bench/textbook.h, shared with textbook_fit), parameters (a, b, ks, kd),
//                      c = 1 held, bounds a, b in [1e-4, 1], ks, kd >= 0, the shared start,
//                      Ceres' default tolerances; its time includes building the problem (a
//                      million cost functions is part of the method).
//   GN float / double  Gauss-Newton from the shared start with a kernel specialised to this
//                      case (4 parameters, one channel), the sample arrays stored in float or
//                      in double (sums in double): what float storage costs in accuracy.
//   scipy ...          numpy + scipy.optimize.least_squares (bench/scipy_fit.py), read from
//                      --external (its time and parameters on the file --write-data wrote).
//
// Usage: fit_bench [--sizes 1000,10000,100000,1000000] [--repeats 3] [--seed 1]
//                  [--csv FILE] [--chart FILE.svg] [--markdown FILE] [--profile]
//                  [--write-data FILE.csv] [--external FILE.json] [--methods a,b,...]
//                  [--memory [--json FILE]]
//   --write-data  writes the largest size's samples as CSV and exits (for bench/scipy_fit.py)
//   --profile     the default fit's stages at the largest size (fit()'s own stage_seconds)
//                 against the time of one pass over the arrays a pass of the fit reads
//   --memory      only the default fit at the largest size: its time and the memory it holds
//                 beyond the dataset (run it in a process of its own); --json FILE also
//                 writes them as JSON (wall_s, cpu_s, held_bytes_per_sample and the
//                 largest relative error of a/c, b/c, ks*c)
// Numbers are printed, never asserted.
#include <ceres/ceres.h>
#include <sys/resource.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/textbook.h"
#include "brdf/params.h"
#include "brdf/takagi.h"
#include "core/error.h"
#include "core/format.h"
#include "core/parallel.h"
#include "fit/batch_cost.h"
#include "fit/options.h"
#include "fit/polish.h"
#include "fit/problem.h"
#include "fit/solver.h"
#include "io/atomic_file.h"
#include "io/csv.h"
#include "report/charts.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTrueA = 0.08, kTrueB = 0.3, kTrueKs = 1.0, kTrueKd = 0.2;

Dataset make_data(std::size_t n, std::uint64_t seed) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.channels = 1;
  truth.s1 = kTrueA, truth.s2 = kTrueB, truth.s3 = 1.0, truth.psi = 0.0;
  truth.ks = {kTrueKs, 0, 0}, truth.kd = {kTrueKd, 0, 0};
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = n - n / 20;
  design.grazing = n / 20;
  Noise noise;
  noise.relative = 0.01;
  Dataset d = synthesize(truth, design, noise, seed);
  d.source = "benchmark";
  return d;
}

// The invariants (a/c, b/c, ks*c) of a result.
struct Invariants {
  double a = 0, b = 0, ks = 0;
};

double truth_error(const Invariants& v) {
  return std::max(
      {std::fabs(v.a / kTrueA - 1), std::fabs(v.b / kTrueB - 1), std::fabs(v.ks / kTrueKs - 1)});
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Peak resident memory since the last reset, in bytes (Linux: VmHWM; reset by writing 5 to
// /proc/self/clear_refs).
std::size_t read_status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stoull(line.substr(std::strlen(key))) * 1024;
  }
  return 0;
}
void reset_peak_memory() { std::ofstream("/proc/self/clear_refs") << "5"; }

struct Outcome {
  Invariants v;
  double cost = 0;  // 1/2 sum of squared intensity residuals (user units)
  bool converged = false;
  int iterations = 0;
};

struct Measured {
  std::vector<double> wall, cpu;
  Outcome outcome;
};

// ---------------------------------------------------------------------------------------------
// The shared start and the problems built by hand.

struct Problem {
  const Dataset* data;
  int threads;
  std::vector<double> start;  // (a, b, ks, kd), c = 1
};

std::vector<double> shared_start(const Dataset& d) {
  textbook::Start sums;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.usable(i)) sums.add(d.hx[i], d.hy[i], d.hz[i], d.lz[i], d.intensity(i, 0));
  }
  const std::array<double, 4> x = sums.start();
  return {x.begin(), x.end()};
}

Outcome outcome_of(const std::vector<double>& x, double cost, bool converged, int iterations) {
  Outcome o;
  o.v = {x[0], x[1], x[2]};
  o.cost = cost;
  o.converged = converged;
  o.iterations = iterations;
  return o;
}

using textbook::set_bounds;

Outcome solve(ceres::Problem* problem, std::vector<double>& x, ceres::LinearSolverType solver,
              int threads, bool tight) {
  ceres::Solver::Options so;
  so.linear_solver_type = solver;
  so.num_threads = threads;
  so.max_num_iterations = 200;
  if (tight) {
    so.function_tolerance = 1e-15, so.gradient_tolerance = 1e-16;
    so.parameter_tolerance = 1e-13;
    so.max_num_line_search_step_size_iterations = 0;
  }
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  return outcome_of(x, summary.final_cost, summary.termination_type == ceres::CONVERGENCE,
                    static_cast<int>(summary.iterations.size()) - 1);
}

Outcome textbook(const Problem& pr, ceres::LinearSolverType solver) {
  const Dataset& d = *pr.data;
  std::vector<double> x = pr.start;
  ceres::Problem problem;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!d.usable(i)) continue;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<textbook::SampleResidual, 1, 4>(
            new textbook::SampleResidual{d.hx[i], d.hy[i], d.hz[i], d.lz[i], d.intensity(i, 0)}),
        nullptr, x.data());
  }
  set_bounds(&problem, x.data());
  return solve(&problem, x, solver, pr.threads, false);
}

// kBlock samples a residual block, derivatives by Jets or central differences.
constexpr int kBlock = 64;
struct BlockResidual {
  const Dataset* d;
  std::size_t begin, end;
  template <typename T>
  bool operator()(const T* const x, T* r) const {
    for (int k = 0; k < kBlock; ++k) {
      const std::size_t i = begin + k;
      if (i >= end || !d->usable(i)) {
        r[k] = T(0.0);
        continue;
      }
      const Vec3<T> h(T(d->hx[i]), T(d->hy[i]), T(d->hz[i]));
      const T lobe = takagi_lobe(h, x[0], x[1], T(1.0), T(1.0), T(0.0));
      r[k] = x[3] * d->lz[i] + x[2] * lobe - d->intensity(i, 0);
    }
    return true;
  }
};

Outcome blocks(const Problem& pr, bool numeric) {
  const Dataset& d = *pr.data;
  std::vector<double> x = pr.start;
  ceres::Problem problem;
  for (std::size_t b = 0; b < d.size(); b += kBlock) {
    auto* f = new BlockResidual{&d, b, std::min(d.size(), b + kBlock)};
    ceres::CostFunction* cost =
        numeric
            ? static_cast<ceres::CostFunction*>(
                  new ceres::NumericDiffCostFunction<BlockResidual, ceres::CENTRAL, kBlock, 4>(f))
            : new ceres::AutoDiffCostFunction<BlockResidual, kBlock, 4>(f);
    problem.AddResidualBlock(cost, nullptr, x.data());
  }
  set_bounds(&problem, x.data());
  return solve(&problem, x, ceres::DENSE_QR, pr.threads, true);
}

// The fitter's own batched blocks (fit/batch_cost.h) on every sample, in its variables
// (ordered: b/c, a/b, ks, kd), unit intensity scale.
Outcome batched(const Problem& pr, ceres::LinearSolverType solver) {
  const Dataset& d = *pr.data;
  FitOptions o;
  const ResidualData rd =
      make_residual_data(d, o.model, o.residual, nullptr, nullptr, 1.0, pr.threads);
  const Parametrization p(o.model, 1, o, 0.0);
  ModelParams mp = ModelParams::defaults(Lobe::kTakagi);
  mp.channels = 1;
  mp.s1 = pr.start[0], mp.s2 = pr.start[1], mp.s3 = 1.0, mp.ks[0] = pr.start[2],
  mp.kd[0] = pr.start[3];
  const std::vector<double> full = mp.full_vector();
  std::vector<double> y = p.from_full(full.data());
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);
  const std::size_t size = std::clamp<std::size_t>(d.size() / 8 + 1, 2048, 32768);
  for (std::size_t b = 0; b < d.size(); b += size)
    problem.AddResidualBlock(new BatchCost(&rd, &p, b, std::min(d.size(), b + size)), nullptr,
                             y.data());
  for (int j = 0; j < p.n(); ++j) {
    if (std::isfinite(p.lower[j])) problem.SetParameterLowerBound(y.data(), j, p.lower[j]);
    if (std::isfinite(p.upper[j])) problem.SetParameterUpperBound(y.data(), j, p.upper[j]);
  }
  ceres::Solver::Options so = polish_solver_options(o);
  so.linear_solver_type = solver;
  so.num_threads = pr.threads;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  std::vector<double> x(num_full_params(1));
  p.to_full(y.data(), x.data());
  return outcome_of({x[kIndexS1], x[kIndexS2], x[index_ks(1, 0)], x[index_kd(1, 0)]},
                    summary.final_cost, summary.termination_type == ceres::CONVERGENCE,
                    static_cast<int>(summary.iterations.size()) - 1);
}

// Gauss-Newton with a kernel specialised to (a, b, ks, kd), one channel, linear residuals:
// the sample arrays (half vector, cos theta_i, target) in float or double, sums in double.
template <typename S>
struct Arrays {
  std::vector<S> hx, hy, hz, cos_i, target;
};

template <typename S>
Arrays<S> arrays_of(const Dataset& d) {
  Arrays<S> a;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!d.usable(i)) continue;
    a.hx.push_back(static_cast<S>(d.hx[i])), a.hy.push_back(static_cast<S>(d.hy[i]));
    a.hz.push_back(static_cast<S>(d.hz[i])), a.cos_i.push_back(static_cast<S>(d.lz[i]));
    a.target.push_back(static_cast<S>(d.intensity(i, 0)));
  }
  return a;
}

struct Normal4 {
  Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
  Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
  double rtr = 0;
  void add(const Normal4& o) { jtj += o.jtj, jtr += o.jtr, rtr += o.rtr; }
};

template <typename S>
Normal4 pass4(const Arrays<S>& a, const double* x, int threads) {
  std::vector<Normal4> sums(range_parts(a.hx.size()));
  const double ia = 1 / x[0], ib = 1 / x[1], ks = x[2], kd = x[3];
  parallel_ranges(a.hx.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
    double j[10] = {}, g[4] = {}, rr = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const double hw = a.hz[i];
      double lobe = 0, da = 0, db = 0;
      if (hw > 0) {
        const double q1 = a.hx[i] * ia, q2 = a.hy[i] * ib;
        const double inv = 1 / (q1 * q1 + q2 * q2 + hw * hw);
        lobe = 2 * hw * inv;
        const double k = 4 * hw * inv * inv;
        da = k * q1 * q1 * ia, db = k * q2 * q2 * ib;
      }
      const double c = a.cos_i[i];
      const double r = kd * c + ks * lobe - a.target[i];
      const double r0 = ks * da, r1 = ks * db;
      j[0] += r0 * r0, j[1] += r0 * r1, j[2] += r0 * lobe, j[3] += r0 * c, j[4] += r1 * r1;
      j[5] += r1 * lobe, j[6] += r1 * c, j[7] += lobe * lobe, j[8] += lobe * c, j[9] += c * c;
      g[0] += r0 * r, g[1] += r1 * r, g[2] += lobe * r, g[3] += c * r, rr += r * r;
    }
    Normal4& s = sums[t];
    s.jtj << j[0], j[1], j[2], j[3], j[1], j[4], j[5], j[6], j[2], j[5], j[7], j[8], j[3], j[6],
        j[8], j[9];
    s.jtr << g[0], g[1], g[2], g[3];
    s.rtr = rr;
  });
  Normal4 total;
  for (const Normal4& s : sums) total.add(s);
  return total;
}

template <typename S>
Outcome gauss_newton4(const Problem& pr) {
  const Arrays<S> a = arrays_of<S>(*pr.data);
  std::vector<double> x = pr.start;
  const double lo[4] = {1e-4, 1e-4, 0, 0}, hi[4] = {1, 1, 1e300, 1e300};
  Normal4 n = pass4(a, x.data(), pr.threads);
  const double dof = static_cast<double>(a.hx.size()) - 4;
  int steps = 0;
  bool converged = false;
  for (; steps < 50 && !converged; ++steps) {
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(n.jtj);
    const Eigen::Vector4d d = ldlt.solve(-n.jtr);
    const Eigen::Vector4d se =
        (ldlt.solve(Eigen::Matrix4d::Identity()).diagonal() * (n.rtr / dof)).cwiseSqrt();
    if ((d.cwiseAbs().array() <= kNewtonTolerance * se.array()).all()) {
      converged = true;
      break;
    }
    std::vector<double> trial = x;
    Normal4 next;
    double t = 1;
    for (int h = 0; h < 30; ++h, t *= 0.5) {
      for (int j = 0; j < 4; ++j) trial[j] = std::clamp(x[j] + t * d[j], lo[j], hi[j]);
      next = pass4(a, trial.data(), pr.threads);
      if (next.rtr <= n.rtr) break;
    }
    x = trial, n = next;
  }
  return outcome_of(x, 0.5 * n.rtr, converged, steps);
}

// ---------------------------------------------------------------------------------------------
// The methods.

struct Method {
  std::string name;
  std::string family;       // colour of the chart
  std::size_t max_samples;  // larger sizes are skipped (too slow to repeat)
  std::function<Outcome(const Problem&)> run;
};

Outcome fit_with(const Problem& pr, const std::function<void(FitOptions&)>& change) {
  FitOptions o;
  o.threads = pr.threads;
  change(o);
  const FitResult r = fit(*pr.data, o);
  Outcome out;
  out.v = {r.params.s1 / r.params.s3, r.params.s2 / r.params.s3, r.params.ks[0] * r.params.s3};
  out.cost = r.cost;
  out.converged = r.converged;
  out.iterations = r.iterations;
  return out;
}

std::vector<Method> all_methods() {
  const std::size_t kAll = std::numeric_limits<std::size_t>::max();
  auto fit_method = [&](std::string name, std::function<void(FitOptions&)> change,
                        std::size_t max = std::numeric_limits<std::size_t>::max()) {
    return Method{"fit: " + name, "fit", max,
                  [change](const Problem& pr) { return fit_with(pr, change); }};
  };
  return {
      fit_method("default", [](FitOptions&) {}),
      fit_method("no alternatives' refits", [](FitOptions& o) { o.test_alternatives = false; }),
      fit_method("1 thread", [](FitOptions& o) { o.threads = 1; }),
      fit_method("log residual", [](FitOptions& o) { o.residual = ResidualSpace::kLog; }),
      fit_method("1 start", [](FitOptions& o) { o.starts = 1; }),
      fit_method("8 starts", [](FitOptions& o) { o.starts = 8; }),
      fit_method("subsample 4096", [](FitOptions& o) { o.polish_subsample = 4096; }),
      fit_method("subsample 65536", [](FitOptions& o) { o.polish_subsample = 65536; }),
      fit_method(
          "no subsample (every start on every sample)",
          [](FitOptions& o) { o.polish_subsample = std::numeric_limits<std::size_t>::max() / 4; },
          1000000),
      {"LM, analytic batched, DENSE_QR", "LM", kAll,
       [](const Problem& pr) { return batched(pr, ceres::DENSE_QR); }},
      {"LM, analytic batched, DENSE_NORMAL_CHOLESKY", "LM", kAll,
       [](const Problem& pr) { return batched(pr, ceres::DENSE_NORMAL_CHOLESKY); }},
      {"LM, Jet blocks of 64", "LM", 1000000, [](const Problem& pr) { return blocks(pr, false); }},
      {"LM, central differences, blocks of 64", "LM", 1000000,
       [](const Problem& pr) { return blocks(pr, true); }},
      {"textbook, DENSE_QR", "textbook", 1000000,
       [](const Problem& pr) { return textbook(pr, ceres::DENSE_QR); }},
      {"textbook, DENSE_NORMAL_CHOLESKY", "textbook", 1000000,
       [](const Problem& pr) { return textbook(pr, ceres::DENSE_NORMAL_CHOLESKY); }},
      {"GN specialised, double storage", "GN", kAll,
       [](const Problem& pr) { return gauss_newton4<double>(pr); }},
      {"GN specialised, float storage", "GN", kAll,
       [](const Problem& pr) { return gauss_newton4<float>(pr); }},
  };
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One row of the results.
struct Row {
  std::string method, family;
  std::size_t samples = 0;
  int threads = 0;
  double wall_ms = 0, cpu_ms = 0, error = 0, minimum_distance = 0;
  bool converged = false;
  int iterations = 0;
};

// The distance of a result from the least-squares minimum, in standard errors of the
// invariants (from the reference method's covariance at that size).
struct Reference {
  Invariants v, se;
};

Reference reference_of(const Dataset& d, int threads) {
  FitOptions o;
  o.threads = threads;
  o.test_alternatives = false;
  const FitResult r = fit(d, o);
  Reference ref;
  for (std::size_t i = 0; i < r.invariants.size(); ++i) {
    const double v = r.invariants[i].values[0], se = r.invariant_stderrs[i].values[0];
    if (r.invariants[i].name == "a/c") ref.v.a = v, ref.se.a = se;
    if (r.invariants[i].name == "b/c") ref.v.b = v, ref.se.b = se;
    if (r.invariants[i].name == "ks*c") ref.v.ks = v, ref.se.ks = se;
  }
  return ref;
}

double distance(const Invariants& v, const Reference& ref) {
  return std::max({std::fabs(v.a - ref.v.a) / ref.se.a, std::fabs(v.b - ref.v.b) / ref.se.b,
                   std::fabs(v.ks - ref.v.ks) / ref.se.ks});
}

std::vector<Row> measure(std::size_t n, std::uint64_t seed, int repeats, int threads,
                         const std::vector<Method>& methods) {
  std::fprintf(stderr, "[%zu samples] synthesising...\n", n);
  const Dataset data = make_data(n, seed);
  const Problem pr{&data, threads, shared_start(data)};
  const Reference ref = reference_of(data, threads);
  std::vector<Measured> m(methods.size());
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t k = 0; k < methods.size(); ++k) {
      if (n > methods[k].max_samples) continue;
      std::fprintf(stderr, "[%zu samples] repeat %d/%d: %s\n", n, r + 1, repeats,
                   methods[k].name.c_str());
      const double c0 = process_cpu_seconds();
      const auto t0 = Clock::now();
      m[k].outcome = methods[k].run(pr);
      m[k].wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      m[k].cpu.push_back(process_cpu_seconds() - c0);
    }
  }
  std::vector<Row> rows;
  for (std::size_t k = 0; k < methods.size(); ++k) {
    if (n > methods[k].max_samples) continue;
    Row row;
    row.method = methods[k].name, row.family = methods[k].family;
    row.samples = n;
    row.threads = methods[k].name == "fit: 1 thread" ? 1 : threads;
    row.wall_ms = 1e3 * median(m[k].wall), row.cpu_ms = 1e3 * median(m[k].cpu);
    row.error = truth_error(m[k].outcome.v);
    row.minimum_distance = distance(m[k].outcome.v, ref);
    row.converged = m[k].outcome.converged;
    row.iterations = m[k].outcome.iterations;
    rows.push_back(row);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Output.

std::string size_label(std::size_t n) {
  int e = 0;
  std::size_t m = n;
  while (m >= 10 && m % 10 == 0) m /= 10, ++e;
  if (m == 1) return charts::tick_label(std::pow(10.0, e), charts::Scale::kLog, 10.0);
  return std::to_string(n);
}

void write_csv(const std::string& path, const std::vector<Row>& rows) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "method,family,samples,threads,wall_ms,cpu_ms,max_invariant_error,"
           "distance_from_minimum_se,converged,iterations\n";
    for (const Row& r : rows) {
      out << '"' << r.method << "\"," << r.family << ',' << r.samples << ',' << r.threads << ','
          << format_sig(r.wall_ms, 6) << ',' << format_sig(r.cpu_ms, 6) << ','
          << format_sig(r.error, 4) << ',' << format_sig(r.minimum_distance, 3) << ','
          << (r.converged ? "yes" : "no") << ',' << r.iterations << '\n';
    }
  });
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

// The points no other point beats in both time and error.
std::vector<const Row*> pareto_front(const std::vector<Row>& rows) {
  std::vector<const Row*> front;
  for (const Row& r : rows) {
    bool dominated = false;
    for (const Row& o : rows) {
      if (&o == &r) continue;
      if (o.wall_ms <= r.wall_ms && o.error <= r.error &&
          (o.wall_ms < r.wall_ms || o.error < r.error))
        dominated = true;
    }
    if (!dominated) front.push_back(&r);
  }
  std::sort(front.begin(), front.end(),
            [](const Row* a, const Row* b) { return a->wall_ms < b->wall_ms; });
  return front;
}

void write_chart(const std::string& path, const std::vector<Row>& rows, int threads) {
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const Row& r : rows) {
    xmin = std::min(xmin, r.wall_ms), xmax = std::max(xmax, r.wall_ms);
    ymin = std::min(ymin, std::max(r.error, 1e-9)), ymax = std::max(ymax, r.error);
  }
  charts::Plot plot;
  plot.width = 1000, plot.height = 700;
  plot.title = "Model T: wall time against parameter error, every method and size (" +
               std::to_string(threads) + " threads, 1% noise)";
  plot.notes = {
      "a line joins one method's sizes (labelled under its markers); grey steps: the "
      "Pareto front (nothing is both faster and more accurate)"};
  plot.x = {"wall time (ms, log scale)",
            std::pow(10.0, std::floor(std::log10(xmin))),
            std::pow(10.0, std::ceil(std::log10(xmax))),
            charts::Scale::kLog,
            {},
            {}};
  plot.y = {"max relative error of a/c, b/c, ks·c (log scale)",
            std::pow(10.0, std::floor(std::log10(ymin))),
            std::pow(10.0, std::ceil(std::log10(ymax))),
            charts::Scale::kLog,
            {},
            {}};
  plot.legend = charts::LegendPlace::kTopRight;
  // The front: a staircase through its points.
  charts::Series front;
  front.name = "Pareto front";
  front.colour = charts::rgb(150, 150, 150);
  front.thickness = 7;
  const std::vector<const Row*> f = pareto_front(rows);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (i > 0) front.x.push_back(f[i]->wall_ms), front.y.push_back(f[i - 1]->error);
    front.x.push_back(f[i]->wall_ms), front.y.push_back(f[i]->error);
  }
  plot.series.push_back(front);
  const std::map<std::string, std::vector<charts::Colour>> palette = {
      {"fit",
       {charts::rgb(20, 90, 180), charts::rgb(70, 140, 220), charts::rgb(0, 60, 120),
        charts::rgb(110, 170, 240), charts::rgb(40, 110, 160), charts::rgb(90, 120, 200),
        charts::rgb(20, 150, 200), charts::rgb(60, 60, 160), charts::rgb(0, 110, 140)}},
      {"LM",
       {charts::rgb(40, 150, 60), charts::rgb(100, 190, 80), charts::rgb(20, 100, 40),
        charts::rgb(150, 200, 60)}},
      {"textbook", {charts::rgb(200, 40, 40), charts::rgb(240, 120, 90)}},
      {"GN", {charts::rgb(150, 60, 150), charts::rgb(200, 120, 200)}},
      {"scipy", {charts::rgb(230, 140, 0)}}};
  std::map<std::string, int> used;
  std::vector<std::string> order;
  for (const Row& r : rows) {
    if (std::find(order.begin(), order.end(), r.method) == order.end()) order.push_back(r.method);
  }
  const charts::Marker markers[] = {charts::Marker::kCircle, charts::Marker::kSquare,
                                    charts::Marker::kTriangle, charts::Marker::kDiamond};
  for (const std::string& method : order) {
    charts::Series s;
    s.name = method;
    std::string family;
    for (const Row& r : rows) {
      if (r.method != method) continue;
      family = r.family;
      s.x.push_back(r.wall_ms), s.y.push_back(std::max(r.error, 1e-9));
      s.point_titles.push_back(method + ": " + std::to_string(r.samples) + " samples, " +
                               format_sig(r.wall_ms, 3) + " ms, error " + format_sig(r.error, 2) +
                               ", " + format_sig(r.minimum_distance, 2) + " SE from the minimum" +
                               (r.converged ? "" : ", NOT converged"));
    }
    const auto& colours = palette.count(family) ? palette.at(family) : palette.at("fit");
    const int k = used[family]++;
    s.colour = colours[k % colours.size()];
    s.marker = markers[k % 4];
    s.marker_radius = 5;
    s.thickness = 1.5;
    s.stroke = family == "fit" ? charts::Stroke::kSolid : charts::Stroke::kDashed;
    plot.series.push_back(s);
  }
  // Size labels once per size, under the leftmost marker of that size.
  std::map<std::size_t, const Row*> first;
  for (const Row& r : rows) {
    if (!first.count(r.samples) || r.wall_ms < first[r.samples]->wall_ms) first[r.samples] = &r;
  }
  for (const auto& [n, r] : first) {
    plot.labels.push_back({r->wall_ms, std::max(r->error, 1e-9) * 0.72, size_label(n) + " samples",
                           charts::rgb(60, 60, 60), 12, charts::Align::kCentre});
  }
  const std::string svg = charts::draw(plot).document();
  write_file_atomically(path, [&](std::ostream& out) { out << svg; });
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

std::string markdown_table(const std::vector<Row>& rows) {
  std::ostringstream h;
  h << "| samples | method | wall ms | CPU ms | error vs truth | SE from the minimum | "
       "converged | iterations |\n|---:|:---|---:|---:|---:|---:|:---|---:|\n";
  for (const Row& r : rows) {
    h << "| " << r.samples << " | " << r.method << " | " << format_sig(r.wall_ms, 3) << " | "
      << format_sig(r.cpu_ms, 3) << " | " << format_sig(r.error, 2) << " | "
      << format_sig(r.minimum_distance, 2) << " | " << (r.converged ? "yes" : "**no**") << " | "
      << r.iterations << " |\n";
  }
  return h.str();
}

// The ratios the targets are stated in, at one size, from the same run.
std::string ratios(const std::vector<Row>& rows, std::size_t n) {
  auto find = [&](const std::string& m) -> const Row* {
    for (const Row& r : rows)
      if (r.samples == n && r.method == m) return &r;
    return nullptr;
  };
  const Row* fit_default = find("fit: default");
  if (!fit_default) return "";
  std::ostringstream h;
  h << "At " << n << " samples the default fit took " << format_sig(fit_default->wall_ms, 3)
    << " ms wall (" << format_sig(fit_default->cpu_ms, 3) << " ms CPU):\n\n";
  for (const char* m :
       {"textbook, DENSE_QR", "textbook, DENSE_NORMAL_CHOLESKY",
        "scipy least_squares (trf, 2-point Jacobian)",
        "scipy least_squares (trf, analytic Jacobian)", "LM, analytic batched, DENSE_QR"}) {
    const Row* r = find(m);
    if (!r) continue;
    h << "- " << format_fixed(r->wall_ms / fit_default->wall_ms, 1) << "× less wall time than " << m
      << " (" << format_sig(r->wall_ms, 3) << " ms)\n";
  }
  return h.str();
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one;
}

// The default fit's own stages at n samples, against one pass over the arrays a pass of the
// fit reads (half vector, cos theta_i and the file's value: 5 doubles a sample).
std::string profile(std::size_t n, std::uint64_t seed, int threads, int repeats) {
  std::fprintf(stderr, "[profile, %zu samples] synthesising...\n", n);
  const Dataset data = make_data(n, seed);
  FitOptions o;
  o.threads = threads;
  std::map<std::string, std::vector<double>> stages;
  std::vector<std::string> order;
  std::vector<double> totals, floors;
  for (int r = 0; r < repeats; ++r) {
    const FitResult res = fit(data, o);
    totals.push_back(res.seconds);
    for (const auto& [name, s] : res.stage_seconds) {
      if (!stages.count(name)) order.push_back(name);
      stages[name].push_back(s);
    }
    // One pass: read every array the fit's (vector) pass reads, split over the threads: the
    // half vector, cos theta_i and the file's values (direct residuals, no sigma).
    const auto t0 = Clock::now();
    std::vector<double> sums(range_parts(n));
    parallel_ranges(n, threads, [&](int t, std::size_t begin, std::size_t end) {
      double s = 0;
      for (std::size_t i = begin; i < end; ++i)
        s += data.hx[i] + data.hy[i] + data.hz[i] + data.lz[i] + data.brdf[0][i];
      sums[t] = s;
    });
    floors.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    if (sums[0] == 12345.678) std::fprintf(stderr, " ");  // keep the pass
  }
  const double floor = median(floors);
  std::ostringstream h;
  h << "| stage | wall ms | passes' worth (one pass reading 40 bytes a sample: "
    << format_sig(1e3 * floor, 2) << " ms) |\n|:---|---:|---:|\n";
  for (const std::string& name : order) {
    const double s = median(stages[name]);
    h << "| " << name << " | " << format_sig(1e3 * s, 3) << " | " << format_sig(s / floor, 2)
      << " |\n";
  }
  h << "| **total** | **" << format_sig(1e3 * median(totals), 3) << "** | **"
    << format_sig(median(totals) / floor, 2) << "** |\n";
  return h.str();
}

// The memory the default fit holds beyond its dataset, in a fresh process: the peak resident
// memory during the fit above the resident memory before it, per sample.
// With a json path, also writes {samples, wall_s, cpu_s, held_bytes_per_sample,
// max_invariant_error} there (for bench/whole_command.cc).
std::string memory(std::size_t n, std::uint64_t seed, int threads, const std::string& json) {
  const Dataset data = make_data(n, seed);
  FitOptions o;
  o.threads = threads;
  const std::size_t before = read_status_kb("VmRSS:");
  reset_peak_memory();
  const double c0 = process_cpu_seconds();
  const auto t0 = Clock::now();
  const FitResult r = fit(data, o);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = process_cpu_seconds() - c0;
  const std::size_t peak = read_status_kb("VmHWM:");
  const double extra = peak > before ? static_cast<double>(peak - before) : 0.0;
  const double a_error = std::fabs(r.params.s1 / r.params.s3 / kTrueA - 1);
  const double max_error = truth_error(
      {r.params.s1 / r.params.s3, r.params.s2 / r.params.s3, r.params.ks[0] * r.params.s3});
  if (!json.empty()) {
    const nlohmann::json j = {{"samples", n},
                              {"wall_s", wall},
                              {"cpu_s", cpu},
                              {"held_bytes_per_sample", extra / static_cast<double>(n)},
                              {"max_invariant_error", max_error}};
    write_file_atomically(json, [&](std::ostream& out) { out << j.dump(1) << "\n"; });
  }
  std::ostringstream h;
  h << "Default fit of " << n << " samples: " << format_sig(1e3 * wall, 3) << " ms wall, "
    << format_sig(extra / static_cast<double>(n), 3) << " bytes a sample held by the fitter "
    << "beyond the dataset's " << format_sig(static_cast<double>(before) / n, 3)
    << " (peak resident memory during the fit above that before it), a/c error "
    << format_sig(a_error, 2) << ".\n";
  return h.str();
}

int run(int argc, char** argv) {
  std::vector<std::size_t> sizes = {1000, 10000, 100000, 1000000};
  int repeats = 3, threads = hardware_threads();
  std::uint64_t seed = 1;
  std::string csv, chart, markdown, write_data, external, only, json;
  bool with_profile = false, with_memory = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(value());
      for (std::string item; std::getline(ss, item, ',');) sizes.push_back(std::stoull(item));
    } else if (a == "--repeats") {
      repeats = std::stoi(value());
    } else if (a == "--seed") {
      seed = std::stoull(value());
    } else if (a == "--threads") {
      threads = std::stoi(value());
    } else if (a == "--csv") {
      csv = value();
    } else if (a == "--chart") {
      chart = value();
    } else if (a == "--markdown") {
      markdown = value();
    } else if (a == "--write-data") {
      write_data = value();
    } else if (a == "--external") {
      external = value();
    } else if (a == "--json") {
      json = value();
    } else if (a == "--methods") {
      only = value();
    } else if (a == "--profile") {
      with_profile = true;
    } else if (a == "--memory") {
      with_memory = true;
    } else {
      throw Error("unknown argument " + a);
    }
  }
  if (sizes.empty() || repeats < 1) throw Error("--sizes and --repeats need positive values");
  std::sort(sizes.begin(), sizes.end());
  if (with_memory) {
    const std::string line = memory(sizes.back(), seed, threads, json);
    std::printf("%s", line.c_str());
    if (!markdown.empty()) write_file_atomically(markdown, [&](std::ostream& out) { out << line; });
    return 0;
  }
  if (!write_data.empty()) {
    write_samples_csv(write_data, make_data(sizes.back(), seed));
    std::fprintf(stderr, "wrote %zu samples to %s\n", sizes.back(), write_data.c_str());
    return 0;
  }
  std::vector<Method> methods = all_methods();
  if (!only.empty()) {
    std::set<std::string> keep;
    std::stringstream ss(only);
    for (std::string item; std::getline(ss, item, ',');) keep.insert(item);
    std::erase_if(methods, [&](const Method& m) { return !keep.count(m.name); });
  }
  const std::string load_before = load_average();
  std::vector<Row> rows;
  for (std::size_t n : sizes) {
    const std::vector<Row> r = measure(n, seed, repeats, threads, methods);
    rows.insert(rows.end(), r.begin(), r.end());
  }
  if (!external.empty()) {
    // Results of other programs on the data --write-data wrote (the largest size).
    std::ifstream in(external);
    const nlohmann::json j = nlohmann::json::parse(in);
    const Dataset data = make_data(sizes.back(), seed);
    const Reference ref = reference_of(data, threads);
    for (const nlohmann::json& e : j) {
      Row row;
      row.method = e.at("method").get<std::string>();
      row.family = "scipy";
      row.samples = e.at("samples").get<std::size_t>();
      row.threads = e.value("threads", 1);
      row.wall_ms = e.at("wall_ms").get<double>(), row.cpu_ms = e.value("cpu_ms", row.wall_ms);
      const Invariants v{e.at("a").get<double>(), e.at("b").get<double>(),
                         e.at("ks").get<double>()};
      row.error = truth_error(v);
      row.minimum_distance = distance(v, ref);
      row.converged = e.value("converged", false);
      row.iterations = e.value("iterations", 0);
      rows.push_back(row);
    }
  }
  std::ostringstream md;
  md << "Machine: " << hardware_threads() << " hardware threads, " << cpu_model() << "; " << threads
     << " threads; median of " << repeats << " interleaved repeats; 1-minute load "
     << "average " << load_before << " at the start, " << load_average() << " at the end.\n\n";
  md << ratios(rows, sizes.back()) << "\n";
  md << markdown_table(rows);
  if (with_profile) {
    md << "\n### The default fit, stage by stage, at " << sizes.back() << " samples\n\n"
       << profile(sizes.back(), seed, threads, repeats);
  }
  std::printf("%s", md.str().c_str());
  if (!markdown.empty())
    write_file_atomically(markdown, [&](std::ostream& out) { out << md.str(); });
  if (!csv.empty()) write_csv(csv, rows);
  if (!chart.empty()) write_chart(chart, rows, threads);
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
