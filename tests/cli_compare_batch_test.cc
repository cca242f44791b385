// Batches of materials through the binary (app/compare_batch.h): split between tasks by
// index, the index page merged after, reruns skipping current reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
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
// with one name are refused before anything is compared.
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
  fs::copy_file(dir_ / "in" / "m0.csv", dir_ / "other" / "m0.csv");
  r = run({"compare", (dir_ / "in" / "m0.csv").string(), (dir_ / "other" / "m0.csv").string(),
           "--out", (dir_ / "out2").string()},
          dir_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("two materials named 'm0'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out2"));
}

}  // namespace
}  // namespace anisofit
