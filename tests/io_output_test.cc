// Outputs under interruption and on special files (io/atomic_file.h, io/staged_dir.h,
// io/cleanup.h), in-process: a child process is killed or signalled mid-write and the folder
// is inspected afterwards. Every file is made inside the test's own temporary folder.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/cleanup.h"
#include "io/sha256.h"
#include "io/staged_dir.h"
#include "tests/io_test_util.h"

namespace {

namespace fs = std::filesystem;
using namespace anisofit;

using test::read_all;
using test::TempFolder;

// Runs `body` in a child process and returns its wait status.
int in_child(const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      body();
    } catch (...) {
      _exit(99);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

// A process killed outright (SIGKILL) while writing leaves nothing: the temporary is an
// unnamed O_TMPFILE (or, where there is none, a partial name the next run cleans).
TEST(AtomicPath, KilledWriterLeavesNothing) {
  TempFolder dir;
  const std::string out = (dir.path() / "out.csv").string();
  std::ofstream(out) << "old\n";
  const int status = in_child([&] {
    AtomicPath path(out);
    std::ofstream(path.temp_path()) << std::string(1 << 20, 'x');
    raise(SIGKILL);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  // The next writer in the folder removes any partial file of the dead process.
  write_file_atomically((dir.path() / "other.csv").string(), [](std::ostream& o) { o << "x"; });
  EXPECT_EQ(dir.names(), (std::set<std::string>{"out.csv", "other.csv"}));
  EXPECT_EQ(read_all(out), "old\n");
}

// SIGTERM (or INT, HUP) removes a staging folder being filled, and the process still dies
// of the signal.
TEST(StagedDir, TerminatedRunRemovesItsStaging) {
  TempFolder dir;
  const std::string report = (dir.path() / "report").string();
  const int status = in_child([&] {
    install_cleanup_handlers();
    StagedDir staging(report);
    std::ofstream(staging.file("a.png")) << "png";
    fs::create_directories(staging.path() + "/sub/deeper");
    std::ofstream(staging.path() + "/sub/deeper/b") << "b";
    raise(SIGTERM);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_TRUE(dir.names().empty()) << *dir.names().begin();
}

// A leftover of a killed run is recognised by its name and removed by the next run in the
// folder; a partial of a live process (this one) is left alone.
TEST(Cleanup, LeftoversOfDeadProcessesAreRemoved) {
  TempFolder dir;
  pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const std::string mine = ".r.anisofit-partial-" + std::to_string(getpid()) + "-0";
  const std::string theirs = ".r.anisofit-partial-" + std::to_string(dead) + "-7";
  fs::create_directories(dir.path() / theirs / "inner");
  std::ofstream(dir.path() / (".x.csv.anisofit-partial-" + std::to_string(dead) + "-1")) << "x";
  fs::create_directories(dir.path() / mine);
  std::ofstream(dir.path() / ".r.anisofit-partial-x-1") << "not ours";
  EXPECT_EQ(clean_leftovers(dir.path().string()), 2);
  EXPECT_EQ(dir.names(), (std::set<std::string>{mine, ".r.anisofit-partial-x-1"}));
  EXPECT_TRUE(is_partial_name(theirs));
  EXPECT_FALSE(is_partial_name("report.html"));
}

// An existing folder is replaced as a whole (a new inode at its name), carrying over files
// that are not part of the output and dropping the replaced ones.
TEST(StagedDir, ReplacesAFolderAsAWhole) {
  TempFolder dir;
  const fs::path report = dir.path() / "report";
  fs::create_directories(report / "notes");
  std::ofstream(report / "report.html") << "old html";
  std::ofstream(report / "old_chart.png") << "old chart";
  std::ofstream(report / "mine.txt") << "user file";
  std::ofstream(report / "notes" / "n.txt") << "user folder";
  struct stat before {};
  ASSERT_EQ(stat(report.c_str(), &before), 0);
  {
    StagedDir staging(report.string());
    std::ofstream(staging.file("report.html")) << "new html";
    staging.commit({"report.html"}, {"old_chart.png"});
  }
  struct stat after {};
  ASSERT_EQ(stat(report.c_str(), &after), 0);
  EXPECT_NE(before.st_ino, after.st_ino) << "files were moved one by one";
  EXPECT_EQ(read_all(report / "report.html"), "new html");
  EXPECT_EQ(read_all(report / "mine.txt"), "user file");
  EXPECT_EQ(read_all(report / "notes" / "n.txt"), "user folder");
  EXPECT_FALSE(fs::exists(report / "old_chart.png"));
  EXPECT_EQ(dir.names(), (std::set<std::string>{"report"}));
}

// Special destinations: a FIFO and a symlink are kept; a socket, a directory or a missing
// folder is refused before anything is written; an existing file keeps its mode.
TEST(AtomicPath, SpecialDestinations) {
  TempFolder dir;
  const fs::path real = dir.path() / "real.txt";
  std::ofstream(real) << "old";
  chmod(real.c_str(), 0640);
  fs::create_symlink("real.txt", dir.path() / "link.txt");
  write_file_atomically((dir.path() / "link.txt").string(), [](std::ostream& o) { o << "new"; });
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link.txt"));
  EXPECT_EQ(read_all(real), "new");
  struct stat st {};
  ASSERT_EQ(stat(real.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);

  EXPECT_THROW(check_output_path(dir.path().string()), Error);
  EXPECT_THROW(check_output_path((dir.path() / "no" / "x").string()), Error);
  EXPECT_FALSE(is_stream_output((dir.path() / "x").string()));
  EXPECT_TRUE(is_stream_output("-"));
  EXPECT_TRUE(same_file((dir.path() / "link.txt").string(), real.string()));
  EXPECT_THROW(refuse_output_over_input(real.string(), (dir.path() / "link.txt").string(), "--x"),
               Error);
}

// SHA-256 against the FIPS 180-4 examples.
TEST(Sha256, KnownDigests) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// A file's digest is that of its bytes, across the reader's buffers: the FIPS 180-4 example of
// a million 'a's, read from a file of more than one buffer.
TEST(Sha256, FileOfManyBuffersIsItsBytes) {
  TempFolder dir;
  const std::string million(1000000, 'a');
  const std::string path = (dir.path() / "a.txt").string();
  {
    std::ofstream out(path, std::ios::binary);
    for (int k = 0; k < 3; ++k) out << million;
  }
  EXPECT_EQ(sha256_hex(million),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(sha256_file_hex(path), sha256_hex(million + million + million));
  EXPECT_THROW(sha256_file_hex((dir.path() / "missing").string()), Error);
}

}  // namespace
