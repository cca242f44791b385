#include "study/false_alarms.h"

#include <algorithm>
#include <atomic>
#include <set>
#include <sstream>
#include <thread>

#include "core/warning.h"
#include "fit/solver.h"

namespace anisofit::study {

std::vector<std::string> alarm_codes() {
  std::vector<std::string> out;
  for (const WarningCode c :
       {WarningCode::kHeavyTails, WarningCode::kResidualsConcentrated,
        WarningCode::kLobeNotSignificant, WarningCode::kPsiHeldMisfits, WarningCode::kKaHeldMisfits,
        WarningCode::kSigmaInconsistent, WarningCode::kSaturated, WarningCode::kLightScaleDiffers,
        WarningCode::kAngleOffset}) {
    out.emplace_back(warning_code_name(c));
  }
  return out;
}

std::vector<AlarmCell> alarm_cells() {
  std::vector<AlarmCell> out;
  auto add = [&](std::string name, DesignKind kind, std::size_t count) -> AlarmCell& {
    AlarmCell c;
    c.name = std::move(name);
    c.design.kind = kind;
    c.design.count = count;
    c.design.rings = 8;
    c.noise.relative = 0.03;
    out.push_back(std::move(c));
    return out.back();
  };
  for (const std::size_t n : {30, 60, 200, 2000, 20000, 200000, 1000000}) {
    add("random, " + std::to_string(n) + " samples", DesignKind::kRandom, n);
  }
  add("grid (15 deg, 30 deg)", DesignKind::kGrid, 0);
  add("planes (5 deg scans, 3 azimuths)", DesignKind::kPlanes, 0);
  add("halfdiff (8 rings)", DesignKind::kHalfDiff, 0);
  add("utia (6561 directions)", DesignKind::kUtia, 0);
  AlarmCell& lights = add("4 fixed lights, 400 samples", DesignKind::kLights, 400);
  lights.design.light_theta = {30.0, 50.0};
  lights.design.plane_phi_i = {0.0, 90.0};
  AlarmCell& sigma = add("random, 2000 samples, sigma in the file", DesignKind::kRandom, 2000);
  sigma.noise.record_sigma = true;
  return out;
}

void count_alarms(std::vector<AlarmCell>* cells, int seeds, int jobs) {
  ModelParams truth = ModelParams::defaults(Lobe::kTakagi);
  truth.s1 = 0.1, truth.s2 = 0.4, truth.s3 = 1.0, truth.ks[0] = 0.8, truth.kd[0] = 0.1;
  const std::vector<std::string> codes = alarm_codes();
  const std::set<std::string> counted(codes.begin(), codes.end());
  struct Task {
    std::size_t cell;
    int seed;
  };
  std::vector<Task> tasks;
  for (std::size_t c = 0; c < cells->size(); ++c) {
    for (int s = 1; s <= seeds; ++s) tasks.push_back({c, s});
  }
  std::vector<std::vector<std::string>> fired(tasks.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < tasks.size(); k = next++) {
      const AlarmCell& cell = (*cells)[tasks[k].cell];
      const Dataset d = synthesize(truth, cell.design, cell.noise, tasks[k].seed);
      FitOptions o;  // the default fit
      o.threads = 1;
      for (const Warning& w : fit(d, o).warnings) {
        const std::string code(warning_code_name(w.code));
        if (counted.count(code) &&
            std::find(fired[k].begin(), fired[k].end(), code) == fired[k].end()) {
          fired[k].push_back(code);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (AlarmCell& cell : *cells) {
    cell.fits = 0;
    cell.fired.clear();
    for (const std::string& code : codes) cell.fired[code] = 0;
  }
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    AlarmCell& cell = (*cells)[tasks[k].cell];
    ++cell.fits;
    for (const std::string& code : fired[k]) ++cell.fired[code];
  }
}

std::string alarm_table(const std::vector<AlarmCell>& cells) {
  const std::vector<std::string> codes = alarm_codes();
  std::ostringstream o;
  o << "| design |";
  for (const std::string& c : codes) o << " " << c << " |";
  o << "\n|---|";
  for (std::size_t i = 0; i < codes.size(); ++i) o << "---:|";
  o << "\n";
  for (const AlarmCell& cell : cells) {
    o << "| " << cell.name << " |";
    for (const std::string& c : codes) {
      const auto it = cell.fired.find(c);
      o << " " << (it == cell.fired.end() ? 0 : it->second) << " |";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace anisofit::study
