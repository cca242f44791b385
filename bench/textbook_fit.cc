// The whole fit of model T as a Ceres user writes it from the textbook, for the benchmark of
// whole commands (bench/whole_command.cc): reads the sample CSV with std::ifstream,
// std::getline and std::stod (columns theta_i, phi_i, theta_o, phi_o in degrees and brdf, by
// name; '#' lines skipped), builds one ceres::AutoDiffCostFunction a sample on the residual
// of bench/textbook.h (as fit_bench's textbook methods), from the same start and with the
// same bounds, solves with Ceres's default Solver::Options, and writes the parameters as JSON
// (nlohmann-json): a, b, c (held at 1), ks, kd, the final cost, the iterations, whether Ceres
// converged, the linear solver and the threads its defaults chose, and the seconds spent
// reading and fitting.
//
//   textbook_fit SAMPLES.csv OUT.json
//
// It links Ceres and nothing of anisofit's libraries. Exit status 0 done, 1 a file it cannot
// read or write, 2 a usage error.
#include <ceres/ceres.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/textbook.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Samples {
  std::vector<double> hx, hy, hz, cos_i, target;
};

std::array<double, 3> direction(double theta_deg, double phi_deg) {
  const double t = theta_deg * M_PI / 180.0, p = phi_deg * M_PI / 180.0;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}

Samples read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open '" + path + "': check that the file exists");
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> names;
  while (names.empty() && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] != '#') names = split(line);
  }
  const char* wanted[] = {"theta_i", "phi_i", "theta_o", "phi_o", "brdf"};
  std::array<std::size_t, 5> column{};
  for (int k = 0; k < 5; ++k) {
    std::size_t j = 0;
    while (j < names.size() && names[j] != wanted[k]) ++j;
    if (j == names.size()) {
      throw std::runtime_error("'" + path + "' has no column '" + wanted[k] +
                               "' in its header: write theta_i,phi_i,theta_o,phi_o,brdf");
    }
    column[k] = j;
  }
  Samples s;
  double v[5];
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a file with CRLF line ends
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    for (int k = 0; k < 5; ++k) {
      try {
        if (column[k] >= cells.size()) throw std::invalid_argument("missing");
        const std::string& text = cells[column[k]];
        std::size_t used = 0;
        v[k] = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument("trailing characters");
      } catch (const std::logic_error&) {
        throw std::runtime_error("'" + path + "' line " + std::to_string(line_no) + ": the " +
                                 wanted[k] + " cell is not a number: fix or remove the line");
      }
    }
    const std::array<double, 3> l = direction(v[0], v[1]), e = direction(v[2], v[3]);
    if (l[2] <= 1e-12) continue;  // a light at the horizon gives no intensity
    double h[3] = {l[0] + e[0], l[1] + e[1], l[2] + e[2]};
    const double norm = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    for (double& c : h) c /= norm;
    s.hx.push_back(h[0]), s.hy.push_back(h[1]), s.hz.push_back(h[2]);
    s.cos_i.push_back(l[2]), s.target.push_back(v[4] * l[2]);
  }
  if (s.hx.empty()) throw std::runtime_error("'" + path + "' has no sample with theta_i < 90");
  return s;
}

int run(const std::string& data_path, const std::string& out_path) {
  const auto t0 = Clock::now();
  const Samples s = read_csv(data_path);
  const auto t1 = Clock::now();
  anisofit::textbook::Start start;
  for (std::size_t i = 0; i < s.hx.size(); ++i)
    start.add(s.hx[i], s.hy[i], s.hz[i], s.cos_i[i], s.target[i]);
  std::array<double, 4> x = start.start();
  ceres::Problem problem;
  for (std::size_t i = 0; i < s.hx.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<anisofit::textbook::SampleResidual, 1, 4>(
            new anisofit::textbook::SampleResidual{s.hx[i], s.hy[i], s.hz[i], s.cos_i[i],
                                                   s.target[i]}),
        nullptr, x.data());
  }
  anisofit::textbook::set_bounds(&problem, x.data());
  const ceres::Solver::Options options;  // Ceres's defaults
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const auto t2 = Clock::now();
  const nlohmann::json j = {
      {"program", "textbook_fit"},
      {"data", data_path},
      {"samples", s.hx.size()},
      {"a", x[0]},
      {"b", x[1]},
      {"c", 1.0},
      {"ks", x[2]},
      {"kd", x[3]},
      {"cost", summary.final_cost},
      {"iterations", static_cast<int>(summary.iterations.size()) - 1},
      {"converged", summary.termination_type == ceres::CONVERGENCE},
      {"linear_solver", ceres::LinearSolverTypeToString(summary.linear_solver_type_used)},
      {"threads", summary.num_threads_used},
      {"read_seconds", std::chrono::duration<double>(t1 - t0).count()},
      {"fit_seconds", std::chrono::duration<double>(t2 - t1).count()}};
  // Written beside the target and renamed over it: no half-written file.
  const std::string tmp = out_path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(1) << "\n";
    if (!out.flush()) throw std::runtime_error("cannot write '" + tmp + "': check the folder");
  }
  std::filesystem::rename(tmp, out_path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: textbook_fit SAMPLES.csv OUT.json\n");
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "textbook_fit: %s\n", e.what());
    return 1;
  }
}
