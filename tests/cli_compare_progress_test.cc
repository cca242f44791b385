// What `anisofit compare` says while it works, through the built binary: on a pipe one line
// per candidate as soon as it is done, before the comparison's time; on a terminal also a
// status line rewritten in place naming the candidates and folds being fitted; with --quiet
// nothing but warnings; and the same numbers on one thread as on two.
#include <fcntl.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_test_util.h"

namespace anisofit::testing {
namespace {

const std::vector<std::string> kLabels = {"lambert", "takagi-iso",        "takagi",
                                          "ohira",   "takagi (psi free)", "ohira (psi free)"};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The candidate a progress line reports ("  takagi: RMSE ..."), or "".
std::string candidate_of(const std::string& line) {
  for (const std::string& label : kLabels) {
    if (line.rfind("  " + label + ": RMSE ", 0) == 0) return label;
  }
  return "";
}

// Index of the first line that starts with `prefix`, or -1.
int find_line(const std::vector<std::string>& lines, const std::string& prefix) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(prefix, 0) == 0) return static_cast<int>(i);
  }
  return -1;
}

// Runs the binary with standard error on a pseudo-terminal (200 columns) and standard output
// into `out_file`; returns everything the terminal received.
std::string run_on_terminal(const std::vector<std::string>& args, const fs::path& cwd,
                            const fs::path& out_file, int* exit_code) {
  struct winsize ws {};
  ws.ws_col = 200;
  ws.ws_row = 50;
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, &ws);
  if (pid < 0) return "";
  if (pid == 0) {
    const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0 || ::chdir(cwd.c_str()) != 0) _exit(127);
    ::setenv("TERM", "xterm", 1);
    std::vector<char*> argv;
    std::string binary = ANISOFIT_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    _exit(127);
  }
  std::string received;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) break;  // EIO once the child has gone
    received.append(buf, static_cast<std::size_t>(n));
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return received;
}

class CompareProgress : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    make_samples("s.csv");
  }
};

// Property: on a pipe, every candidate gets exactly one line, said when it is done: after the
// "fitting 6 candidates" line and before the comparison's time and the report's stages; no
// carriage return or terminal escape is written. Standard output is the path and the summary.
TEST_F(CompareProgress, PipeGetsOneLinePerCandidateBeforeTheSummary) {
  const CommandResult r = run({"compare", "s.csv", "--out", "r", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
  const std::vector<std::string> err = lines_of(r.err);
  const int fitting = find_line(err, "fitting 6 candidates");
  const int compared = find_line(err, "compared in ");
  const int charts = find_line(err, "drawing charts");
  ASSERT_GE(fitting, 0) << r.err;
  ASSERT_GT(compared, fitting) << r.err;
  ASSERT_GT(charts, compared) << r.err;
  std::multiset<std::string> said;
  for (int i = 0; i < static_cast<int>(err.size()); ++i) {
    const std::string label = candidate_of(err[i]);
    if (label.empty()) continue;
    said.insert(label);
    EXPECT_GT(i, fitting) << err[i];
    EXPECT_LT(i, compared) << err[i];
    EXPECT_NE(err[i].find("held-out RMSE "), std::string::npos) << err[i];
  }
  EXPECT_EQ(said, std::multiset<std::string>(kLabels.begin(), kLabels.end())) << r.err;
  const std::vector<std::string> out = lines_of(r.out);
  ASSERT_EQ(out.size(), 4u) << r.out;
  EXPECT_EQ(out[1].rfind("selected: ", 0), 0u) << out[1];
}

// Property: on a terminal a status line, rewritten in place ("\r...\x1b[K"), names what is
// being fitted, folds included; the candidates' lines are printed over it as they are done,
// while the status goes on for the others; the status is cleared before the next line, so
// that "compared in" starts a clean line. Standard output is unchanged.
TEST_F(CompareProgress, TerminalGetsAStatusLineUpdatedInPlace) {
  int code = -1;
  const std::string tty = run_on_terminal({"compare", "s.csv", "--out", "r", "--threads", "2"},
                                          work(), root() / "tty-stdout", &code);
  ASSERT_EQ(code, 0) << tty;
  const std::string status = "\rcandidates ";
  std::size_t first_status = tty.find(status), last_status = tty.rfind(status);
  ASSERT_NE(first_status, std::string::npos) << tty;
  EXPECT_NE(tty.find(" fold 1/5"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\x1b[K"), std::string::npos);
  // Each candidate line follows an erase of the status line.
  std::size_t first_candidate = std::string::npos;
  int candidates = 0;
  for (const std::string& label : kLabels) {
    const std::size_t at = tty.find("\r\x1b[K  " + label + ": RMSE ");
    EXPECT_NE(at, std::string::npos) << label << "\n" << tty;
    if (at == std::string::npos) continue;
    ++candidates;
    first_candidate = std::min(first_candidate, at);
  }
  EXPECT_EQ(candidates, 6);
  EXPECT_LT(first_status, first_candidate);
  EXPECT_GT(last_status, first_candidate) << "the status stopped at the first candidate";
  const std::size_t compared = tty.find("compared in ");
  ASSERT_NE(compared, std::string::npos);
  EXPECT_GT(compared, last_status);
  EXPECT_EQ(tty.substr(compared - 4, 4), "\r\x1b[K") << "compared in is not on a clean line";
  const std::vector<std::string> out = lines_of(read_all(root() / "tty-stdout"));
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[1].rfind("selected: ", 0), 0u) << out[1];
}

// Property: --quiet says no progress, neither the stages nor the candidates' lines nor (on a
// terminal) the status line, but still the warnings: here the manifest that no longer
// describes the file and the reader's ignored column. Standard output is unchanged.
TEST_F(CompareProgress, QuietLeavesOnlyWarnings) {
  {  // an extra column: a reader warning; the changed file: a manifest warning
    const std::vector<std::string> lines = lines_of(read_all(work() / "s.csv"));
    std::ofstream out(work() / "s.csv", std::ios::trunc);
    for (const std::string& line : lines) {
      out << line
          << (line.empty() || line[0] == '#' ? ""
              : line[0] == 't'               ? ",note"
                                             : ",x")
          << "\n";
    }
  }
  const CommandResult loud = run({"compare", "s.csv", "--out", "loud"});
  ASSERT_EQ(loud.exit_code, 0) << loud.err;
  const CommandResult r = run({"compare", "s.csv", "--out", "r", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& line : lines_of(r.err)) {
    EXPECT_EQ(line.rfind("warning: ", 0), 0u) << "not a warning: " << line;
  }
  EXPECT_NE(r.err.find("does not describe this file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("column 'note' is not a sample column"), std::string::npos) << r.err;
  // The same warnings as without --quiet, which also says its progress.
  std::vector<std::string> loud_warnings;
  for (const std::string& line : lines_of(loud.err)) {
    if (line.rfind("warning: ", 0) == 0) loud_warnings.push_back(line);
  }
  EXPECT_EQ(lines_of(r.err), loud_warnings);
  EXPECT_NE(loud.err.find("fitting 6 candidates"), std::string::npos);
  EXPECT_EQ(lines_of(r.out).size(), 4u) << r.out;

  int code = -1;
  const std::string tty = run_on_terminal({"compare", "s.csv", "--out", "t", "--quiet"}, work(),
                                          root() / "tty-stdout", &code);
  ASSERT_EQ(code, 0) << tty;
  EXPECT_EQ(tty.find("candidates "), std::string::npos) << tty;
  EXPECT_EQ(tty.find("\x1b"), std::string::npos) << tty;
  EXPECT_NE(tty.find("warning: "), std::string::npos) << tty;
}

// report.json without what depends on the clock or the command line.
nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* key : {"seconds", "command_line", "threads"}) j.erase(key);
    for (auto& [key, value] : j.items()) value = without_timings(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = without_timings(value);
  }
  return j;
}

// Property: compare on one thread and on two writes the same report.json (every number, bit
// for bit, as JSON prints doubles in full), the same renders and the same summary, timings
// and the command line aside. 20000 samples: enough that a fit's own thread count would
// change how it splits the samples, and so its rounding.
TEST_F(Cli, CompareGivesTheSameNumbersOnOneAndTwoThreads) {
  const CommandResult synth =
      run({"synth",   "--model", "takagi",  "--param",   "a=0.08",  "--param",     "b=0.3",
           "--param", "c=1",     "--param", "ks=1",      "--param", "kd=0.2",      "--design",
           "random",  "--count", "20000",   "--grazing", "1000",    "--noise-rel", "0.01",
           "--seed",  "1",       "--out",   "big.csv"});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const CommandResult one =
      run({"compare", "big.csv", "--out", "one", "--folds", "2", "--threads", "1", "--quiet"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const CommandResult two =
      run({"compare", "big.csv", "--out", "two", "--folds", "2", "--threads", "2", "--quiet"});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const nlohmann::json a = nlohmann::json::parse(read_all(work() / "one" / "report.json"));
  const nlohmann::json b = nlohmann::json::parse(read_all(work() / "two" / "report.json"));
  EXPECT_EQ(a["options"]["threads"], 1);
  EXPECT_EQ(b["options"]["threads"], 2);
  EXPECT_TRUE(without_timings(a) == without_timings(b))
      << nlohmann::json::diff(without_timings(a), without_timings(b)).dump(1);
  for (const char* image : {"cylinder.exr", "sphere.exr"}) {
    EXPECT_TRUE(read_all(work() / "one" / image) == read_all(work() / "two" / image)) << image;
  }
  std::vector<std::string> sa = lines_of(one.out), sb = lines_of(two.out);
  ASSERT_EQ(sa.size(), 4u);
  ASSERT_EQ(sb.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(sa.begin() + 1, sa.end()),
            std::vector<std::string>(sb.begin() + 1, sb.end()));
}

}  // namespace
}  // namespace anisofit::testing
