// The whole command against the fit alone: what a user times. For each size, one sample file
// of model T (fit_bench --write-data: the benchmark's data, no synth manifest beside it) is
// fitted by three whole programs, each started in a process of its own:
//   anisofit          build-bench/anisofit fit FILE --model takagi --json-out OUT.json
//   textbook Ceres    build-bench/textbook_fit FILE OUT.json (bench/textbook_fit.cc)
//   pandas + scipy    python3 bench/scipy_fit.py --whole FILE OUT.json
// and, for comparison, anisofit's fit alone on the same samples in memory (fit_bench --sizes N
// --memory --json OUT.json: one default fit in a fresh process, its own wall and CPU time).
// The runs are interleaved (every program at every size once, then again, the order of the
// programs turned by one each repeat), so the load of a shared machine falls on all alike;
// each number is the median of the repeats. Each process is timed by the wall clock around
// it (start to exit), its CPU time (user + system) and peak resident memory from wait4's
// rusage. Each program's JSON gives its parameters (checked against the truth: the largest
// relative error of a/c, b/c, ks*c) and its own read and fit seconds.
//
//   whole_command --work DIR [--sizes 10000,100000,1000000,10000000] [--repeats 3]
//                 [--largest-repeats N] [--csv FILE] [--chart FILE.svg] [--markdown FILE]
//                 [--bin DIR] [--python PATH] [--scipy PATH]
//   --work             folder for the sample files and the programs' outputs and logs
//   --largest-repeats  repeats at the largest size (default: --repeats)
//   --bin              folder of anisofit, textbook_fit and fit_bench (default: this program's)
//   --python, --scipy  the interpreter (default /usr/bin/python3) and bench/scipy_fit.py
// Numbers are printed, never asserted.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/format.h"
#include "io/atomic_file.h"
#include "report/charts.h"

extern char** environ;

namespace anisofit {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTrueA = 0.08, kTrueB = 0.3, kTrueKs = 1.0;  // fit_bench's data
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Usage {
  double wall = 0, cpu = 0, peak_mib = 0;
};

// Runs argv (argv[0] a path) with stdout and stderr into `log`; throws unless it exits with
// `expected`.
Usage run_process(const std::vector<std::string>& argv, const std::string& log, int expected = 0) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const auto t0 = Clock::now();
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw Error("cannot start '" + argv[0] + "': " + std::strerror(rc) +
                " (build it, or give its folder with --bin)");
  }
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw Error(std::string("wait4 failed: ") + std::strerror(errno));
  }
  Usage u;
  u.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto sec = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  u.cpu = sec(usage.ru_utime) + sec(usage.ru_stime);
  u.peak_mib = usage.ru_maxrss / 1024.0;  // kilobytes on Linux
  if (!WIFEXITED(status) || WEXITSTATUS(status) != expected) {
    std::string command;
    for (const std::string& a : argv) command += (command.empty() ? "" : " ") + a;
    throw Error("'" + command + "' failed (" +
                (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                   : "killed by signal " + std::to_string(WTERMSIG(status))) +
                "): its output is in " + log);
  }
  return u;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  if (!nlohmann::json::accept(ss.str())) throw Error("'" + path + "' is not JSON");
  return nlohmann::json::parse(ss.str());
}

// What one run of a program gives besides its usage: its own read and fit seconds and the
// largest relative error of a/c, b/c, ks*c against the truth.
struct Inner {
  double read = kNaN, fit = kNaN, error = kNaN;
};

double truth_error(double a_c, double b_c, double ks_c) {
  return std::max(
      {std::fabs(a_c / kTrueA - 1), std::fabs(b_c / kTrueB - 1), std::fabs(ks_c / kTrueKs - 1)});
}

struct Program {
  std::string name;  // as in the CSV, the table and the chart's legend
  bool whole;        // a whole program (false: the fit alone, from fit_bench)
  std::function<std::vector<std::string>(const std::string& data, std::size_t n,
                                         const std::string& out)>
      command;
  std::function<Inner(const nlohmann::json&)> inner;
};

std::vector<Program> programs(const std::string& bin, const std::string& python,
                              const std::string& scipy) {
  const std::string anisofit = bin + "/anisofit", textbook = bin + "/textbook_fit",
                    fit_bench = bin + "/fit_bench";
  // The fits of c = 1 (textbook, scipy): a, b, ks are the invariants themselves.
  const auto plain = [](const nlohmann::json& j) {
    Inner in;
    in.read = j.at("read_seconds").get<double>(), in.fit = j.at("fit_seconds").get<double>();
    in.error =
        truth_error(j.at("a").get<double>(), j.at("b").get<double>(), j.at("ks").get<double>());
    return in;
  };
  return {
      {"anisofit fit", true,
       [anisofit](const std::string& data, std::size_t, const std::string& out) {
         return std::vector<std::string>{anisofit, "fit",        data, "--model",
                                         "takagi", "--json-out", out};
       },
       [](const nlohmann::json& j) {
         Inner in;
         in.read = j.at("load_seconds").get<double>(), in.fit = j.at("seconds").get<double>();
         const nlohmann::json& v = j.at("invariants");
         in.error = truth_error(v.at("a/c").get<double>(), v.at("b/c").get<double>(),
                                v.at("ks*c").get<double>());
         return in;
       }},
      {"textbook Ceres", true,
       [textbook](const std::string& data, std::size_t, const std::string& out) {
         return std::vector<std::string>{textbook, data, out};
       },
       plain},
      {"pandas + scipy", true,
       [python, scipy](const std::string& data, std::size_t, const std::string& out) {
         return std::vector<std::string>{python, scipy, "--whole", data, out};
       },
       plain},
      {"anisofit fit alone (fit_bench)", false,
       [fit_bench](const std::string&, std::size_t n, const std::string& out) {
         return std::vector<std::string>{fit_bench,  "--sizes", std::to_string(n),
                                         "--memory", "--json",  out};
       },
       [](const nlohmann::json& j) {
         Inner in;
         in.fit = j.at("wall_s").get<double>();
         in.error = j.at("max_invariant_error").get<double>();
         return in;
       }},
  };
}

// What starting each program costs with nothing to do: the process's start and exit alone.
struct StartCommand {
  std::string name;
  std::vector<std::string> argv;
  int status = 0;  // its exit status
};

std::vector<StartCommand> start_commands(const std::string& bin, const std::string& python) {
  return {{"`anisofit --version`", {bin + "/anisofit", "--version"}},
          {"`textbook_fit` (its usage message)", {bin + "/textbook_fit"}, 2},
          {"`python3 -c \"import numpy, pandas, scipy.optimize\"`",
           {python, "-c", "import numpy, pandas, scipy.optimize"}}};
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Runs {
  std::vector<double> wall, cpu, peak, read, fit, error;
};

struct Row {
  std::size_t samples = 0;
  std::string program;
  bool whole = true;
  int runs = 0;
  double wall = 0, wall_min = 0, wall_max = 0, cpu = 0, peak = kNaN, read = kNaN, fit = kNaN,
         error = kNaN, ratio = kNaN;
};

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

std::string power_label(std::size_t n) {
  int e = 0;
  std::size_t m = n;
  while (m >= 10 && m % 10 == 0) m /= 10, ++e;
  return m == 1 ? "10^" + std::to_string(e) : std::to_string(n);
}

std::string cell(double v, int digits = 3) { return std::isfinite(v) ? format_sig(v, digits) : ""; }

// Seconds for the text: 3 significant digits below 1 s, "1.00" rather than "1" above.
std::string seconds(double v) {
  return v >= 10 ? format_fixed(v, 1) : v >= 1 ? format_fixed(v, 2) : format_sig(v, 3);
}

void write_csv(const std::string& path, const std::vector<Row>& rows) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "samples,program,runs,wall_s,wall_min_s,wall_max_s,cpu_s,peak_rss_mib,"
           "wall_over_anisofit,read_s,fit_s,max_invariant_error\n";
    for (const Row& r : rows) {
      out << r.samples << ",\"" << r.program << "\"," << r.runs << ',' << cell(r.wall, 4) << ','
          << cell(r.wall_min, 4) << ',' << cell(r.wall_max, 4) << ',' << cell(r.cpu, 4) << ','
          << cell(r.peak, 4) << ',' << cell(r.ratio, 3) << ',' << cell(r.read, 4) << ','
          << cell(r.fit, 4) << ',' << cell(r.error, 3) << '\n';
    }
  });
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

void write_chart(const std::string& path, const std::vector<Row>& rows) {
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const Row& r : rows) {
    xmin = std::min(xmin, static_cast<double>(r.samples));
    xmax = std::max(xmax, static_cast<double>(r.samples));
    ymin = std::min(ymin, r.wall_min), ymax = std::max(ymax, r.wall_max);
  }
  charts::Plot plot;
  plot.width = 900, plot.height = 620;
  plot.title = "Model T: the whole command against the fit alone, wall time against samples";
  plot.notes = {
      "each program in a process of its own: start, read the CSV, fit, write JSON; "
      "median of the repeats, bars their range",
      "the fit alone: anisofit's default fit of the same samples in memory (fit_bench); "
      "labels: wall time over anisofit's whole command"};
  plot.x = {"samples (log scale)", xmin / 2, xmax * 2, charts::Scale::kLog, {}, {}};
  plot.y = {"wall time (s, log scale)",
            std::pow(10.0, std::floor(std::log10(ymin))),
            std::pow(10.0, std::ceil(std::log10(ymax))),
            charts::Scale::kLog,
            {},
            {}};
  plot.legend = charts::LegendPlace::kTopLeft;
  // The colours of fit_bench's chart: anisofit blue, textbook red, scipy orange.
  struct Look {
    charts::Colour colour;
    charts::Stroke stroke;
    charts::Marker marker;
  };
  const std::map<std::string, Look> looks = {
      {"anisofit fit", {charts::rgb(20, 90, 180), charts::Stroke::kSolid, charts::Marker::kCircle}},
      {"textbook Ceres",
       {charts::rgb(200, 40, 40), charts::Stroke::kDashed, charts::Marker::kTriangle}},
      {"pandas + scipy",
       {charts::rgb(230, 140, 0), charts::Stroke::kDashed, charts::Marker::kDiamond}},
      {"anisofit fit alone (fit_bench)",
       {charts::rgb(110, 170, 240), charts::Stroke::kDotted, charts::Marker::kSquare}}};
  std::vector<std::string> order;
  for (const Row& r : rows) {
    if (std::find(order.begin(), order.end(), r.program) == order.end()) order.push_back(r.program);
  }
  for (const std::string& name : order) {
    charts::Series s;
    s.name = name + (name.find("alone") == std::string::npos ? " (whole command)" : "");
    for (const Row& r : rows) {
      if (r.program != name) continue;
      s.x.push_back(static_cast<double>(r.samples)), s.y.push_back(r.wall);
      s.y_low.push_back(r.wall_min), s.y_high.push_back(r.wall_max);
      std::string title =
          name + ", " + power_label(r.samples) + " samples: " + format_sig(r.wall, 3) +
          " s wall, " + format_sig(r.cpu, 3) + " s CPU (median of " + std::to_string(r.runs) + ")";
      if (std::isfinite(r.ratio) && r.program != "anisofit fit")
        title += ", " + format_sig(r.ratio, 3) + "× anisofit's whole command";
      s.point_titles.push_back(title);
    }
    const Look& look = looks.count(name) ? looks.at(name) : looks.at("anisofit fit");
    s.colour = look.colour, s.stroke = look.stroke, s.marker = look.marker;
    s.marker_radius = 5, s.thickness = 2;
    plot.series.push_back(s);
  }
  // The ratio to anisofit's whole command beside each peer's marker.
  for (const Row& r : rows) {
    if (!r.whole || r.program == "anisofit fit" || !std::isfinite(r.ratio)) continue;
    plot.labels.push_back({static_cast<double>(r.samples) * 1.15, r.wall / 1.25,
                           format_sig(r.ratio, 2) + "×", looks.at(r.program).colour, 12,
                           charts::Align::kLeft});
  }
  const std::string svg = charts::draw(plot).document();
  write_file_atomically(path, [&](std::ostream& out) { out << svg; });
  std::fprintf(stderr, "wrote %s\n", path.c_str());
}

const Row* find_row(const std::vector<Row>& rows, std::size_t n, const std::string& program) {
  for (const Row& r : rows)
    if (r.samples == n && r.program == program) return &r;
  return nullptr;
}

std::string markdown(const std::vector<Row>& rows, std::size_t quoted, int repeats,
                     int largest_repeats, std::size_t largest, const std::string& load_before,
                     const std::vector<StartCommand>& starts,
                     const std::vector<std::vector<double>>& start_walls) {
  std::ostringstream h;
  h << "Machine: " << std::thread::hardware_concurrency() << " hardware threads, " << cpu_model()
    << "; median of " << repeats << " interleaved repeats";
  if (largest_repeats != repeats)
    h << " (" << largest_repeats << " at " << power_label(largest) << " samples)";
  h << "; 1-minute load average " << load_before << " at the start, " << load_average()
    << " at the end.\n\n";
  const Row* a = find_row(rows, quoted, "anisofit fit");
  const Row* t = find_row(rows, quoted, "textbook Ceres");
  const Row* s = find_row(rows, quoted, "pandas + scipy");
  if (a && t && s) {
    h << "anisofit's whole fit of " << power_label(quoted) << " rows is "
      << format_fixed(t->ratio, 1) << "× less wall time than the textbook Ceres program and "
      << format_fixed(s->ratio, 1) << "× than pandas + scipy (" << seconds(a->wall) << " s against "
      << seconds(t->wall) << " s and " << seconds(s->wall) << " s).\n\n";
  }
  h << "| samples | program | wall s | CPU s | peak RSS MiB | wall ÷ anisofit's | read s | "
       "fit s | error vs truth |\n|---:|:---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Row& r : rows) {
    h << "| " << power_label(r.samples) << " | " << r.program << " | " << seconds(r.wall) << " | "
      << seconds(r.cpu) << " | " << (std::isfinite(r.peak) ? format_fixed(r.peak, 0) : "—") << " | "
      << (std::isfinite(r.ratio) ? format_sig(r.ratio, 3) + "×" : "—") << " | "
      << (std::isfinite(r.read) ? cell(r.read) : "—") << " | " << cell(r.fit) << " | "
      << format_sig(r.error, 2) << " |\n";
  }
  h << "\nStarting and exiting with nothing to do (wall, median of " << repeats << "):";
  for (std::size_t k = 0; k < starts.size(); ++k) {
    h << (k ? "; " : " ") << starts[k].name << " " << format_sig(median(start_walls[k]), 2) << " s";
  }
  h << ".\n";
  return h.str();
}

int run(int argc, char** argv) {
  std::vector<std::size_t> sizes = {10000, 100000, 1000000, 10000000};
  int repeats = 3, largest_repeats = -1;
  std::string work, csv, chart, md_path, python = "/usr/bin/python3";
  std::string bin = fs::canonical("/proc/self/exe").parent_path().string();
  std::string scipy = std::string(ANISOFIT_SOURCE_DIR) + "/bench/scipy_fit.py";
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
    } else if (a == "--largest-repeats") {
      largest_repeats = std::stoi(value());
    } else if (a == "--work") {
      work = value();
    } else if (a == "--csv") {
      csv = value();
    } else if (a == "--chart") {
      chart = value();
    } else if (a == "--markdown") {
      md_path = value();
    } else if (a == "--bin") {
      bin = value();
    } else if (a == "--python") {
      python = value();
    } else if (a == "--scipy") {
      scipy = value();
    } else {
      throw Error("unknown argument " + a + " (see the header of bench/whole_command.cc)");
    }
  }
  if (work.empty()) throw Error("--work DIR is required (a folder for the files and outputs)");
  if (sizes.empty() || repeats < 1) throw Error("--sizes and --repeats need positive values");
  if (largest_repeats < 0) largest_repeats = repeats;
  if (largest_repeats < 1 || largest_repeats > repeats)
    throw Error("--largest-repeats must be between 1 and --repeats");
  std::sort(sizes.begin(), sizes.end());
  fs::create_directories(work);
  const std::vector<Program> progs = programs(bin, python, scipy);
  const std::vector<StartCommand> starts = start_commands(bin, python);
  std::vector<std::vector<double>> start_walls(starts.size());

  std::map<std::size_t, std::string> data;
  for (std::size_t n : sizes) {
    data[n] = work + "/samples-" + std::to_string(n) + ".csv";
    std::fprintf(stderr, "[%s samples] writing %s...\n", power_label(n).c_str(), data[n].c_str());
    run_process({bin + "/fit_bench", "--sizes", std::to_string(n), "--write-data", data[n]},
                work + "/write-" + std::to_string(n) + ".log");
  }
  const std::string load_before = load_average();
  std::map<std::pair<std::size_t, std::string>, Runs> runs;
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t n : sizes) {
      if (n == sizes.back() && r >= largest_repeats) continue;
      for (std::size_t k = 0; k < progs.size(); ++k) {
        const Program& p = progs[(k + r) % progs.size()];
        const std::string tag = std::to_string(n) + "-" + std::to_string((k + r) % progs.size());
        const std::string out = work + "/out-" + tag + ".json";
        std::fprintf(stderr, "[%s samples] repeat %d/%d: %s\n", power_label(n).c_str(), r + 1,
                     repeats, p.name.c_str());
        fs::remove(out);
        const Usage u = run_process(p.command(data[n], n, out), work + "/run-" + tag + ".log");
        const Inner in = p.inner(read_json(out));
        Runs& m = runs[{n, p.name}];
        m.wall.push_back(p.whole ? u.wall : in.fit);
        m.cpu.push_back(p.whole ? u.cpu : read_json(out).at("cpu_s").get<double>());
        m.peak.push_back(p.whole ? u.peak_mib : kNaN);
        m.read.push_back(in.read), m.fit.push_back(in.fit), m.error.push_back(in.error);
      }
    }
    for (std::size_t k = 0; k < starts.size(); ++k) {
      const std::string log = work + "/start-" + std::to_string(k) + ".log";
      start_walls[k].push_back(run_process(starts[k].argv, log, starts[k].status).wall);
    }
  }
  std::vector<Row> rows;
  for (std::size_t n : sizes) {
    for (const Program& p : progs) {
      const Runs& m = runs.at({n, p.name});
      Row row;
      row.samples = n, row.program = p.name, row.whole = p.whole;
      row.runs = static_cast<int>(m.wall.size());
      row.wall = median(m.wall), row.cpu = median(m.cpu);
      row.wall_min = *std::min_element(m.wall.begin(), m.wall.end());
      row.wall_max = *std::max_element(m.wall.begin(), m.wall.end());
      if (p.whole) row.peak = median(m.peak);
      row.read = median(m.read), row.fit = median(m.fit), row.error = median(m.error);
      rows.push_back(row);
    }
  }
  for (Row& r : rows) {
    const Row* a = find_row(rows, r.samples, "anisofit fit");
    if (a) r.ratio = r.wall / a->wall;
  }
  const std::size_t quoted =
      std::count(sizes.begin(), sizes.end(), 1000000) ? 1000000 : sizes.back();
  const std::string md = markdown(rows, quoted, repeats, largest_repeats, sizes.back(), load_before,
                                  starts, start_walls);
  std::printf("%s", md.c_str());
  if (!md_path.empty()) write_file_atomically(md_path, [&](std::ostream& out) { out << md; });
  if (!csv.empty()) write_csv(csv, rows);
  if (!chart.empty()) write_chart(chart, rows);
  return 0;
}

}  // namespace
}  // namespace anisofit

int main(int argc, char** argv) {
  try {
    return anisofit::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "whole_command: %s\n", e.what());
    return 1;
  }
}
