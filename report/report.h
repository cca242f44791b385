// The model-comparison report: what `anisofit compare` and `anisofit demo` write.
//
// From a Dataset and the Selection of fit/selection.h, a report directory DIR receives
//   report.html           self-contained page (inline CSS, images as base64 data URIs, no
//                         external resource), every string from data or file names escaped;
//   report.json           selected_model, reason, models (each exactly fit_result_json of the
//                         candidate's fit plus label, heldout_rmse, heldout_stderr, delta_bic),
//                         noise_model, dataset, highlights, images, summary, options;
//   coverage.png          the measurement design: (theta_i, theta_o) and a polar plot of the
//                         view directions about the light's azimuth, regions coloured,
//                         grazing_same_side shaded;
//   slices_phi0.png,      BRDF of every candidate along in-plane and cross-plane slices at
//   slices_phi90.png      theta_i near 30, 60 and 80 deg, light along (phi_i = 0) or across
//                         (phi_i = 90) the scratches, measured samples near each slice as dots;
//   residuals.png         signed relative residual of each candidate over the half vector's
//                         (h_x, h_y), grazing_same_side samples outlined, with a colour bar;
//   region_errors.png     relative error by angular region for each candidate (log scale);
//   cylinder.exr/.png     the brushed cylinder (docs/models.md claim 1) under every candidate
//                         with a lobe, side by side (linear EXR, tone-mapped PNG with the
//                         rim marks of claim 1), the selected model first;
//   sphere.exr/.png       a sphere with straight brushing under the same models.
// docs/report.md says how to read each of them.
//
// Output is all or nothing (io/staged_dir.h): files are written into a staging folder beside
// DIR and put in place as a whole once every one is complete, so a reader sees the old report
// or the new one, never a mix. An existing DIR keeps files that are not part of a report;
// images that the previous report.json listed but the new report does not make are removed.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "fit/selection.h"
#include "io/formats.h"
#include "samples/dataset.h"

namespace anisofit {

// Receives one line of progress (no line end) at the start of each stage.
using ProgressFn = std::function<void(const std::string&)>;

struct ReportOptions {
  int render_size = 256;     // pixels of each render cell (square)
  int render_samples = 2;    // samples per pixel along each axis
  std::string command_line;  // how the report was made, shown in it (may be empty)
  std::string generator;     // e.g. "anisofit 0.1.0"
};

// What a report is made from. The pointers must outlive the call.
struct ReportInput {
  const Dataset* data = nullptr;
  const Selection* selection = nullptr;
  std::string data_path;                  // as the user gave it
  CompareOptions compare;                 // the options compare_models ran with
  std::vector<std::string> csv_warnings;  // from the sample file reader
};

struct ReportFiles {
  std::string dir;
  std::string html;  // DIR/report.html
  std::string json_path;
  nlohmann::json json;             // the content of report.json
  std::vector<std::string> files;  // every file written, names relative to DIR
};

// Writes the report into `dir` (created with its parents if missing) as described above.
// Throws Error (and leaves DIR as it was) if `dir` exists and is not a directory, or if
// anything cannot be written.
ReportFiles write_report(const ReportInput& input, const std::string& dir,
                         const ReportOptions& options, const ProgressFn& progress = nullptr);

// The three-line summary printed by the commands (no line ends):
//   1. the selected candidate and the reason sentence;
//   2. its key parameters (gauge-invariant quantities, psi when free, kd) +- standard errors;
//   3. where the models part: the region where the selected model and its main rival (the
//      best candidate of the other lobe type) differ most in relative error, with both.
std::vector<std::string> summary_lines(const Selection& selection);

// The candidate that is the selected one's main rival: the lowest-BIC candidate of the other
// lobe type (ohira for the takagi family and back; the best lobe candidate for lambert).
// -1 if there is none.
int main_rival(const Selection& selection);

struct ComparisonRequest {
  std::string data_path;
  ReadOptions read;  // format and fit domain (io/formats.h)
  std::string out_dir;
  CompareOptions compare;
  ReportOptions report;
};

struct ComparisonOutcome {
  ReportFiles report;
  std::vector<std::string> summary;  // summary_lines
  double load_seconds = 0.0, compare_seconds = 0.0, report_seconds = 0.0;
};

// Loads the sample file (read_dataset; its fit domain and warnings go into the report), runs
// compare_models (for isotropic data without an explicit member list, only lambert and
// takagi-iso, and the report says why) and writes the report, calling `progress` at
// each stage. Refuses an out_dir that exists and is not a directory before any fitting.
// Throws Error for a missing or malformed file (nothing is created then).
ComparisonOutcome run_comparison(const ComparisonRequest& request, const ProgressFn& progress);

// &, <, >, " and ' as character references.
std::string html_escape(std::string_view text);
// RFC 4648 base64 with padding.
std::string base64_encode(const std::vector<unsigned char>& bytes);

}  // namespace anisofit
