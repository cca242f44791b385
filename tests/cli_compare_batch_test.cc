// Batches of materials through the binary (app/compare_batch.h): split between tasks by
// index, the index page merged after, reruns skipping current reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "io/csv.h"
#include "samples/synthetic.h"
#include "tests/cli_test_util.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) { return testing::read_all(p); }

struct CommandRun {
  int code = -1;
  std::string out, err;
};

CommandRun run(const std::vector<std::string>& args, const fs::path& dir) {
  const testing::CommandResult r = testing::run_cli(args, dir, dir);
  return {r.exit_code, r.out, r.err};
}

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("anisofit_batch_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    for (int k = 0; k < 3; ++k) {
      ModelParams t = ModelParams::defaults(Lobe::kTakagi);
      t.s1 = 0.1 + 0.05 * k, t.s2 = 0.4, t.s3 = 1, t.ks[0] = 0.8, t.kd[0] = 0.1;
      Design d;
      d.kind = DesignKind::kRandom;
      d.count = 300;
      Noise n;
      n.relative = 0.01;
      write_samples_csv((dir_ / "in" / ("m" + std::to_string(k) + ".csv")).string(),
                        synthesize(t, d, n, 7 + k));
    }
    std::ofstream list(dir_ / "in" / "all.list");
    list << "# three materials\nm0.csv\nm1.csv\n\nm2.csv\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Property: two tasks given by index compare disjoint halves of the list (task 0: m0, m2;
// task 1: m1) and write no index; the merge writes index.html and summary.csv with one row a
// material; a rerun of a task skips the reports that are complete and current.
TEST_F(Batch, SplitByTaskIndexThenMerge) {
  const std::string list = (dir_ / "in" / "all.list").string(), out = (dir_ / "out").string();
  const std::vector<std::string> common = {"--folds", "0", "--threads", "1"};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };
  CommandRun r =
      run(args({"compare", list, "--out", out, "--task-index", "0", "--task-count", "2"}), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "m0" / "report.html"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "m1"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "m2" / "report.html"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "index.html"));

  r = run(args({"compare", list, "--out", out, "--merge"}), dir_);
  EXPECT_EQ(r.code, 1) << "m1 has no report yet: the merge says so";
  EXPECT_NE(slurp(dir_ / "out" / "index.html").find("no report"), std::string::npos);

  r = run(args({"compare", list, "--out", out, "--task-index", "1", "--task-count", "2"}), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(args({"compare", list, "--out", out, "--merge"}), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(dir_ / "out" / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4) << csv;
  const std::string html = slurp(dir_ / "out" / "index.html");
  for (const char* m : {"m0/report.html", "m1/report.html", "m2/report.html"}) {
    EXPECT_NE(html.find(m), std::string::npos) << m;
  }
  // Each row shows its scene's render, embedded (the reports keep their renders only inline
  // and as EXR, so the thumbnail is cut from the EXR): three rows, three decodable images.
  std::size_t thumbs = 0;
  const std::string marker = "<img src=\"data:image/png;base64,";
  for (std::size_t at = html.find(marker); at != std::string::npos;
       at = html.find(marker, at + 1)) {
    const std::size_t begin = at + marker.size();
    const cv::Mat img =
        cv::imdecode(testing::base64_decode(html.substr(begin, html.find('"', begin) - begin)),
                     cv::IMREAD_COLOR);
    EXPECT_FALSE(img.empty());
    EXPECT_EQ(img.cols, img.rows) << "one square cell";
    ++thumbs;
  }
  EXPECT_EQ(thumbs, 3u);
  EXPECT_EQ(html.find("no report"), std::string::npos);

  r = run(args({"compare", list, "--out", out, "--task-index", "0", "--task-count", "2"}), dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("m0: skipped, its report is complete and current"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("m2: skipped"), std::string::npos) << r.err;
}

// A folder of materials in one run, two at once, writes the index directly; two materials
// with one name get two folders, the second numbered, and the run says where each went.
TEST_F(Batch, FolderWithJobsAndDuplicateNames) {
  fs::remove(dir_ / "in" / "m2.csv");
  const std::string out = (dir_ / "out").string();
  CommandRun r =
      run({"compare", (dir_ / "in").string(), "--out", out, "--jobs", "2", "--folds", "0"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, out + "/index.html\n");
  const std::string csv = slurp(dir_ / "out" / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  fs::create_directories(dir_ / "other");
  fs::copy_file(dir_ / "in" / "m1.csv", dir_ / "other" / "m0.csv");
  r = run({"compare", (dir_ / "in" / "m0.csv").string(), (dir_ / "other" / "m0.csv").string(),
           "--out", (dir_ / "out2").string(), "--folds", "0"},
          dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("is in DIR/m0-2 (another material is named 'm0')"), std::string::npos)
      << r.err;
  EXPECT_NE(slurp(dir_ / "out2" / "m0" / "report.json").find((dir_ / "in" / "m0.csv").string()),
            std::string::npos);
  EXPECT_NE(
      slurp(dir_ / "out2" / "m0-2" / "report.json").find((dir_ / "other" / "m0.csv").string()),
      std::string::npos);
}

// A material's name never leads its report out of --out or into a hidden folder: the file
// "...csv" (stem "..") is reported in out/__, and the folders beside out are untouched.
TEST_F(Batch, NamesStayInsideOut) {
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "in" / "...csv");
  fs::copy_file(dir_ / "in" / "m1.csv", dir_ / "in" / ".hidden.csv");
  fs::create_directories(dir_ / "sibling");
  std::ofstream(dir_ / "sibling" / "keep.txt") << "keep";
  const std::string out = (dir_ / "out").string();
  CommandRun r = run({"compare", (dir_ / "in" / "...csv").string(),
                      (dir_ / "in" / ".hidden.csv").string(), "--out", out, "--folds", "0"},
                     dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "__" / "report.html"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "_hidden" / "report.html"));
  EXPECT_NE(r.err.find("is not a plain folder name"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "sibling" / "keep.txt"), "keep");
  EXPECT_FALSE(fs::exists(dir_ / "report.html"));
  std::set<std::string> made;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) {
    made.insert(e.path().filename().string());
  }
  EXPECT_EQ(made,
            (std::set<std::string>{"__", "_hidden", "index.html", "summary.csv", "summary.json"}));
}

// An output over an input is refused before any work, with the input named: the batch's
// summary.csv and summary.json, and a render a report writes into its own folder (the input a
// table named cylinder.exr in --out).
TEST_F(Batch, OutputsNeverReplaceInputs) {
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "summary.csv");
  const std::string before = slurp(dir_ / "summary.csv");
  CommandRun r = run({"compare", (dir_ / "in" / "m1.csv").string(), (dir_ / "summary.csv").string(),
                      "--out", dir_.string(), "--folds", "0"},
                     dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("refusing to overwrite an input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "summary.csv"), before);
  EXPECT_FALSE(fs::exists(dir_ / "m1"));
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "summary.json");
  r = run({"compare", (dir_ / "in" / "m1.csv").string(), (dir_ / "summary.json").string(),
           "--format", "csv", "--out", dir_.string(), "--folds", "0"},
          dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("'" + (dir_ / "summary.json").string() + "', which the batch writes"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(dir_ / "summary.json"), before);
  EXPECT_FALSE(fs::exists(dir_ / "m1"));

  fs::create_directories(dir_ / "rep");
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "rep" / "cylinder.exr");
  r = run({"compare", (dir_ / "rep" / "cylinder.exr").string(), "--out", (dir_ / "rep").string(),
           "--folds", "0"},
          dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("a file the report writes there"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "rep" / "cylinder.exr"), before);

  // The same inside a batch's material folder.
  fs::create_directories(dir_ / "out" / "m1");
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "out" / "m1" / "report.json");
  r = run(
      {"compare", (dir_ / "in" / "m1.csv").string(), (dir_ / "out" / "m1" / "report.json").string(),
       "--format", "csv", "--out", (dir_ / "out").string(), "--folds", "0"},
      dir_);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("which the batch writes"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "out" / "m1" / "report.json"), before);
}

// A report is current by the content of its sample file, not by modification times: a file
// replaced by other samples with an older time is compared again.
TEST_F(Batch, ChangedFileWithAnOlderTimeIsComparedAgain) {
  const std::string out = (dir_ / "out").string();
  const std::vector<std::string> args = {"compare",
                                         (dir_ / "in" / "m0.csv").string(),
                                         (dir_ / "in" / "m1.csv").string(),
                                         "--out",
                                         out,
                                         "--folds",
                                         "0"};
  ASSERT_EQ(run(args, dir_).code, 0);
  const auto old_time = fs::last_write_time(dir_ / "out" / "m0" / "report.json");
  fs::copy_file(dir_ / "in" / "m2.csv", dir_ / "in" / "m0.csv",
                fs::copy_options::overwrite_existing);
  fs::last_write_time(dir_ / "in" / "m0.csv", old_time - std::chrono::hours(24));
  CommandRun r = run(args, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("m0: skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("m1: skipped, its report is complete and current"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace anisofit
