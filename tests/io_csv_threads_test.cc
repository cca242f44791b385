// The CSV reader parses a regular file on any number of threads, cut at line ends: the
// Dataset, the report and the first error are the same for 1, 2 and 7 threads, wherever the
// cuts fall (in a comment, at the "\r" of a CRLF line end, before a last line without a line
// end).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "io/chunked_input.h"
#include "io/csv.h"
#include "io/sha256.h"
#include "samples/dataset.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

constexpr int kThreadCounts[] = {1, 2, 7};

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "anisofit-csv-threads-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = (fs::path(path_) / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::string path_;
};

// Every array of the Dataset, byte for byte (-0 and 0 differ), and its flags.
void expect_same_dataset(const Dataset& a, const Dataset& b, int threads) {
  ASSERT_EQ(a.size(), b.size()) << threads << " threads";
  ASSERT_EQ(a.channels, b.channels);
  ASSERT_EQ(a.has_sigma, b.has_sigma);
  std::vector<std::pair<const std::vector<double>*, const std::vector<double>*>> arrays = {
      {&a.theta_i, &b.theta_i},
      {&a.phi_i, &b.phi_i},
      {&a.theta_o, &b.theta_o},
      {&a.phi_o, &b.phi_o},
      {&a.lx, &b.lx},
      {&a.ly, &b.ly},
      {&a.lz, &b.lz},
      {&a.vx, &b.vx},
      {&a.vy, &b.vy},
      {&a.vz, &b.vz},
      {&a.hx, &b.hx},
      {&a.hy, &b.hy},
      {&a.hz, &b.hz}};
  for (int ch = 0; ch < a.channels; ++ch) {
    arrays.push_back({&a.brdf[ch], &b.brdf[ch]});
    if (a.has_sigma) arrays.push_back({&a.sigma[ch], &b.sigma[ch]});
  }
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    const auto& [x, y] = arrays[k];
    ASSERT_EQ(x->size(), y->size()) << "array " << k;
    EXPECT_EQ(std::memcmp(x->data(), y->data(), x->size() * sizeof(double)), 0)
        << "array " << k << ", " << threads << " threads";
  }
}

// Reads `path` on every thread count of kThreadCounts and checks each against one thread.
void expect_same_for_every_thread_count(const std::string& path, std::size_t rows) {
  CsvReadReport one_report;
  const Dataset one = read_samples_csv(path, &one_report, 1);
  ASSERT_EQ(one.size(), rows);
  for (const int threads : kThreadCounts) {
    CsvReadReport report;
    const Dataset d = read_samples_csv(path, &report, threads);
    expect_same_dataset(one, d, threads);
    EXPECT_EQ(report.comments, one_report.comments) << threads << " threads";
    EXPECT_EQ(report.comment_lines, one_report.comment_lines);
    EXPECT_EQ(report.negative_values, one_report.negative_values);
    EXPECT_EQ(report.data_rows, one_report.data_rows);
    EXPECT_EQ(report.warnings, one_report.warnings);
  }
}

// Where the reader cuts the rows after the header for `threads` threads: the bytes
// (offsets into `body`) the pieces are cut after, as io/chunked_input.h says. `body` is a
// block as LineSource hands it out: whole lines (a last line without a line end comes after
// them, in a block of its own).
std::vector<std::size_t> cut_targets(const std::string& body, int threads) {
  const int count = run_count(body.size(), threads);
  std::vector<std::size_t> targets;
  for (int k = 1; k < count; ++k) targets.push_back(cut_target(body.size(), count, k));
  return targets;
}

// The line of `body` holding byte `at`.
std::string line_at(const std::string& body, std::size_t at) {
  const std::size_t start = at == 0 ? 0 : body.rfind('\n', at - 1) + 1;
  return body.substr(start, body.find('\n', at) - start);
}

constexpr const char* kHeader = "theta_i,phi_i,theta_o,phi_o,brdf,sigma\r\n";

// A small file whose rows follow the header: comments of `pad` and more bytes, CRLF and LF
// line ends, blank lines, negative values, and a last line without a line end whose last
// cell is padded with blanks.
std::string small_body(std::size_t pad, int rows) {
  std::string body;
  for (int i = 0; i < rows; ++i) {
    if (i % 4 == 1) body += "# note " + std::string(pad + 7 * i, 'c') + "\n";
    if (i % 11 == 5) body += " \t\r\n";
    body += std::to_string(i % 90) + "." + std::to_string(i % 7) + "," +
            std::to_string(i * 13 % 360) + "," + std::to_string(i * 7 % 90) + ",-3.25e1," +
            (i % 5 == 0 ? "-" : "") + "0.00" + std::to_string(1 + i) + ",1e-3";
    body += i % 3 == 0 ? "\r\n" : "\n";
  }
  body += "45,10,30,190.5,0.25,0.01" + std::string(body.size() / 5, ' ');
  return body;
}

TEST(CsvThreads, SameDatasetWhereverTheCutsFall) {
  TempDir dir;
  // The first layout (over the lengths of the comments) that puts a cut in a comment and a
  // cut at the "\r" of a CRLF line end, for 2 or for 7 threads.
  bool found = false;
  for (std::size_t pad = 0; pad < 400 && !found; ++pad) {
    const std::string body = small_body(pad, 40);
    const std::string lines = body.substr(0, body.rfind('\n') + 1);
    bool in_comment = false, at_cr = false;
    for (const int threads : {2, 7}) {
      for (const std::size_t at : cut_targets(lines, threads)) {
        const std::string line = line_at(lines, at);
        in_comment = in_comment || line.rfind("# note", 0) == 0;
        at_cr = at_cr || (lines[at] == '\r' && line.size() > 6);
      }
    }
    if (!(in_comment && at_cr)) continue;
    found = true;
    const std::string path = dir.write("cuts.csv", "# cut file\n" + std::string(kHeader) + body);
    expect_same_for_every_thread_count(path, 41);
    const Dataset d = read_samples_csv(path, nullptr, 7);
    EXPECT_EQ(d.phi_o.back(), 190.5);
    EXPECT_EQ(d.brdf[0][0], -0.001);
  }
  ASSERT_TRUE(found) << "no layout puts the cuts where this test wants them";
}

// A file of several MiB (more runs than threads) with comments, blank lines and CRLF lines
// scattered through it.
std::string large_body(int rows) {
  std::string body;
  body.reserve(static_cast<std::size_t>(rows) * 48);
  for (int i = 0; i < rows; ++i) {
    if (i % 7001 == 3) body += "# block " + std::to_string(i) + "\r\n";
    if (i % 5003 == 7) body += "\n";
    body += std::to_string(i % 90) + ".125," + std::to_string(i % 360) + ".5," +
            std::to_string((i * 7) % 90) + "," + std::to_string(i * 3 % 720 - 360) + ".0625," +
            "0.0026054442173035" + std::to_string(i % 10) + "," + std::to_string(1 + i % 9) + "e-2";
    body += i % 2 == 0 ? "\r\n" : "\n";
  }
  return body;
}

TEST(CsvThreads, SameDatasetForALargeFile) {
  TempDir dir;
  constexpr int kRows = 120000;
  const std::string body = large_body(kRows);
  ASSERT_GT(run_count(body.size(), 2), 7);  // more runs than threads for every count
  const std::string path = dir.write("large.csv", std::string(kHeader) + body);
  expect_same_for_every_thread_count(path, kRows);
}

// The SHA-256 the reader computes of what it reads is the file's, for every thread count,
// for a file of several 8 MiB blocks (the next one read beside the parsing) with comments,
// blank lines and CRLF line ends, ending in comment lines without a final line end; and none
// is computed unless asked.
TEST(CsvThreads, TheHashOfTheBytesReadIsTheFilesSha256) {
  TempDir dir;
  const std::string body = large_body(340000);
  ASSERT_GT(body.size(), std::size_t{16} << 20);  // three blocks at least
  const std::string path =
      dir.write("hashed.csv", std::string(kHeader) + body + "# the end\r\n\n# really");
  const std::string want = sha256_file_hex(path);
  for (const int threads : kThreadCounts) {
    CsvReadReport report;
    read_samples_csv(path, &report, threads, /*hash_file=*/true);
    EXPECT_EQ(report.sha256, want) << threads << " threads";
  }
  CsvReadReport report;
  read_samples_csv(path, &report, 2);
  EXPECT_TRUE(report.sha256.empty());
}

// Errors in several runs: every thread count reports the first in the file, at its line and
// column.
TEST(CsvThreads, FirstErrorIsTheSameForEveryThreadCount) {
  TempDir dir;
  std::string body = large_body(120000);
  const std::string header = std::string("# errors\n") + kHeader;
  // Bad cells at about 70 %, 40 % and 15 % of the rows (the earliest last), each in a
  // run of its own for 2 and 7 threads alike.
  std::size_t first_line = 0, first_column = 0;
  for (const double where : {0.7, 0.4, 0.15}) {
    const std::size_t start = body.find('\n', static_cast<std::size_t>(where * body.size())) + 1;
    const std::size_t comma = body.find(',', start);
    body.replace(comma + 1, 1, "x");  // phi_i of that row
    first_line = 3 + static_cast<std::size_t>(std::count(body.begin(), body.begin() + start, '\n'));
    first_column = comma - start + 2;
  }
  const std::string path = dir.write("errors.csv", header + body);
  const std::string want = path + ":" + std::to_string(first_line) + ":" +
                           std::to_string(first_column) + ": column 'phi_i': ";
  std::vector<std::string> messages;
  for (const int threads : kThreadCounts) {
    try {
      read_samples_csv(path, nullptr, threads);
      ADD_FAILURE() << "no error with " << threads << " threads";
    } catch (const Error& e) {
      messages.emplace_back(e.what());
      EXPECT_EQ(messages.back().rfind(want, 0), 0u)
          << messages.back() << " (" << threads << " threads; wanted " << want << ")";
    }
  }
  ASSERT_EQ(messages.size(), 3u);
  EXPECT_EQ(messages[0], messages[1]);
  EXPECT_EQ(messages[0], messages[2]);
}

}  // namespace
}  // namespace anisofit
