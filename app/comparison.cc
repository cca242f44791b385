#include "app/comparison.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "core/error.h"
#include "core/format.h"
#include "io/atomic_file.h"
#include "io/formats.h"

namespace anisofit::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string strip_trailing_separators(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

void refuse_input_among_report_files(const std::string& input, const std::string& out_dir) {
  if (input == "-") return;
  const fs::path dir(strip_trailing_separators(out_dir));
  for (const std::string& name : report_owned_names(dir.string())) {
    const fs::path out = dir / name;
    std::error_code ec;
    if (fs::exists(fs::symlink_status(out, ec)) && same_file(out.string(), input)) {
      throw Error("the input '" + input + "' is '" + out.string() +
                  "', a file the report writes there: refusing to overwrite an input (move it "
                  "out of the report folder, or choose another --out)");
    }
  }
}

std::string candidate_line(const Candidate& c) {
  return "  " + c.label + ": RMSE " + format_sig(c.fit.rmse, 4) + ", BIC " +
         format_rounded(c.fit.bic) +
         (std::isfinite(c.heldout_rmse) ? ", held-out RMSE " + format_sig(c.heldout_rmse, 4)
                                        : std::string()) +
         ", " + format_fixed(c.fit.seconds, 2) + " s" + (c.fit.converged ? "" : ", NOT converged");
}

std::string status_line(const CompareEvent& e) {
  std::string s = "candidates " + std::to_string(e.candidates_done) + "/" +
                  std::to_string(e.candidates) + " done";
  std::string noise;
  for (const CompareTask& t : e.running) {
    switch (t.kind) {
      case CompareTask::Kind::kNoise:
        noise += (noise.empty() ? "" : ", ") + t.label;
        break;
      case CompareTask::Kind::kWeights:
        break;  // a moment's work
      case CompareTask::Kind::kFit:
        s += " | " + t.label + " on every sample";
        break;
      case CompareTask::Kind::kFold:
        s +=
            " | " + t.label + " fold " + std::to_string(t.fold + 1) + "/" + std::to_string(e.folds);
        break;
    }
  }
  if (!noise.empty()) s += " | noise model from " + noise + ", unweighted";
  return s;
}

ComparisonOutcome run_comparison(const ComparisonRequest& request, const ComparisonProgress& sink) {
  const ProgressFn& progress = sink.line;
  ComparisonOutcome outcome;
  {
    std::error_code ec;
    const fs::file_status st = fs::status(strip_trailing_separators(request.out_dir), ec);
    if (fs::exists(st) && !fs::is_directory(st)) {
      throw Error("--out '" + request.out_dir + "' exists and is not a directory");
    }
  }
  refuse_input_among_report_files(request.data_path, request.out_dir);
  // The file's content, for a batch to tell a changed file from a current report: its
  // SHA-256 computed by the reader from the bytes it parses.
  std::uintmax_t data_bytes = 0;
  {
    std::error_code ec;
    if (request.data_path != "-" && fs::is_regular_file(request.data_path, ec)) {
      data_bytes = fs::file_size(request.data_path, ec);
    }
  }
  auto t0 = Clock::now();
  if (progress) progress("loading " + request.data_path + "...");
  ReadReport csv;
  ReadOptions read = request.read;
  read.sha256 = true;
  const Dataset data = read_dataset(request.data_path, read, &csv);
  const std::string data_sha256 = csv.sha256;
  outcome.load_seconds = seconds_since(t0);
  try {
    validate_folds(request.compare.folds, data.size());  // before any fit
  } catch (const Error& e) {
    throw Error("--" + std::string(e.what()) + " ('" + request.data_path + "')");
  }
  if (request.check_data) request.check_data(data);
  if (progress) {
    progress("loaded " + std::to_string(data.size()) + " samples, " +
             std::to_string(data.channels) + (data.channels == 1 ? " channel" : " channels") +
             (data.has_sigma ? ", with sigma" : ", no sigma") + " (" +
             format_fixed(outcome.load_seconds, 2) + " s)");
  }
  if (sink.notice) {
    for (const std::string& w : csv.warnings) sink.notice("warning: " + w);
  }
  if (progress && (csv.format != "csv" || csv.kept != csv.records)) progress(csv.domain);
  if (progress) {
    for (const std::string& c : csv.checks) progress(c);
  }

  CompareOptions compare = request.compare;
  std::vector<std::string> notes = csv.checks;
  notes.insert(notes.end(), csv.warnings.begin(), csv.warnings.end());
  if (csv.format != "csv" || csv.kept != csv.records) notes.insert(notes.begin(), csv.domain);
  // What compare_models will fit (it applies the same plan; the report gets its notes).
  const CandidatePlan plan = plan_candidates(data, compare);
  if (sink.notice) {
    for (const std::string& n : plan.notes) sink.notice("warning: " + n);
  }
  if (progress) {
    if (!data.has_sigma)
      progress("estimating the noise model from takagi and ohira with psi free...");
    std::string list;
    for (const CandidateSpec& c : plan.candidates) list += (list.empty() ? "" : ", ") + c.label;
    progress("fitting " + std::to_string(plan.candidates.size()) + " candidates (" + list + ")" +
             (compare.folds >= 2 ? ", each refitted on " + std::to_string(compare.folds) +
                                       " folds for its held-out error"
                                 : std::string()) +
             "...");
  }
  if (progress || sink.status) {
    compare.progress = [&](const CompareEvent& e) {
      if (progress && e.kind == CompareEvent::Kind::kCandidateDone)
        progress(candidate_line(*e.candidate));
      if (progress && e.kind == CompareEvent::Kind::kCandidateFailed)
        progress("  " + e.failed->label + ": failed: " + e.failed->error);
      if (sink.status) sink.status(status_line(e));
    };
  }
  t0 = Clock::now();
  Selection sel;
  try {
    sel = compare_models(data, compare);
  } catch (...) {
    if (sink.status) sink.status("");
    throw;
  }
  if (sink.status) sink.status("");
  compare.progress = nullptr;  // the report keeps the options, not the display
  outcome.compare_seconds = seconds_since(t0);
  if (progress) progress("compared in " + format_fixed(outcome.compare_seconds, 1) + " s");

  ReportInput input;
  input.data = &data;
  input.selection = &sel;
  input.data_path = request.data_path;
  input.compare = compare;
  input.csv_warnings = notes;
  input.data_sha256 = data_sha256;
  input.data_bytes = data_bytes;
  input.measured = open_measured_function(request.data_path, request.read);
  t0 = Clock::now();
  outcome.report = write_report(input, request.out_dir, request.report, progress);
  outcome.report_seconds = seconds_since(t0);
  outcome.summary = summary_lines(sel);
  return outcome;
}

}  // namespace anisofit::app
