// The use case of `anisofit compare` and `anisofit demo`: load a sample file, compare the
// models (fit/selection.h) and write the report (report/report.h), saying what happens at
// each stage.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "fit/selection.h"
#include "io/formats.h"
#include "report/report.h"

namespace anisofit::app {

struct ComparisonRequest {
  std::string data_path;
  ReadOptions read;  // format and fit domain (io/formats.h)
  std::string out_dir;
  CompareOptions compare;
  ReportOptions report;
  // Called on the loaded samples before any fit, when set: what it throws ends the comparison
  // with nothing written (the command line's usage errors about the data).
  std::function<void(const Dataset&)> check_data;
};

// Where run_comparison says what it is doing. Each may be empty (nothing is said); each may be
// called from any thread, one call at a time.
struct ComparisonProgress {
  // A stage starting ("loading ...", "rendering ..."), a candidate done (its RMSE, BIC and
  // held-out RMSE, as soon as its fit and its folds are done), the comparison's time.
  ProgressFn line;
  // "warning: ..." lines (the reader's, the isotropic data's): said even when `line` is not.
  ProgressFn notice;
  // While the candidates are fitted: which ones, and which of their folds, are being fitted
  // now, as one line meant to replace the previous one; "" when the fitting is over.
  ProgressFn status;
};

struct ComparisonOutcome {
  ReportFiles report;
  std::vector<std::string> summary;  // summary_lines
  double load_seconds = 0.0, compare_seconds = 0.0, report_seconds = 0.0;
};

// Loads the sample file (read_dataset; its fit domain and warnings go into the report), runs
// compare_models (on the candidates plan_candidates gives, saying why when the list is
// limited) and writes the report, saying what it does through
// `progress`. Refuses an input that the report would replace, and an out_dir that exists and is not
// a directory before any fitting. Throws Error for a missing or malformed file (nothing is created
// then).
ComparisonOutcome run_comparison(const ComparisonRequest& request,
                                 const ComparisonProgress& progress);

// Throws Error if `input` is one of the files a report in `out_dir` writes or removes
// (report_owned_names, by device and inode): the report would replace its own input.
void refuse_input_among_report_files(const std::string& input, const std::string& out_dir);

// The line said when a candidate is done: "  takagi: RMSE 0.003531, BIC 9.4×10⁴, held-out
// RMSE 0.003532, 0.07 s" (its delta BIC is not known until every candidate is done).
std::string candidate_line(const Candidate& c);

// The status line of a comparison's event: "candidates 2/6 done | ohira (psi free) fold 3/5 |
// takagi-iso on every sample".
std::string status_line(const CompareEvent& e);

}  // namespace anisofit::app
