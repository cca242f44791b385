// What `compare` and `demo` print on standard error while they work (docs/report.md,
// "Progress"): a line per stage and one per candidate as soon as it is done; on a terminal
// also a status line, rewritten in place, naming the candidates and folds being fitted;
// with --quiet only warnings and errors.
#pragma once

#include <mutex>
#include <string>

#include "app/comparison.h"
#include "app/conventions.h"

namespace anisofit::app {

class StderrProgress {
 public:
  // The status line is drawn only when standard error is a terminal that understands
  // "\x1b[K" (TERM is not "dumb"); `quiet` leaves only the notices.
  explicit StderrProgress(bool quiet);
  ~StderrProgress();  // clears the status line
  StderrProgress(const StderrProgress&) = delete;
  StderrProgress& operator=(const StderrProgress&) = delete;

  // Calls this object's line, notice and status (which must outlive the calls).
  ComparisonProgress sink();

  void line(const std::string& text);    // dropped when quiet
  void notice(const std::string& text);  // always
  void status(const std::string& text);  // terminal only; "" clears it

  bool terminal() const { return terminal_; }

 private:
  // The status line as drawn: cut to the terminal's width, so that it never wraps.
  std::string fitted_status() const;
  void write(const std::string& bytes);

  bool quiet_ = false;
  bool terminal_ = false;
  bool shown_ = false;  // a status line is on the screen
  std::string status_;
  std::mutex mutex_;
};

// What compare and demo say once the report is written: with --json-out the report's JSON to
// that file; on stdout the report's JSON (--json) or the report's path and the summary.
void say_report(const ComparisonOutcome& outcome, const JsonRequest& json, StderrProgress& say);

}  // namespace anisofit::app
