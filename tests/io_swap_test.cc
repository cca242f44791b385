// A report folder's swap (io/staged_dir.h) loses none of the user's files, whatever signal
// arrives at whichever step, and whatever another process does in the folder meanwhile.
//
// Deterministic: a child process commits a staged folder with ANISOFIT_TEST_STOP_AT naming
// one step of the swap, so it stops itself (SIGSTOP) exactly there; the test sends it a
// signal, continues it, and inspects the folder. After SIGKILL, which no process can hold
// off, the next run writing into the same parent must settle what the dead run left.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "io/atomic_file.h"
#include "io/cleanup.h"
#include "io/staged_dir.h"
#include "tests/io_test_util.h"

namespace {

namespace fs = std::filesystem;
using namespace anisofit;

using test::read_all;

// A temporary folder named for this suite.
class TempFolder : public test::TempFolder {
 public:
  TempFolder() : test::TempFolder("anisofit-swap") {}
};

// Every regular file under `root` (relative path -> content), and every folder (-> "/").
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string rel = e.path().lexically_relative(root).string();
    out[rel] = e.is_directory() ? std::string("/") : read_all(e.path());
  }
  return out;
}

const char* const kSteps[] = {"swap-locked",  "swap-journal",   "swap-carrying",
                              "swap-carried", "swap-exchanged", "swap-settled"};
const int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGKILL};

// DIR holds an earlier report (report.html, old_chart.svg named by the caller as replaced)
// and the user's own files and folders.
void make_earlier_report(const fs::path& report) {
  fs::create_directories(report / "notes" / "deeper");
  fs::create_directories(report / "raw");
  std::ofstream(report / "report.html") << "old html";
  std::ofstream(report / "chart.svg") << "old chart";
  std::ofstream(report / "old_chart.svg") << "older chart";
  std::ofstream(report / "mine.txt") << "user file";
  std::ofstream(report / "notes" / "n.txt") << "user folder";
  std::ofstream(report / "notes" / "deeper" / "d.txt") << "deeper";
  std::ofstream(report / "raw" / "r.bin") << "raw data";
  fs::create_symlink("mine.txt", report / "link");
}

const std::map<std::string, std::string> kUserFiles = {
    {"mine.txt", "user file"},        {"notes", "/"},
    {"notes/n.txt", "user folder"},   {"notes/deeper", "/"},
    {"notes/deeper/d.txt", "deeper"}, {"raw", "/"},
    {"raw/r.bin", "raw data"},        {"link", "user file"}};

// The child: writes the new report and commits it, stopping where the variable says.
void commit_new_report(const fs::path& report, const char* step) {
  if (step != nullptr) setenv("ANISOFIT_TEST_STOP_AT", step, 1);
  install_cleanup_handlers();
  StagedDir staging(report.string());
  std::ofstream(staging.file("report.html")) << "new html";
  std::ofstream(staging.file("chart.svg")) << "new chart";
  staging.commit({"chart.svg", "report.html"}, {"old_chart.svg"});
}

pid_t spawn(const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      body();
    } catch (...) {
      _exit(99);
    }
    _exit(0);
  }
  return pid;
}

// Waits until the child has stopped itself; false if it ended first.
bool wait_stopped(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, WUNTRACED) != pid) return false;
  return WIFSTOPPED(status);
}

int wait_end(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// The report in DIR is one whole report, the old or the new, never a mix.
void expect_whole_report(const fs::path& report, const std::string& context) {
  const std::string html = read_all(report / "report.html");
  const std::string chart = read_all(report / "chart.svg");
  if (html == "new html") {
    EXPECT_EQ(chart, "new chart") << context;
    EXPECT_FALSE(fs::exists(report / "old_chart.svg")) << context;
  } else {
    EXPECT_EQ(html, "old html") << context;
    EXPECT_EQ(chart, "old chart") << context;
    EXPECT_EQ(read_all(report / "old_chart.svg"), "older chart") << context;
  }
}

// At every step of the swap and for every fatal signal: the user's files and folders are in
// DIR with their contents, DIR holds one whole report, and nothing of the run is left in the
// parent (after SIGKILL, once the next run has written into the parent).
TEST(ReportSwap, EverySignalAtEveryStepKeepsTheUsersFiles) {
  for (const char* step : kSteps) {
    for (int sig : kSignals) {
      const std::string context = std::string(step) + ", signal " + std::to_string(sig);
      TempFolder parent;
      const fs::path report = parent.path() / "rep";
      make_earlier_report(report);
      const pid_t pid = spawn([&] { commit_new_report(report, step); });
      ASSERT_TRUE(wait_stopped(pid)) << context << ": the child never reached the step";
      kill(pid, sig);
      kill(pid, SIGCONT);
      const int status = wait_end(pid);
      ASSERT_TRUE(WIFSIGNALED(status)) << context << ": status " << status;
      EXPECT_EQ(WTERMSIG(status), sig) << context;
      if (sig == SIGKILL) {
        // The next run writing anything into the parent settles what was left.
        write_file_atomically((parent.path() / "other.txt").string(),
                              [](std::ostream& o) { o << "x"; });
        fs::remove(parent.path() / "other.txt");
      } else {
        // A held-off signal takes effect only once the swap is complete.
        if (std::string(step) != "swap-locked") {
          EXPECT_EQ(read_all(report / "report.html"), "new html") << context;
        }
      }
      const auto files = tree(report);
      for (const auto& [name, content] : kUserFiles) {
        ASSERT_TRUE(files.count(name)) << context << ": lost " << name;
        EXPECT_EQ(files.at(name), content) << context << ": " << name;
      }
      EXPECT_TRUE(fs::is_symlink(report / "link")) << context;
      expect_whole_report(report, context);
      std::set<std::string> left;
      for (const auto& e : fs::directory_iterator(parent.path())) {
        left.insert(e.path().filename().string());
      }
      EXPECT_EQ(left, std::set<std::string>{"rep"}) << context << ": " << *left.rbegin();
    }
  }
}

// Without a signal the swap completes, and the user's files are exactly as they were.
TEST(ReportSwap, CompletesAndKeepsTheUsersFiles) {
  TempFolder parent;
  const fs::path report = parent.path() / "rep";
  make_earlier_report(report);
  ASSERT_EQ(wait_end(spawn([&] { commit_new_report(report, nullptr); })), 0);
  auto files = tree(report);
  for (const auto& [name, content] : kUserFiles) EXPECT_EQ(files[name], content) << name;
  EXPECT_EQ(files["report.html"], "new html");
  EXPECT_EQ(files["chart.svg"], "new chart");
  EXPECT_EQ(files.count("old_chart.svg"), 0u);
  EXPECT_EQ(files.size(), kUserFiles.size() + 2);
}

// An entry another process makes in DIR while the swap is under way (after DIR was listed,
// before or after the exchange) ends up in the new DIR.
TEST(ReportSwap, AnEntryMadeDuringTheSwapIsKept) {
  for (const char* step : {"swap-carried", "swap-exchanged"}) {
    TempFolder parent;
    const fs::path report = parent.path() / "rep";
    make_earlier_report(report);
    const pid_t pid = spawn([&] { commit_new_report(report, step); });
    ASSERT_TRUE(wait_stopped(pid)) << step;
    // After the exchange DIR is the new folder: write into the old one, where a process that
    // had DIR open (or raced the rename) would have written.
    fs::path old_dir = report;
    if (std::string(step) == "swap-exchanged") {
      for (const auto& e : fs::directory_iterator(parent.path())) {
        if (e.path().filename().string().find(".anisofit-partial-") != std::string::npos) {
          old_dir = e.path();
        }
      }
      ASSERT_NE(old_dir, report) << "no staging folder after the exchange";
    }
    fs::create_directories(old_dir / "foreign");
    std::ofstream(old_dir / "foreign" / "f.txt") << "theirs";
    kill(pid, SIGCONT);
    ASSERT_EQ(wait_end(pid), 0) << step;
    EXPECT_EQ(read_all(report / "foreign" / "f.txt"), "theirs") << step;
    EXPECT_EQ(read_all(report / "report.html"), "new html") << step;
    EXPECT_EQ(read_all(report / "raw" / "r.bin"), "raw data") << step;
  }
}

// Two runs committing into one folder are serialised by the lock on its parent: the second
// says it waits, and waits until the first has finished its swap; both reports' user files
// survive, and the last commit's report is the one in DIR.
TEST(ReportSwap, TwoRunsIntoOneFolderTakeTurns) {
  TempFolder parent;
  const fs::path report = parent.path() / "rep";
  make_earlier_report(report);
  const pid_t first = spawn([&] { commit_new_report(report, "swap-carried"); });
  ASSERT_TRUE(wait_stopped(first));
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t second = spawn([&] {
    close(pipe_fd[0]);
    install_cleanup_handlers();
    StagedDir staging(report.string());
    std::ofstream(staging.file("report.html")) << "second html";
    std::ofstream(staging.file("chart.svg")) << "second chart";
    staging.commit(
        {"chart.svg", "report.html"},
        [](const std::string&) { return std::vector<std::string>{"old_chart.svg"}; },
        [&] { (void)!write(pipe_fd[1], "w", 1); });
  });
  close(pipe_fd[1]);
  char c = 0;
  ASSERT_EQ(read(pipe_fd[0], &c, 1), 1) << "the second run did not wait for the lock";
  close(pipe_fd[0]);
  // The second run is waiting: the first one's swap is untouched by it.
  EXPECT_EQ(read_all(report / "report.html"), "old html");
  kill(first, SIGCONT);
  ASSERT_EQ(wait_end(first), 0);
  ASSERT_EQ(wait_end(second), 0);
  EXPECT_EQ(read_all(report / "report.html"), "second html");
  EXPECT_EQ(read_all(report / "chart.svg"), "second chart");
  const auto files = tree(report);
  for (const auto& [name, content] : kUserFiles) EXPECT_EQ(files.at(name), content) << name;
}

// The journal of a dead run is settled by the next run in the folder: the user's entries back
// in DIR, the output's own files removed; with DIR gone, kept in a visible folder. A journal
// cut short (the run died writing it) means nothing was carried: the staging folder is
// removed.
TEST(ReportSwap, JournalsOfDeadRunsAreSettledOrLeftAlone) {
  TempFolder parent;
  const pid_t dead = spawn([] {});
  wait_end(dead);
  const std::string tag = std::to_string(dead) + "-3";
  const fs::path staging = parent.path() / (".rep.anisofit-partial-" + tag);
  const fs::path journal = parent.path() / (".rep.anisofit-swap-" + tag);
  long pid = 0;
  EXPECT_TRUE(is_swap_journal_name(journal.filename().string(), &pid));
  EXPECT_EQ(pid, dead);
  EXPECT_FALSE(is_swap_journal_name(staging.filename().string(), nullptr));
  fs::create_directories(parent.path() / "rep");
  fs::create_directories(staging / "users");
  std::ofstream(staging / "users" / "u.txt") << "u";
  std::ofstream(staging / "report.html") << "the dead run's";
  std::ofstream(journal) << "{\"format\":\"anisofit-swap-journal\",\"version\":1,\"target\":\""
                         << (parent.path() / "rep").string() << "\",\"ours\":[\"report.html\"]}";
  clean_leftovers(parent.path().string());
  EXPECT_EQ(read_all(parent.path() / "rep" / "users" / "u.txt"), "u");
  EXPECT_FALSE(fs::exists(parent.path() / "rep" / "report.html")) << "the output's own file";
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(journal));

  // DIR gone since (the user removed it): what was in the staging folder is kept, visibly.
  fs::remove_all(parent.path() / "rep");
  fs::create_directories(staging / "users");
  std::ofstream(staging / "users" / "u.txt") << "u";
  std::ofstream(journal) << "{\"format\":\"anisofit-swap-journal\",\"version\":1,\"target\":\""
                         << (parent.path() / "rep").string() << "\",\"ours\":[]}";
  clean_leftovers(parent.path().string());
  const fs::path kept = parent.path() / ("rep.anisofit-kept-" + std::to_string(getpid()) + "-0");
  EXPECT_EQ(read_all(kept / "users" / "u.txt"), "u");
  EXPECT_FALSE(fs::exists(journal));
  fs::remove_all(kept);

  // Cut short: only the output's own files could be in the staging folder.
  fs::create_directories(staging);
  std::ofstream(staging / "report.html") << "partial";
  std::ofstream(journal) << "{\"format\":\"anisofit-sw";
  clean_leftovers(parent.path().string());
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(journal));
}

}  // namespace
