// The stability study: the map of where each fitting method fails (docs/stability.md).
//
// Hard conditions (ill-posed designs, weak or dirty data, bad starts, data made by other
// models; study/stability_conditions.h) are each synthesised over many seeds and fitted by
// each method (residual space, loss, psi free or held, a user start or none) through the
// public fit(). Every fit is classified against the truth (study/stability_verdict.h):
// right, within its errors, warned, refused with an error, or silently wrong.
//
// `anisofit stability` (app/cmd_stability.cc) is its command line;
// `bash scripts/stability.sh` regenerates the doc and its chart.
#pragma once

#include <string>
#include <vector>

namespace anisofit::study {

struct StabilityOptions {
  int seeds = 10;  // seeds 1 .. seeds per (condition, method) cell; at least 1
  int jobs = 1;    // fits run at once, each on one thread; at least 1
  // > 0: also the false-alarm table (study/false_alarms.h) over this many seeds a cell.
  int alarm_seeds = 0;
  bool verbose = false;  // describe every fit on stderr as it ends

  // Only these conditions and methods, by name and in this order; empty: every one.
  std::vector<std::string> only_conditions, only_methods;

  // The outputs, each written atomically; empty: not written.
  std::string doc;    // the map as Markdown
  std::string chart;  // the map's chart (SVG), linked by the doc
  std::string json;   // the counts as JSON
  // The counts as JSON on standard output instead of the summary.
  bool print_json = false;
};

// Runs every (condition, method, seed) of the selection, writes the outputs asked for
// (each file atomically) and a one-line summary per condition on stdout (or, with print_json,
// the JSON). Throws Error for a
// count below 1 or an unknown name (the message lists the known ones), before any fit.
void run_stability(const StabilityOptions& options);

}  // namespace anisofit::study
