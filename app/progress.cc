#include "app/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>

#include "io/atomic_file.h"

namespace anisofit::app {
namespace {

// "\r" back to the line's start, "\x1b[K" erases to its end (ECMA-48 EL).
constexpr const char* kClear = "\r\x1b[K";

bool stderr_is_terminal() {
  if (!::isatty(STDERR_FILENO)) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::strcmp(term, "dumb") != 0;
}

}  // namespace

StderrProgress::StderrProgress(bool quiet)
    : quiet_(quiet), terminal_(!quiet && stderr_is_terminal()) {}

StderrProgress::~StderrProgress() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (shown_) write(kClear);
}

ComparisonProgress StderrProgress::sink() {
  ComparisonProgress p;
  p.notice = [this](const std::string& text) { notice(text); };
  if (quiet_) return p;
  p.line = [this](const std::string& text) { line(text); };
  if (terminal_) p.status = [this](const std::string& text) { status(text); };
  return p;
}

std::string StderrProgress::fitted_status() const {
  struct winsize ws {};
  std::size_t columns = 80;
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) columns = ws.ws_col;
  // One column short of the width: a line that fills the last column wraps on some terminals.
  const std::size_t room = columns > 1 ? columns - 1 : 1;
  if (status_.size() <= room) return status_;
  std::string s = status_.substr(0, room > 3 ? room - 3 : room);
  // Not in the middle of a UTF-8 sequence.
  while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
  if (!s.empty() && (static_cast<unsigned char>(s.back()) & 0x80)) s.pop_back();
  return room > 3 ? s + "..." : s;
}

void StderrProgress::write(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(STDERR_FILENO, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return;  // progress is not worth failing for
    done += static_cast<std::size_t>(n);
  }
}

void StderrProgress::line(const std::string& text) {
  if (quiet_) return;
  notice(text);
}

void StderrProgress::notice(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out = shown_ ? kClear : "";
  out += text + "\n";
  if (shown_) out += fitted_status() + "\x1b[K";
  write(out);
}

void StderrProgress::status(const std::string& text) {
  if (!terminal_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = text;
  if (text.empty()) {
    if (shown_) write(kClear);
    shown_ = false;
    return;
  }
  write("\r" + fitted_status() + "\x1b[K");
  shown_ = true;
}

void say_report(const ComparisonOutcome& outcome, const JsonRequest& json, StderrProgress& say) {
  if (!json.file.empty()) {
    write_file_atomically(json.file,
                          [&](std::ostream& os) { os << outcome.report.json.dump(2) << "\n"; });
    say.line("wrote " + json.file);
  }
  if (json.print) {
    say.line("wrote " + outcome.report.html);
    std::cout << outcome.report.json.dump(2) << "\n";
    return;
  }
  std::cout << outcome.report.html << "\n";
  for (const std::string& line : outcome.summary) std::cout << line << "\n";
}

}  // namespace anisofit::app
