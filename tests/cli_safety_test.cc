// The command line on hostile input, run as a user runs it (the built binary): outputs never
// replace what is not a regular file nor an input, are checked before any work, and come in
// matching pairs; usage errors exit 2 with a one-line message and a suggestion; values the
// program cannot honour are refused; messages stay short. Every special file is made inside
// the test's own temporary folder (mknod, mkfifo, symlink): no real system file is touched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "io/sha256.h"
#include "tests/cli_test_util.h"

extern char** environ;

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
using anisofit::testing::read_all;
namespace fs = std::filesystem;

const std::vector<std::string> kSynthSmall = {
    "synth",   "--model", "takagi",   "--param", "a=0.05",  "--param", "b=0.2",  "--param", "c=1",
    "--param", "ks=0.5",  "--design", "random",  "--count", "50",      "--seed", "3"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::size_t count_lines(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++n;
  return n;
}

// Starts the binary with `args` in `cwd`, `extra_env` added to the environment, standard
// output to /dev/null, standard error to `stderr_fd`, and the fatal signals at their default
// action and unblocked. Returns its pid, or -1.
pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& cwd,
                const std::vector<std::string>& extra_env, int stderr_fd) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::string(*e).rfind("ANISOFIT_TEST_STOP_AT=", 0) != 0) env.emplace_back(*e);
  }
  env.insert(env.end(), extra_env.begin(), extra_env.end());
  std::vector<std::string> words = with({ANISOFIT_BINARY}, args);
  std::vector<char*> argv, envp;
  for (std::string& w : words) argv.push_back(w.data());
  for (std::string& e : env) envp.push_back(e.data());
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, stderr_fd, 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, fatal;
  sigemptyset(&none);
  sigemptyset(&fatal);
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&fatal, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &fatal);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, ANISOFIT_BINARY, &actions, &attr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return spawned == 0 ? pid : -1;
}

// Starts the binary as spawn_cli does, with ANISOFIT_TEST_STOP_AT=`step` (io/cleanup.h
// test_stop_point) and standard error into `stderr_file`, and waits until it has stopped
// itself there. Returns its pid, or -1 if it ended without stopping.
pid_t spawn_stopped_at(const std::string& step, const std::vector<std::string>& args,
                       const fs::path& cwd, const fs::path& stderr_file) {
  const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (err < 0) return -1;
  const pid_t pid = spawn_cli(args, cwd, {"ANISOFIT_TEST_STOP_AT=" + step}, err);
  ::close(err);
  if (pid < 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, WUNTRACED) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFSTOPPED(status) ? pid : -1;
}

// A character device (a copy of the null device's numbers, made in our folder) stays a
// device: the samples are written into it, and no manifest is made beside it.
TEST_F(Cli, DeviceOutputIsWrittenInPlace) {
  if (::geteuid() != 0) GTEST_SKIP() << "mknod needs root";
  const fs::path dev = work() / "nulldev";
  ASSERT_EQ(::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  const CommandResult r = run(with(kSynthSmall, {"--out", "nulldev"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::lstat(dev.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device node was replaced";
  EXPECT_FALSE(fs::exists(work() / "nulldev.json"));
}

// A FIFO stays a FIFO and its reader receives the whole file.
TEST_F(Cli, FifoOutputIsWrittenInPlace) {
  const fs::path fifo = work() / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  auto reader = std::async(std::launch::async, [&] { return read_all(fifo); });
  const CommandResult r = run(with(kSynthSmall, {"--out", "pipe.csv"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string got = reader.get();
  EXPECT_NE(got.find("theta_i,phi_i,theta_o,phi_o,brdf\n"), std::string::npos) << got;
  EXPECT_EQ(count_lines(got, "\n"), 50u + 3u);  // two comment lines, the header, 50 rows
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_FALSE(fs::exists(work() / "pipe.json"));
}

// A FIFO as input that no process has open for writing: the run says, on standard error, that
// it waits for a writer before it waits, then reads what the writer sends. (Before, it waited
// in open(2) without a word.) The test reads the child's standard error until the line comes
// (for at most a minute, so that a run that never says it fails rather than hangs), and only
// then opens the FIFO for writing.
TEST_F(Cli, FifoInputWithoutAWriterSaysSo) {
  make_samples("s.csv");
  const std::string samples = read_all(work() / "s.csv");
  const fs::path fifo = work() / "in.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  int err[2];
  ASSERT_EQ(::pipe2(err, O_CLOEXEC), 0);
  const pid_t pid = spawn_cli({"fit", "in.csv", "--model", "lambert"}, work(), {}, err[1]);
  ::close(err[1]);
  ASSERT_GT(pid, 0);
  const std::string expected = "anisofit: waiting for a writer on FIFO 'in.csv'\n";
  std::string said;
  pollfd p{err[0], POLLIN, 0};
  while (said.find('\n') == std::string::npos && ::poll(&p, 1, 60000) == 1) {
    char buffer[256];
    const ssize_t n = ::read(err[0], buffer, sizeof buffer);
    if (n <= 0) break;
    said.append(buffer, static_cast<std::size_t>(n));
  }
  EXPECT_EQ(said, expected);
  {
    std::ofstream writer(fifo);  // opening it lets the run go on
    writer << samples;
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ::close(err[0]);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// "-" is standard output for a written path and standard input for a read one.
TEST_F(Cli, DashIsStandardOutputAndInput) {
  const CommandResult r = run(with(kSynthSmall, {"--out", "-"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("theta_i,phi_i,theta_o,phi_o,brdf\n"), std::string::npos);
  EXPECT_FALSE(fs::exists(work() / "-"));
  EXPECT_FALSE(fs::exists(work() / "-.json"));
  std::ofstream(work() / "piped.csv") << r.out;
  const CommandResult fit =
      run({"fit", "-", "--model", "lambert", "--json", "-"}, (work() / "piped.csv").string());
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_TRUE(nlohmann::json::accept(fit.out)) << fit.out;
  EXPECT_NE(fit.out.find("\"data\": \"-\""), std::string::npos) << fit.out;
}

// A symlink is followed: its target is replaced, the link stays a link.
TEST_F(Cli, SymlinkOutputReplacesItsTarget) {
  make_samples("s.csv");
  fs::create_directories(work() / "real");
  std::ofstream(work() / "real" / "fit.json") << "old\n";
  fs::create_symlink("real/fit.json", work() / "link.json");
  const CommandResult r = run({"fit", "s.csv", "--model", "lambert", "--json-out", "link.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(work() / "link.json"));
  const std::string target = read_all(work() / "real" / "fit.json");
  EXPECT_TRUE(nlohmann::json::accept(target)) << target;
  // No temporary left in either folder.
  for (const fs::path& d : {work(), work() / "real"}) {
    for (const auto& e : fs::directory_iterator(d)) {
      EXPECT_EQ(e.path().filename().string().find("anisofit-partial"), std::string::npos)
          << e.path();
    }
  }
}

// An output that is one of the inputs (same path, a hard link, a symlink) is refused before
// any work, and the input is unchanged.
TEST_F(Cli, OutputOverInputIsRefused) {
  make_samples("in.csv");
  const std::string before = read_all(work() / "in.csv");
  fs::create_hard_link(work() / "in.csv", work() / "hard.csv");
  fs::create_symlink("in.csv", work() / "soft.csv");
  for (const std::string out : {"in.csv", "./in.csv", "hard.csv", "soft.csv"}) {
    const CommandResult r = run({"fit", "in.csv", "--model", "lambert", "--json-out", out});
    EXPECT_EQ(r.exit_code, 1) << out;
    EXPECT_NE(r.err.find("is the input file"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const CommandResult e =
      run({"eval", "--model", "takagi", "--samples", "in.csv", "--out", "in.csv"});
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("is the input file"), std::string::npos) << e.err;
  EXPECT_EQ(read_all(work() / "in.csv"), before);
  EXPECT_TRUE(fs::is_symlink(work() / "soft.csv"));
}

// Outputs are checked before the work: a missing folder fails at once, without the fit
// being printed first.
TEST_F(Cli, UnwritableOutputFailsBeforeTheWork) {
  make_samples("s.csv");
  const CommandResult r = run({"fit", "s.csv", "--model", "takagi", "--json-out", "nodir/x.json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const CommandResult c = run({"compare", "s.csv", "--out", "s.csv"});
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("not a directory"), std::string::npos) << c.err;
  EXPECT_EQ(c.err.find("fitting"), std::string::npos) << c.err;
  const CommandResult d = run({"fit", "s.csv", "--model", "lambert", "--json-out", "."});
  EXPECT_EQ(d.exit_code, 1);
  EXPECT_NE(d.err.find("is a directory"), std::string::npos) << d.err;
}

// Two runs writing the same pair at once leave a manifest that describes the samples beside
// it: its SHA-256 and its seed match the CSV (the pair is committed under a folder lock).
TEST_F(Cli, ConcurrentSynthLeavesAMatchingPair) {
  for (int round = 0; round < 4; ++round) {
    auto a = std::async(std::launch::async, [&] {
      return run(with(kSynthSmall, {"--out", "same.csv"}));
    });
    std::vector<std::string> other = kSynthSmall;
    other[other.size() - 1] = "4";  // the other seed
    auto b = std::async(std::launch::async, [&] {
      // A second fixture run would share stdout files: use the shell directly.
      const std::string cmd = "cd '" + work().string() + "' && '" + ANISOFIT_BINARY + "'";
      std::string line = cmd;
      for (const std::string& w : with(other, {"--out", "same.csv"})) line += " '" + w + "'";
      return std::system((line + " > /dev/null 2>&1").c_str());
    });
    ASSERT_EQ(a.get().exit_code, 0);
    ASSERT_EQ(b.get(), 0);
    const auto m = nlohmann::json::parse(read_all(work() / "same.json"));
    const std::string csv = read_all(work() / "same.csv");
    const std::string seed = std::to_string(m.at("seed").get<int>());
    EXPECT_NE(csv.find("--seed " + seed + " "), std::string::npos) << round;
    ASSERT_TRUE(m.contains("samples_sha256"));
    const CommandResult check = run({"fit", "same.csv", "--model", "lambert"});
    EXPECT_EQ(check.err.find("manifest"), std::string::npos) << check.err;
  }
}

// The seed a sample file of synth was made with (its command line, in a comment).
std::string seed_of_samples(const std::string& csv) {
  const std::size_t at = csv.find("--seed ");
  return at == std::string::npos ? "" : csv.substr(at + 7, csv.find(' ', at + 7) - at - 7);
}

// synth commits its manifest, then its samples, with fatal signals held off in between. A
// run stopped between the two renames (ANISOFIT_TEST_STOP_AT) and sent INT, TERM or HUP goes
// on to commit the samples and then dies of the signal: the new pair. Sent KILL, it leaves the
// new manifest beside the old samples, which are intact, and whose SHA-256 the manifest does
// not claim: fit says the manifest does not describe them. Never a fresh-looking manifest
// beside samples it does not describe, never a lost old file, never a temporary left.
// (Before, the samples were committed first, signals were not held, and a first run killed
// between the renames left samples without a manifest.)
TEST_F(Cli, SynthPairIsConsistentWhenKilledBetweenItsCommits) {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGKILL}) {
    SCOPED_TRACE(strsignal(sig));
    const fs::path dir = work() / ("sig" + std::to_string(sig));
    fs::create_directories(dir);
    const std::string csv = (dir / "s.csv").string(), json = (dir / "s.json").string();
    ASSERT_EQ(run(with(kSynthSmall, {"--out", csv})).exit_code, 0);  // the old pair, seed 3
    const std::string old_samples = read_all(csv);
    std::vector<std::string> args = with(kSynthSmall, {"--out", "s.csv"});
    args[args.size() - 3] = "4";  // the new pair's seed
    const pid_t pid = spawn_stopped_at("synth-between-commits", args, dir, root() / "stderr");
    ASSERT_GT(pid, 0) << "synth did not stop between its commits: " << read_all(root() / "stderr");
    // Stopped there: the new manifest is in place, the old samples still are.
    EXPECT_EQ(nlohmann::json::parse(read_all(json)).at("seed"), 4);
    EXPECT_TRUE(read_all(csv) == old_samples) << "the samples were committed first";
    ASSERT_EQ(::kill(pid, sig), 0);
    ASSERT_EQ(::kill(pid, SIGCONT), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
    EXPECT_EQ(WTERMSIG(status), sig);
    const auto manifest = nlohmann::json::parse(read_all(json));
    const std::string samples = read_all(csv);
    const bool described = manifest.at("samples_sha256") == anisofit::sha256_file_hex(csv);
    const CommandResult fit = run({"fit", csv, "--model", "lambert"});
    ASSERT_EQ(fit.exit_code, 0) << fit.err;
    if (sig == SIGKILL) {
      EXPECT_TRUE(samples == old_samples) << "the old samples were lost";
      EXPECT_FALSE(described);
      EXPECT_NE(fit.err.find("does not describe this file"), std::string::npos) << fit.err;
    } else {
      EXPECT_TRUE(described) << "the signal cut the pair in two";
      EXPECT_EQ(seed_of_samples(samples), "4");
      EXPECT_EQ(fit.err.find("manifest"), std::string::npos) << fit.err;
    }
    // Whichever: a manifest that claims the samples' SHA-256 describes them (its seed).
    if (described) {
      EXPECT_EQ(seed_of_samples(samples), std::to_string(manifest.at("seed").get<int>()));
    }
    for (const auto& e : fs::directory_iterator(dir)) {
      EXPECT_EQ(e.path().filename().string().find("anisofit-partial"), std::string::npos)
          << e.path();
    }
  }
  // A first run killed there leaves its manifest and no samples: nothing it misdescribes.
  const fs::path dir = work() / "first";
  fs::create_directories(dir);
  const pid_t pid = spawn_stopped_at("synth-between-commits", with(kSynthSmall, {"--out", "s.csv"}),
                                     dir, root() / "stderr");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(fs::exists(dir / "s.json"));
  EXPECT_FALSE(fs::exists(dir / "s.csv"));
}

// A manifest whose samples were replaced is reported by fit.
TEST_F(Cli, MismatchedManifestIsReported) {
  make_samples("s.csv", 1);
  const std::string manifest = read_all(work() / "s.json");
  make_samples("s.csv", 2);
  std::ofstream(work() / "s.json") << manifest;
  const CommandResult r = run({"fit", "s.csv", "--model", "lambert"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("does not describe this file"), std::string::npos) << r.err;
}

// synth replaces only a manifest it wrote. A JSON of another program beside --out, a file that
// is not JSON, the manifest of samples of another name, a FIFO: each is kept, and the run is
// refused with a sentence (status 1) before any work, so no samples are written either. Its
// own manifest is replaced. (Before, each of them was replaced, or written into.)
TEST_F(Cli, SynthKeepsAJsonItDidNotWrite) {
  const auto refused = [&](const std::string& out, const std::string& reason) {
    const CommandResult r = run(with(kSynthSmall, {"--out", out}));
    EXPECT_EQ(r.exit_code, 1) << out << ": " << r.err;
    EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("synth replaces only a manifest it wrote"), std::string::npos) << r.err;
    EXPECT_EQ(count_lines(r.err, "\n"), 1u) << r.err;
    EXPECT_FALSE(fs::exists(work() / out)) << "samples written beside a kept file: " << out;
  };
  std::ofstream(work() / "s.json") << "{\"mine\": 1}\n";
  refused("s.csv", "'s.json', which is not a manifest of anisofit synth");
  EXPECT_EQ(read_all(work() / "s.json"), "{\"mine\": 1}\n");
  std::ofstream(work() / "t.json") << "notes\n";
  refused("t.csv", "'t.json', which is not JSON");
  EXPECT_EQ(read_all(work() / "t.json"), "notes\n");
  // u.json describes u.tsv: writing u.csv would lose it.
  ASSERT_EQ(run(with(kSynthSmall, {"--out", "u.tsv"})).exit_code, 0);
  const std::string tsv_manifest = read_all(work() / "u.json");
  refused("u.csv", "'u.json', which is the manifest of 'u.tsv', not of 'u.csv'");
  EXPECT_EQ(read_all(work() / "u.json"), tsv_manifest);
  // A FIFO is not opened (a reader is kept open here, so that a write would not block).
  const fs::path fifo = work() / "v.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  refused("v.csv", "'v.json', which is not a regular file");
  char byte = 0;
  EXPECT_LE(::read(reader, &byte, 1), 0) << "the FIFO was written to";
  ::close(reader);
  // synth's own manifest of the same samples is replaced.
  ASSERT_EQ(run(with(kSynthSmall, {"--out", "w.csv"})).exit_code, 0);
  std::vector<std::string> other = with(kSynthSmall, {"--out", "w.csv"});
  other[other.size() - 3] = "4";  // the seed
  const CommandResult again = run(other);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(read_all(work() / "w.json")).at("seed"), 4);
}

// CLI11's own error codes never come back: every usage error exits 2 with one
// "anisofit CMD: error:" line, and a typo gets the nearest command or option.
TEST_F(Cli, UsageErrorsExitTwoWithASuggestion) {
  const auto usage = [&](const std::vector<std::string>& args, const std::string& text) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  usage({"fit", "x.csv", "--starts", "abc"}, "anisofit fit: error:");
  usage({"synth", "--design", "grid", "--seed", "1", "--out", "t.csv"}, "--model is required");
  usage({"fit", "x.csv", "--modle", "takagi"}, "did you mean '--model'?");
  usage({"fitt", "x.csv"}, "did you mean 'fit'?");
  usage({"compare", "x.csv", "--out", "d", "--thread", "2"}, "did you mean '--threads'?");
  usage({"fit", "x.csv", "--threads", "-1"}, "non-negative whole number");
  usage({"compare", "x.csv", "--out", "d", "--seed", "-1"}, "non-negative whole number");
  usage({"compare", "x.csv", "--out", "d", "--folds", "1"}, "at least 2");
  usage({"help", "fitt"}, "did you mean 'fit'?");
  const CommandResult help = run({"help", "fit"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--gauge"), std::string::npos) << help.out;
  EXPECT_EQ(help.out.find("--design"), std::string::npos) << help.out;
  EXPECT_EQ(run({"fit", "--help"}).exit_code, 0);
}

// --init names a model does not have are a usage error (exit 2) naming the parameter and
// the model's parameters, before the data are read; a malformed value is one too. (Before,
// lambert's psi and takagi-iso's b were ignored, and ohira's a exited 1.)
TEST_F(Cli, InitNamesTheModelLacksAreUsageErrors) {
  make_samples("s.csv");
  const auto usage = [&](const std::vector<std::string>& args, const std::string& message) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("anisofit fit: error: " + message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  usage({"fit", "s.csv", "--model", "ohira", "--init", "a=0.1"},
        "--init a: model ohira has no parameter 'a' (its parameters: p q r ks kd ka psi)");
  usage({"fit", "s.csv", "--model", "lambert", "--init", "psi=10"},
        "--init psi: model lambert has no parameter 'psi' (its parameters: kd ka");
  usage({"fit", "s.csv", "--model", "takagi-iso", "--init", "b=0.3"},
        "--init b: model takagi-iso has no parameter 'b' (its parameters: a c ks kd ka");
  usage({"fit", "missing.csv", "--model", "lambert", "--init", "ks=1"}, "--init ks: model lambert");
  usage({"fit", "s.csv", "--init", "a=abc"}, "--init a: 'abc' is not a finite number");
  // The model's own names still start the fit.
  const CommandResult ok = run({"fit", "s.csv", "--model", "takagi-iso", "--init", "a=0.1"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// --init values outside their parameter's range are usage errors naming the value and the
// range, before the data are read. (Before, psi=1e300 was held at 1e300 degrees, an angle
// with no fraction left, and kd=1e308 reached the solver, whose multi-line refusal, with a
// pointer in it, was the error.)
TEST_F(Cli, InitValuesOutsideTheirRangeAreUsageErrors) {
  make_samples("s.csv");
  const auto usage = [&](const std::string& init, const std::string& message) {
    const CommandResult r = run({"fit", "s.csv", "--model", "takagi", "--init", init});
    EXPECT_EQ(r.exit_code, 2) << init << ": " << r.err;
    EXPECT_NE(r.err.find("anisofit fit: error: " + message), std::string::npos) << r.err;
    EXPECT_EQ(count_lines(r.err, "\n"), 2u) << r.err;  // the sentence and where the help is
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  usage("psi=1e300", "--init psi: 1e+300 is outside [-360, 360] degrees");
  usage("psi=-400", "--init psi: -400 is outside [-360, 360] degrees");
  usage("kd=1e308", "--init kd: 1e+308 is beyond 1e+300 in magnitude");
  usage("ka=-1e301", "--init ka: -1e+301 is beyond 1e+300 in magnitude");
  usage("a=1e-320", "--init a: 1e-320 is outside [1e-307, 1e+307], the range of a semi-axis");
  usage("ks=-1", "--init ks: must be >= 0, got -1");
  usage("ks=0.5,-1,0.5", "--init ks: must be >= 0, got -1");
  for (const std::string ok : {"psi=30", "psi=-360", "a=0.06"}) {
    const CommandResult r = run({"fit", "s.csv", "--model", "takagi", "--init", ok});
    EXPECT_EQ(r.exit_code, 0) << ok << ": " << r.err;
  }
}

// A fit the solver cannot even start is refused in anisofit's one sentence: no glog lines
// before it, no lines of Ceres's after it, no address of a parameter block in it. (Before,
// "WARNING: Logging before InitGoogleLogging() ..." and "E... trust_region_minimizer.cc:71]
// Terminating: ..." came first, and a start Ceres found not finite was described over three
// lines with a pointer.)
TEST_F(Cli, SolverFailureIsOneSentence) {
  make_samples("s.csv");
  {  // the same samples a hundred billion billion times fainter
    std::ifstream in(work() / "s.csv");
    std::ofstream out(work() / "faint.csv");
    out.precision(17);
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t comma = line.rfind(',');
      if (line.empty() || line[0] == '#' || line[0] == 't') {
        out << line << "\n";
      } else {
        out << line.substr(0, comma + 1) << std::stod(line.substr(comma + 1)) * 1e-20 << "\n";
      }
    }
  }
  for (const auto& [file, init, cause] :
       {std::tuple{"s.csv", "ks=1e300", "Residual and Jacobian evaluation failed"},
        std::tuple{"faint.csv", "kd=1e300", "a start value is not a finite number"}}) {
    const CommandResult r = run({"fit", file, "--model", "takagi", "--init", init});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err.rfind("anisofit: error: the fit failed: the solver reports FAILURE: ", 0), 0u)
        << r.err;
    EXPECT_NE(r.err.find(cause), std::string::npos) << r.err;
    EXPECT_EQ(count_lines(r.err, "\n"), 1u) << r.err;
    EXPECT_EQ(r.err.find("0x"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// Property: every other malformed or refused option value of fit is a usage error too (status
// 2, the option named, nothing on stdout), as the README's exit-status table says.
TEST_F(Cli, FitOptionValuesAreUsageErrors) {
  make_samples("s.csv");
  const auto usage = [&](const std::vector<std::string>& args, const std::string& word) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  usage({"fit", "s.csv", "--gauge", "c=abc"}, "--gauge");
  usage({"fit", "s.csv", "--gauge", "all"}, "--gauge");
  usage({"fit", "s.csv", "--free", "c"}, "gauge");
  usage({"fit", "s.csv", "--residual", "cubic"}, "--residual");
  usage({"fit", "s.csv", "--loss", "huber:x"}, "--loss");
  usage({"fit", "s.csv", "--loss", "tukey:1"}, "--loss");
}

// Counts and the fit domain are checked by the parser: a negative, zero or out-of-range value
// is a usage error (status 2, one line naming the option, nothing on stdout) before any work.
// (Before, --subsample -1 wrapped to 2^64 - 1 and the fit failed with status 1; --subsample
// 0, --max-theta 0 and an unknown --exclude region exited 1; --jobs -3 and --task-count 0
// were ignored for one file and exited 1 for a batch; stability's --jobs -3 was ignored.)
TEST_F(Cli, CountsAndDomainOptionsAreUsageErrors) {
  make_samples("s.csv");
  const auto usage = [&](const std::vector<std::string>& args, const std::string& message) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(": error: " + message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("anisofit: error:"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  const std::vector<std::string> fit = {"fit", "s.csv", "--model", "lambert"};
  usage(with(fit, {"--subsample", "-1"}), "--subsample: expected a whole number of at least 1");
  usage(with(fit, {"--subsample", "0"}), "--subsample: expected a whole number of at least 1");
  usage(with(fit, {"--max-theta", "0"}), "--max-theta must be in (0, 90] degrees");
  usage(with(fit, {"--exclude", "nowhere"}), "unknown region 'nowhere' for --exclude");
  usage({"eval", "--model", "takagi", "--samples", "s.csv", "--out", "o.csv", "--subsample", "0"},
        "--subsample");
  const std::vector<std::string> compare = {"compare", "s.csv", "--out", "rep", "--folds", "0"};
  usage(with(compare, {"--jobs", "-3"}), "--jobs: expected a whole number of at least 1");
  usage(with(compare, {"--jobs", "0"}), "--jobs: expected a whole number of at least 1");
  usage(with(compare, {"--task-count", "0"}),
        "--task-count: expected a whole number of at least 1");
  usage(with(compare, {"--task-index", "-1", "--task-count", "2"}), "--task-index");
  usage(with(compare, {"--task-index", "2", "--task-count", "2"}),
        "--task-index: task 2 does not exist");
  usage(with(compare, {"--task-index", "1"}), "--task-index: task 1 does not exist");
  usage({"compare", "s.csv", "--out", "rep", "--subsample", "-1"}, "--subsample");
  EXPECT_FALSE(fs::exists(work() / "rep"));
  usage({"stability", "--jobs", "-3", "--conditions", "none such"},
        "--jobs: expected a whole number of at least 1");
  usage({"stability", "--seeds", "0", "--conditions", "none such"},
        "--seeds: expected a whole number of at least 1");
  // Their defaults and ordinary values still run.
  EXPECT_EQ(run(with(fit, {"--subsample", "2"})).exit_code, 0);
}

// More folds than samples is refused before any fit.
TEST_F(Cli, FoldsBeyondTheSamplesAreRefused) {
  make_samples("s.csv");
  const CommandResult r = run({"compare", "s.csv", "--out", "rep", "--folds", "100000"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("more than the 200 samples"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(work() / "rep"));
}

// An ALTA file in degrees (the format's unit is radians) is refused at its first angle no
// radian can be, naming --angles degrees, which reads it: before, it was fitted on the rows
// that wrapped around to directions above the surface, with status 0 and no word.
TEST_F(Cli, AltaAnglesInDegreesAreRefusedUnlessSaid) {
  {
    std::ofstream alta(work() / "d.alta");
    alta << "#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#PARAM_OUT INV_STERADIAN\n";
    for (int i = 0; i < 40; ++i) {
      alta << (i % 8) * 10 << " " << i * 9 << " " << (i % 7) * 12 << " " << 180 + i * 3 << " "
           << 0.1 + 0.001 * i << "\n";
    }
  }
  const CommandResult refused = run({"fit", "d.alta", "--model", "lambert"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("d.alta:4: field 4: angle 180 is beyond 2 pi, so the file's angles "
                             "cannot be radians (the format's unit); if they are degrees, read "
                             "the file with --angles degrees"),
            std::string::npos)
      << refused.err;
  const CommandResult read = run({"fit", "d.alta", "--model", "lambert", "--angles", "degrees"});
  EXPECT_EQ(read.exit_code, 0) << read.err;
  EXPECT_NE(read.err.find("40 of 40 rows"), std::string::npos) << read.err;
  EXPECT_EQ(run({"fit", "d.alta", "--angles", "gradians"}).exit_code, 2);  // a usage error
}

// Values that would make non-finite output are refused with a sentence.
TEST_F(Cli, NonFiniteOutputIsRefused) {
  const CommandResult bg = run({"render", "--model", "takagi", "--param", "a=0.5", "--param", "b=5",
                                "--param", "c=40", "--light", "60,0", "--view", "50,90", "--size",
                                "8x8", "--background", "1e300", "--out", "c.exr"});
  EXPECT_EQ(bg.exit_code, 2);  // outside the option's range: a usage error
  EXPECT_NE(bg.err.find("--background"), std::string::npos) << bg.err;
  EXPECT_FALSE(fs::exists(work() / "c.exr"));
  // Beyond the range of docs/models.md ("Parameter ranges"): refused naming the product.
  const CommandResult ev =
      run({"eval",    "--model",   "takagi",  "--param", "a=1e300",   "--param", "b=1e300",
           "--param", "c=1e300",   "--param", "ks=10",   "--theta-i", "30",      "--phi-i",
           "0",       "--theta-o", "30",      "--phi-o", "180",       "--json"});
  EXPECT_EQ(ev.exit_code, 1) << ev.out;
  EXPECT_NE(ev.err.find("ks times c (10 x 1e+300) must be at most 1e+300"), std::string::npos)
      << ev.err;
  EXPECT_TRUE(ev.out.empty()) << ev.out;
  // A BRDF that overflows a hair from grazing is refused with the angle, in eval at one
  // geometry and in eval --samples, where nothing is written.
  const CommandResult grazing =
      run({"eval", "--model", "takagi", "--param", "ka=1e300", "--theta-i", "89.99999999999",
           "--phi-i", "0", "--theta-o", "30", "--phi-o", "180", "--json"});
  EXPECT_EQ(grazing.exit_code, 1) << grazing.out;
  EXPECT_NE(grazing.err.find("BRDF is not a finite number at theta_i = 89.99999999999"),
            std::string::npos)
      << grazing.err;
  EXPECT_TRUE(grazing.out.empty()) << grazing.out;
  {
    std::ofstream csv(work() / "g.csv");
    csv << "theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,180,1\n89.99999999999,0,30,180,1\n";
  }
  const CommandResult rows = run(
      {"eval", "--model", "takagi", "--param", "ka=1e300", "--samples", "g.csv", "--out", "o.csv"});
  EXPECT_EQ(rows.exit_code, 1) << rows.out;
  EXPECT_NE(rows.err.find("g.csv:3:1: the model's BRDF is not a finite number"), std::string::npos)
      << rows.err;
  EXPECT_FALSE(fs::exists(work() / "o.csv"));
  const CommandResult big = run({"render", "--model", "takagi", "--param", "a=0.5", "--param",
                                 "b=5", "--param", "c=40", "--light", "60,0", "--view", "50,90",
                                 "--size", "16384x16384", "--samples", "8", "--out", "c.exr"});
  EXPECT_EQ(big.exit_code, 1);
  EXPECT_NE(big.err.find("--force"), std::string::npos) << big.err;
}

// Semi-axes whose squares overflow or underflow a double (a = b = c = 1e150, 1e160, 1e300)
// give the model's exact value, never null or a rounded one: at H = N the lobe is 2c, and
// intensity = ks 2c, brdf = intensity / cos 30 deg. (Before, 1e160 printed 2.0000223e160 and
// 1e200 was refused as non-finite.)
TEST_F(Cli, EvalOfHugeSemiAxesIsExact) {
  for (const std::string c : {"1e150", "1e160", "1e200", "1e300"}) {
    const nlohmann::json j =
        eval_json({"--model", "takagi", "--param", "a=" + c, "--param", "b=" + c, "--param",
                   "c=" + c, "--param", "ks=1e-7", "--theta-i", "30", "--phi-i", "0", "--theta-o",
                   "30", "--phi-o", "180"});
    const double expected = 2.0 * std::stod(c) * 1e-7;
    ASSERT_TRUE(j["intensity"].is_number()) << j.dump();
    ASSERT_TRUE(j["brdf"].is_number()) << j.dump();
    EXPECT_NEAR(j["intensity"].get<double>(), expected, 4e-16 * expected) << c;
    EXPECT_NEAR(j["brdf"].get<double>(), expected / std::cos(30.0 * M_PI / 180.0), 1e-15 * expected)
        << c;
  }
}

// render's lists and ranges are checked by the parser: a malformed or out-of-range value is
// a usage error (exit 2) naming the option, before any work.
TEST_F(Cli, RenderValuesAreCheckedByTheParser) {
  const std::vector<std::string> base = {"render", "--model", "takagi", "--param",
                                         "a=0.5",  "--out",   "c.exr"};
  const auto usage = [&](const std::vector<std::string>& extra, const std::string& option) {
    const CommandResult r = run(with(base, extra));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
  };
  usage({"--light", "60", "--view", "50,90"}, "--light");
  usage({"--light", "60,abc", "--view", "50,90"}, "--light");
  usage({"--light", "60,0", "--view", "50,90", "--size", "0x10"}, "--size");
  usage({"--light", "60,0", "--view", "50,90", "--size", "10"}, "--size");
  usage({"--light", "60,0", "--view", "50,90", "--samples", "65"}, "--samples");
  usage({"--light", "60,0", "--view", "50,90", "--exposure", "-1"}, "--exposure");
  EXPECT_FALSE(fs::exists(work() / "c.exr"));
}

// Hostile file contents make short messages: binary bytes are escaped, a 1 MB cell is cut,
// 150,000 unknown columns make one warning line, a folder says it is one.
TEST_F(Cli, MessagesStayShort) {
  std::string big(1 << 20, 'x');
  std::ofstream(work() / "cell.csv")
      << "theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,0," << big << "\n";
  const CommandResult cell = run({"fit", "cell.csv", "--model", "lambert"});
  EXPECT_EQ(cell.exit_code, 1);
  EXPECT_LT(cell.err.size(), 400u) << cell.err.substr(0, 400);
  EXPECT_NE(cell.err.find("(1048576 bytes)"), std::string::npos) << cell.err;
  std::ofstream(work() / "bin.csv")
      << "theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,0,\x01\xff\x1b[2J\n";
  const CommandResult bin = run({"fit", "bin.csv", "--model", "lambert"});
  EXPECT_EQ(bin.exit_code, 1);
  EXPECT_NE(bin.err.find("\\x01\\xff\\x1b[2J"), std::string::npos) << bin.err;
  EXPECT_EQ(bin.err.find('\x1b'), std::string::npos);
  {
    std::ofstream wide(work() / "wide.csv");
    wide << "theta_i,phi_i,theta_o,phi_o,brdf";
    for (int k = 0; k < 150000; ++k) wide << ",x" << k;
    wide << "\n";
    for (int row = 0; row < 3; ++row) {
      wide << "30,0," << 20 + row << ",180,0.5";
      for (int k = 0; k < 150000; ++k) wide << ",1";
      wide << "\n";
    }
  }
  const CommandResult w = run({"fit", "wide.csv", "--model", "lambert"});
  EXPECT_EQ(count_lines(w.err, "columns are not sample columns"), 1u) << w.err.substr(0, 2000);
  EXPECT_LT(count_lines(w.err, "\n"), 5u) << w.err.substr(0, 2000);
  EXPECT_NE(w.err.find("150000 columns are not sample columns"), std::string::npos) << w.err;
  fs::create_directories(work() / "folder.csv");
  const CommandResult dir = run({"fit", "folder.csv", "--model", "lambert"});
  EXPECT_EQ(dir.exit_code, 1);
  EXPECT_NE(dir.err.find("is a directory"), std::string::npos) << dir.err;
}

}  // namespace
