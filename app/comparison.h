// The use case of `anisofit compare` and `anisofit demo`: load a sample file, compare the
// models (fit/selection.h) and write the report (report/report.h), saying what happens at
// each stage.
#pragma once

#include <string>
#include <vector>

#include "fit/selection.h"
#include "report/report.h"

namespace anisofit::app {

struct ComparisonRequest {
  std::string data_path;
  std::string out_dir;
  CompareOptions compare;
  ReportOptions report;
};

struct ComparisonOutcome {
  ReportFiles report;
  std::vector<std::string> summary;  // summary_lines
  double load_seconds = 0.0, compare_seconds = 0.0, report_seconds = 0.0;
};

// Loads the sample file, runs compare_models and writes the report, calling `progress` at
// each stage. Refuses an out_dir that exists and is not a directory before any fitting.
// Throws Error for a missing or malformed file (nothing is created then).
ComparisonOutcome run_comparison(const ComparisonRequest& request, const ProgressFn& progress);

}  // namespace anisofit::app
