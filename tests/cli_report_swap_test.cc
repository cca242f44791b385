// `anisofit compare --out DIR` keeps the user's files in DIR when a signal arrives during the
// report folder's swap (io/staged_dir.h; the swap's every step and signal are tested in
// io_swap_test). Here the whole command: the binary is stopped at a step of the swap
// (ANISOFIT_TEST_STOP_AT), signalled, continued, and DIR inspected.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/cli_test_util.h"

namespace anisofit::testing {
namespace {

// Starts the binary in `cwd` with ANISOFIT_TEST_STOP_AT=`step`, its output thrown away.
pid_t start_stopping_at(const std::vector<std::string>& args, const fs::path& cwd,
                        const std::string& step) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(98);
    setenv("ANISOFIT_TEST_STOP_AT", step.c_str(), 1);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv;
    std::string binary = ANISOFIT_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(97);
  }
  return pid;
}

class ReportSwapCli : public Cli {};

// For each fatal signal, sent while compare has carried the user's folder into the staging
// folder and not yet exchanged it: the user's file and folder are in DIR afterwards (after
// SIGKILL, once the next run has written into DIR's parent), and nothing is left beside DIR.
TEST_F(ReportSwapCli, SignalDuringTheSwapKeepsTheUsersFolder) {
  make_samples("s.csv");
  const std::vector<std::string> compare = {"compare", "s.csv", "--out",     "rep",
                                            "--folds", "0",     "--threads", "1"};
  ASSERT_EQ(run(compare).exit_code, 0);
  fs::create_directories(work() / "rep" / "mine" / "deeper");
  std::ofstream(work() / "rep" / "mine" / "deeper" / "data.txt") << "the user's";
  std::ofstream(work() / "rep" / "notes.txt") << "notes";
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGKILL}) {
    const pid_t pid = start_stopping_at(compare, work(), "swap-carried");
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, WUNTRACED), pid);
    ASSERT_TRUE(WIFSTOPPED(status)) << "signal " << sig << ": never reached the swap";
    kill(pid, sig);
    kill(pid, SIGCONT);
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig;
    EXPECT_EQ(WTERMSIG(status), sig);
    if (sig == SIGKILL) {
      // Any run writing into the parent settles the swap the dead run left.
      ASSERT_EQ(run({"synth", "--model", "takagi", "--param", "a=0.1", "--param", "b=0.2",
                     "--design", "random", "--count", "10", "--seed", "1", "--out", "t.csv"})
                    .exit_code,
                0);
    }
    EXPECT_EQ(read_all(work() / "rep" / "mine" / "deeper" / "data.txt"), "the user's")
        << "signal " << sig;
    EXPECT_EQ(read_all(work() / "rep" / "notes.txt"), "notes") << "signal " << sig;
    EXPECT_TRUE(fs::exists(work() / "rep" / "report.html")) << "signal " << sig;
    for (const auto& e : fs::directory_iterator(work())) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(name.find(".anisofit-"), std::string::npos) << "signal " << sig << ": " << name;
      EXPECT_EQ(name.find("anisofit-kept"), std::string::npos) << "signal " << sig << ": " << name;
    }
  }
}

}  // namespace
}  // namespace anisofit::testing
