#include "study/stability.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <iostream>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/format.h"
#include "io/atomic_file.h"
#include "io/json_util.h"
#include "study/false_alarms.h"
#include "study/stability_conditions.h"
#include "study/stability_map.h"
#include "study/stability_trial.h"

namespace anisofit::study {
namespace {

// The items of `all` named in `names`, in that order (all of them when `names` is empty).
template <typename T>
std::vector<T> select(const std::vector<T>& all, const std::vector<std::string>& names,
                      const char* what) {
  if (names.empty()) return all;
  std::vector<T> out;
  for (const std::string& n : names) {
    auto it = std::find_if(all.begin(), all.end(), [&](const T& x) { return x.name == n; });
    if (it == all.end()) {
      std::string known;
      for (const T& x : all) known += (known.empty() ? "'" : ", '") + x.name + "'";
      throw Error(std::string("unknown ") + what + " '" + n + "' (known: " + known + ")");
    }
    out.push_back(*it);
  }
  return out;
}

// Runs every (condition, method, seed); cells[condition][method].
CellGrid sweep(const std::vector<Condition>& conds, const std::vector<Method>& meths,
               const StabilityOptions& options) {
  struct Task {
    int ci, mi;
    std::uint64_t seed;
  };
  std::vector<Task> tasks;
  for (int ci = 0; ci < static_cast<int>(conds.size()); ++ci)
    for (int mi = 0; mi < static_cast<int>(meths.size()); ++mi)
      for (int s = 1; s <= options.seeds && applies(conds[ci], meths[mi]); ++s)
        tasks.push_back({ci, mi, static_cast<std::uint64_t>(s)});
  std::vector<Trial> trials(tasks.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  auto worker = [&] {
    for (std::size_t k = next++; k < tasks.size(); k = next++) {
      const Task& task = tasks[k];
      trials[k] = run_trial(conds[task.ci], meths[task.mi], task.seed);
      if (options.verbose) {
        std::lock_guard<std::mutex> lock(print);
        std::cerr << conds[task.ci].name << " | " << meths[task.mi].name << " | seed " << task.seed
                  << ": " << kOutcomeNames[static_cast<int>(trials[k].outcome)] << " ("
                  << format_fixed(trials[k].seconds, 3) << " s)\n      " << trials[k].detail
                  << "\n";
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < options.jobs; ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();

  CellGrid cells(conds.size(), std::vector<Cell>(meths.size()));
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    Cell& cell = cells[tasks[k].ci][tasks[k].mi];
    ++cell.counts[static_cast<int>(trials[k].outcome)];
    cell.warned += trials[k].warned ? 1 : 0;
    cell.seconds.push_back(trials[k].seconds);
    if (trials[k].outcome == Outcome::kSilent) cell.silent_seeds.push_back(tasks[k].seed);
  }
  return cells;
}

}  // namespace

void run_stability(const StabilityOptions& options) {
  if (options.seeds < 1) throw Error("--seeds must be at least 1");
  if (options.jobs < 1) throw Error("--jobs must be at least 1");
  const auto conds = select(conditions(), options.only_conditions, "condition");
  const auto meths = select(methods(), options.only_methods, "method");
  const auto cells = sweep(conds, meths, options);
  std::vector<AlarmCell> alarms;
  if (options.alarm_seeds > 0) {
    alarms = alarm_cells();
    count_alarms(&alarms, options.alarm_seeds, options.jobs);
  }
  if (!options.chart.empty()) {
    const std::string svg = draw_map(conds, meths, cells, options.seeds).document();
    write_file_atomically(options.chart, [&](std::ostream& out) { out << svg; });
  }
  if (!options.doc.empty()) {
    write_doc(options, conds, meths, cells, alarms.empty() ? std::string() : alarm_table(alarms));
  }
  Json json = to_json(conds, meths, cells, options.seeds);
  if (!alarms.empty()) {
    Json& a = json["false_alarms"];
    a = Json::array();
    for (const AlarmCell& cell : alarms) {
      Json row;
      row["design"] = cell.name;
      row["fits"] = cell.fits;
      for (const auto& [code, count] : cell.fired) row["fired"][code] = count;
      a.push_back(row);
    }
  }
  if (!options.json.empty()) {
    write_file_atomically(options.json, [&](std::ostream& out) { out << json.dump(2) << "\n"; });
  }
  if (options.print_json) {
    std::cout << json.dump(2) << "\n";
    return;
  }
  // A one-line summary per condition.
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    std::cout << conds[ci].name << ":";
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      std::cout << "  " << meths[mi].name << " " << cell_text(cells[ci][mi]);
    }
    std::cout << "\n";
  }
  if (!alarms.empty())
    std::cout << "\nFalse alarms on clean default fits:\n" << alarm_table(alarms);
}

}  // namespace anisofit::study
