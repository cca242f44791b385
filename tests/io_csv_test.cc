// Sample files: the CSV reader refuses every malformed input with a located message, keeps
// and counts negative values, and reads back exactly what the writer wrote; the annotator
// adds the model's columns without touching the rest.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "brdf/frame.h"
#include "brdf/params.h"
#include "core/error.h"
#include "io/csv.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "anisofit-csv-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (fs::path(path_) / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = file(name);
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.push_back(e.path().filename());
    return out;
  }

 private:
  std::string path_;
};

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The message of the Error that reading `content` throws ("" if none).
std::string read_error(const TempDir& dir, const std::string& content, std::string* path_out) {
  const std::string path = dir.write("bad.csv", content);
  *path_out = path;
  try {
    read_samples_csv(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Asserts that reading `content` fails with "PATH:LINE:COLUMN: ..." containing `text`.
void expect_located_error(const std::string& content, int line, int column,
                          const std::string& text) {
  TempDir dir;
  std::string path;
  const std::string message = read_error(dir, content, &path);
  const std::string prefix =
      path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  EXPECT_EQ(message.rfind(prefix, 0), 0u)
      << "message: " << message << "\nexpected prefix: " << prefix;
  EXPECT_NE(message.find(text), std::string::npos) << "message: " << message;
}

const char* const kHeader = "theta_i,phi_i,theta_o,phi_o,brdf\n";

// Header columns may come in any order; comments and blank lines may appear anywhere; CRLF
// line ends and a final line without a line end are read; angles become unit vectors.
TEST(CsvRead, ReadsColumnsInAnyOrderWithCommentsAndCrlf) {
  TempDir dir;
  const std::string path =
      dir.write("ok.csv",
                "# made by hand\r\n"
                "\r\n"
                "brdf, phi_o ,theta_o,phi_i,theta_i,sigma\r\n"
                "0.5,180,30,0,30,0.01\r\n"
                "# a comment between rows\n"
                "  \n"
                "+1.25e-1,90,60.5,45,10,2e-3");  // no final line end, but complete
  CsvReadReport report;
  const Dataset d = read_samples_csv(path, &report);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.channels, 1);
  EXPECT_TRUE(d.has_sigma);
  EXPECT_EQ(d.theta_i[1], 10.0);
  EXPECT_EQ(d.phi_i[1], 45.0);
  EXPECT_EQ(d.theta_o[1], 60.5);
  EXPECT_EQ(d.phi_o[1], 90.0);
  EXPECT_EQ(d.brdf[0][0], 0.5);
  EXPECT_EQ(d.brdf[0][1], 0.125);
  EXPECT_EQ(d.sigma[0][1], 0.002);
  const Vec3<double> l = direction_from_degrees(30, 0);
  EXPECT_EQ(d.lx[0], l.x());
  EXPECT_EQ(d.lz[0], l.z());
  EXPECT_NEAR(d.hz[0], 1.0, 1e-15);  // mirror geometry: H is the normal
  EXPECT_EQ(report.data_rows, 2u);
  EXPECT_EQ(report.comment_lines, 2u);
  ASSERT_EQ(report.comments.size(), 2u);
  EXPECT_EQ(report.comments[0], "made by hand");
  EXPECT_EQ(report.negative_values, 0u);
  EXPECT_EQ(d.source, path);
}

// RGB values and sigmas are read channel by channel.
TEST(CsvRead, ReadsRgbValuesAndSigmas) {
  TempDir dir;
  const std::string path =
      dir.write("rgb.csv",
                "theta_i,phi_i,theta_o,phi_o,brdf_b,brdf_g,brdf_r,sigma_r,sigma_g,sigma_b\n"
                "30,0,30,180,3,2,1,0.1,0.2,0.3\n");
  const Dataset d = read_samples_csv(path);
  ASSERT_EQ(d.channels, 3);
  ASSERT_TRUE(d.has_sigma);
  EXPECT_EQ(d.brdf[0][0], 1.0);
  EXPECT_EQ(d.brdf[1][0], 2.0);
  EXPECT_EQ(d.brdf[2][0], 3.0);
  EXPECT_EQ(d.sigma[0][0], 0.1);
  EXPECT_EQ(d.sigma[2][0], 0.3);
}

// Negative BRDF values are data (noise around zero): kept as they are and counted.
TEST(CsvRead, KeepsAndCountsNegativeValues) {
  TempDir dir;
  const std::string path = dir.write("neg.csv", std::string(kHeader) +
                                                    "30,0,30,180,-0.5\n"
                                                    "30,0,40,180,0.25\n"
                                                    "30,0,50,180,-1e-9\n"
                                                    "30,0,60,180,-0\n");
  CsvReadReport report;
  const Dataset d = read_samples_csv(path, &report);
  EXPECT_EQ(report.negative_values, 2u);  // -0 is not negative
  EXPECT_EQ(d.brdf[0][0], -0.5);
  EXPECT_EQ(d.brdf[0][2], -1e-9);
}

// Unknown columns are ignored with a located warning; their cells still count in a row.
TEST(CsvRead, IgnoresUnknownColumnsWithAWarning) {
  TempDir dir;
  const std::string path = dir.write("extra.csv",
                                     "theta_i,phi_i,temperature,theta_o,phi_o,brdf\n"
                                     "30,0,not-a-number-is-fine-here,30,180,0.5\n");
  CsvReadReport report;
  const Dataset d = read_samples_csv(path, &report);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.theta_o[0], 30.0);
  ASSERT_EQ(report.ignored_columns.size(), 1u);
  EXPECT_EQ(report.ignored_columns[0], "temperature");
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0].rfind(path + ":1:15: column 'temperature'", 0), 0u)
      << report.warnings[0];
}

// A missing angle or value column is refused at the header.
TEST(CsvReadErrors, MissingColumns) {
  expect_located_error("theta_i,phi_i,phi_o,brdf\n30,0,180,1\n", 1, 1, "missing column 'theta_o'");
  expect_located_error("# c\ntheta_i,phi_i,theta_o,phi_o\n30,0,30,180\n", 2, 1,
                       "missing column 'brdf'");
}

// A column named twice is refused at the second occurrence.
TEST(CsvReadErrors, DuplicateColumn) {
  expect_located_error("theta_i,phi_i,theta_o,phi_i,phi_o,brdf\n", 1, 23,
                       "duplicate column 'phi_i'");
}

// Channel columns must form one channel or a full r, g, b set, with matching sigmas.
TEST(CsvReadErrors, InconsistentChannels) {
  expect_located_error("theta_i,phi_i,theta_o,phi_o,brdf_r,brdf_g\n30,0,30,180,1,2\n", 1, 1,
                       "missing column 'brdf_b'");
  expect_located_error("theta_i,phi_i,theta_o,phi_o,brdf,brdf_r\n", 1, 34,
                       "mixes one-channel and RGB brdf columns");
  expect_located_error(
      "theta_i,phi_i,theta_o,phi_o,brdf_r,brdf_g,brdf_b,sigma\n30,0,30,180,1,2,3,0.1\n", 1, 50,
      "need sigma_r, sigma_g and sigma_b");
  expect_located_error("theta_i,phi_i,theta_o,phi_o,brdf,sigma_r,sigma_g,sigma_b\n", 1, 34,
                       "single 'sigma' column");
}

// Cells that are not numbers, empty, NaN or infinite are refused at their column.
TEST(CsvReadErrors, BadCells) {
  expect_located_error(std::string(kHeader) + "30,0,abc,180,1\n", 2, 6,
                       "column 'theta_o': 'abc' is not a number");
  expect_located_error(std::string(kHeader) + "30,0,30,180,1.5x\n", 2, 13,
                       "'1.5x' is not a number");
  expect_located_error(std::string(kHeader) + "30,0,30,180,nan\n", 2, 13,
                       "column 'brdf': 'nan' is not a finite number");
  expect_located_error(std::string(kHeader) + "30,0,30,-inf,1\n", 2, 9,
                       "column 'phi_o': '-inf' is not a finite number");
  expect_located_error(std::string(kHeader) + "30,0,30,180,1e999\n", 2, 13, "out of the range");
  expect_located_error(std::string(kHeader) + "30,, 30,180,1\n", 2, 4,
                       "column 'phi_i': empty cell");
  expect_located_error(std::string(kHeader) + "30,0,30,180,\"1\"\n", 2, 13, "is not a number");
}

// Polar angles must lie in [0, 90] degrees.
TEST(CsvReadErrors, ThetaOutOfRange) {
  expect_located_error(std::string(kHeader) + "90.5,0,30,180,1\n", 2, 1,
                       "column 'theta_i': '90.5' is outside [0, 90] degrees");
  expect_located_error(std::string(kHeader) + "30,0,30,180,1\n30,0,-1,180,1\n", 3, 6,
                       "column 'theta_o': '-1' is outside [0, 90]");
}

// A row with too few or too many cells is refused (too few: at the end of the line; too
// many: at the first extra cell).
TEST(CsvReadErrors, WrongCellCount) {
  expect_located_error(std::string(kHeader) + "30,0,30,180\n", 2, 12,
                       "row has 4 cells, the header has 5");
  expect_located_error(std::string(kHeader) + "30,0,30,180,1,7\n", 2, 15,
                       "row has more cells than the header's 5");
}

// sigma must be a positive finite number.
TEST(CsvReadErrors, BadSigma) {
  const std::string header = "theta_i,phi_i,theta_o,phi_o,brdf,sigma\n";
  expect_located_error(header + "30,0,30,180,1,0\n", 2, 15, "sigma must be > 0, got '0'");
  expect_located_error(header + "30,0,30,180,1,-0.1\n", 2, 15, "sigma must be > 0");
  expect_located_error(header + "30,0,30,180,1,inf\n", 2, 15, "not a finite number");
}

// Files without a header or without data rows are refused.
TEST(CsvReadErrors, EmptyFileOrNoDataRows) {
  expect_located_error("", 1, 1, "empty file: no header row");
  expect_located_error("# only\n\n# comments\n", 3, 1, "no header row");
  expect_located_error("# c\ntheta_i,phi_i,theta_o,phi_o,brdf\n# no rows\n", 2, 1,
                       "no data rows after the header");
}

// A last line without a line end that has too few cells was cut short: refused, even
// when its last cell still parses. A complete one is read (see the first test).
TEST(CsvReadErrors, TruncatedLastLine) {
  expect_located_error(std::string(kHeader) + "30,0,30,180,1\n30,0,3", 3, 7,
                       "truncated last line: the file ends after 3 of 5 cells");
  expect_located_error(std::string(kHeader) + "30,0,30,180,1\n30,0,30,1e", 3, 11,
                       "truncated last line");
}

// Numbers are decimal with an optional sign, point and exponent, read to the nearest double;
// what is refused is named as before. Pins the forms between the obvious ones.
TEST(CsvRead, NumberForms) {
  TempDir dir;
  const std::string path = dir.write("forms.csv", std::string(kHeader) +
                                                      "+1, 2.5 ,1.,.5,3e-324\n"
                                                      "00.5,-.5,-0,+.25,1e-3\n"
                                                      "90,-1234.5678901234567,0,1e2,-0.0\n");
  const Dataset d = read_samples_csv(path);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d.theta_i[0], 1.0);
  EXPECT_EQ(d.phi_i[0], 2.5);
  EXPECT_EQ(d.theta_o[0], 1.0);
  EXPECT_EQ(d.phi_o[0], 0.5);
  EXPECT_EQ(d.brdf[0][0], 4.9406564584124654e-324);  // the smallest subnormal
  EXPECT_EQ(d.theta_i[1], 0.5);
  EXPECT_EQ(d.phi_i[1], -0.5);
  EXPECT_EQ(d.theta_o[1], 0.0);  // "-0" is within [0, 90]
  EXPECT_TRUE(std::signbit(d.theta_o[1]));
  EXPECT_EQ(d.phi_o[1], 0.25);
  EXPECT_EQ(d.brdf[0][1], 1e-3);
  EXPECT_EQ(d.phi_i[2], -1234.5678901234567);
  EXPECT_EQ(d.phi_o[2], 100.0);
  EXPECT_TRUE(std::signbit(d.brdf[0][2]));
  const std::string row = "30,0,30,180,";
  expect_located_error(kHeader + row + "1e-400\n", 2, 13,
                       "'1e-400' is out of the range of a double");
  expect_located_error(kHeader + row + "2e-324\n", 2, 13, "out of the range of a double");
  expect_located_error(kHeader + row + "nan(1)\n", 2, 13, "'nan(1)' is not a finite number");
  expect_located_error(kHeader + row + "infinity\n", 2, 13, "is not a finite number");
  expect_located_error(kHeader + row + "0x10\n", 2, 13, "'0x10' is not a number");
  expect_located_error(kHeader + row + "1e\n", 2, 13, "'1e' is not a number");
  expect_located_error(kHeader + row + "++1\n", 2, 13, "'++1' is not a number");
  expect_located_error(kHeader + row + "+-1\n", 2, 13, "'+-1' is not a number");
  expect_located_error(kHeader + row + "1 000\n", 2, 13, "'1 000' is not a number");
  expect_located_error(kHeader + row + "1,5\n", 2, 15, "more cells than the header's 5");
}

// A file that cannot be opened is an Error naming it.
TEST(CsvReadErrors, MissingFile) {
  try {
    read_samples_csv("/nonexistent/dir/samples.csv");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/samples.csv"), std::string::npos);
  }
}

// Files larger than the read chunk (8 MiB) are read completely, rows that straddle a chunk
// boundary included, and errors past the first chunk report the right line.
TEST(CsvRead, ReadsAcrossChunkBoundaries) {
  TempDir dir;
  constexpr int kRows = 400000;  // about 14 MB
  std::string text = kHeader;
  text.reserve(kRows * 40);
  for (int i = 0; i < kRows; ++i) {
    text += std::to_string(i % 91) + ",12.25," + std::to_string((i * 7) % 91) + ",181.5," +
            std::to_string(i) + ".0625\n";
  }
  const std::string path = dir.write("big.csv", text);
  const Dataset d = read_samples_csv(path);
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kRows));
  for (int i : {0, 1, 123456, 250001, kRows - 1}) {
    EXPECT_EQ(d.theta_i[i], i % 91);
    EXPECT_EQ(d.theta_o[i], (i * 7) % 91);
    EXPECT_EQ(d.brdf[0][i], i + 0.0625);
  }
  const std::size_t at = text.size() - 30;
  const std::size_t line_start = text.rfind('\n', at) + 1;
  const int bad_line =
      1 + static_cast<int>(std::count(text.begin(), text.begin() + line_start, '\n'));
  text.replace(line_start, 2, "x,");
  const std::string bad = dir.write("bad_big.csv", text);
  try {
    read_samples_csv(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad + ":" + std::to_string(bad_line) + ":1: ", 0), 0u)
        << e.what();
  }
}

Dataset awkward_dataset(int channels, bool sigma) {
  const ModelParams params = params_from_assignments(
      Lobe::kTakagi, channels == 3 ? std::vector<std::string>{"ks=0.9,0.6,0.3", "kd=0.1"}
                                   : std::vector<std::string>{"kd=0.1"});
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 500;
  design.grazing = 20;
  Noise noise;
  noise.relative = 0.05;
  noise.floor = 1e-3;
  noise.record_sigma = sigma;
  Dataset d = synthesize(params, design, noise, 99);
  // Values that are hard to print: subnormal, negative zero, huge, tiny, many digits.
  const double awkward[] = {4.9e-324, -0.0, 1.7976931348623157e308, 1e-300, 0.1 + 0.2, -1e-17};
  for (int k = 0; k < 6; ++k) d.brdf[0][k] = awkward[k];
  d.phi_i[6] = -1234.5678901234567;  // any finite azimuth
  d.theta_o[7] = 90.0;
  d.theta_i[8] = 0.0;
  return d;
}

// Bitwise equality of two arrays (distinguishes -0 from 0).
void expect_bits_equal(const std::vector<double>& a, const std::vector<double>& b,
                       const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << what;
}

constexpr int kMixedRows = 200000;

// A file of about 20 MB (three read chunks, each parsed in several runs at once) with
// comments, blank lines, CRLF line ends, negative values and sigmas scattered through it.
std::string mixed_file(int rows) {
  std::string text = "# mixed\ntheta_i,phi_i,theta_o,phi_o,brdf,sigma\n";
  text.reserve(static_cast<std::size_t>(rows) * 50);
  RandomStream random(5);
  for (int i = 0; i < rows; ++i) {
    if (i % 9973 == 0) text += "# comment before row " + std::to_string(i) + "\n";
    if (i % 7919 == 0) text += " \t\n";
    char buf[32];
    for (double v : {random.uniform(0.0, 90.0), random.uniform(-360.0, 360.0),
                     std::round(random.uniform(0.0, 90.0) * 100) / 100, random.uniform(0.0, 1.0),
                     random.uniform(-0.01, 2.0), random.uniform(0.001, 0.1)}) {
      text.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
      text += ',';
    }
    text.back() = '\n';
    if (i % 5 == 0) text.insert(text.size() - 1, "\r");
  }
  return text;
}

// A regular file, read in runs at the same time, gives what a FIFO, read as one stream in
// one thread, gives: the same doubles, comments and counts.
TEST(CsvRead, ParallelReadIsTheStreamRead) {
  TempDir dir;
  const std::string text = mixed_file(kMixedRows);
  const std::string path = dir.write("mixed.csv", text);
  CsvReadReport file_report;
  const Dataset from_file = read_samples_csv(path, &file_report);

  const std::string fifo = dir.file("mixed.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  CsvReadReport fifo_report;
  const Dataset from_fifo = read_samples_csv(fifo, &fifo_report);
  writer.join();

  ASSERT_EQ(from_file.size(), static_cast<std::size_t>(kMixedRows));
  ASSERT_EQ(from_fifo.size(), from_file.size());
  for (auto [a, b, name] : {std::tuple{&from_file.theta_i, &from_fifo.theta_i, "theta_i"},
                            std::tuple{&from_file.phi_i, &from_fifo.phi_i, "phi_i"},
                            std::tuple{&from_file.theta_o, &from_fifo.theta_o, "theta_o"},
                            std::tuple{&from_file.phi_o, &from_fifo.phi_o, "phi_o"},
                            std::tuple{&from_file.lx, &from_fifo.lx, "lx"},
                            std::tuple{&from_file.ly, &from_fifo.ly, "ly"},
                            std::tuple{&from_file.lz, &from_fifo.lz, "lz"},
                            std::tuple{&from_file.vx, &from_fifo.vx, "vx"},
                            std::tuple{&from_file.vy, &from_fifo.vy, "vy"},
                            std::tuple{&from_file.vz, &from_fifo.vz, "vz"},
                            std::tuple{&from_file.hx, &from_fifo.hx, "hx"},
                            std::tuple{&from_file.hy, &from_fifo.hy, "hy"},
                            std::tuple{&from_file.hz, &from_fifo.hz, "hz"},
                            std::tuple{&from_file.brdf[0], &from_fifo.brdf[0], "brdf"},
                            std::tuple{&from_file.sigma[0], &from_fifo.sigma[0], "sigma"}}) {
    expect_bits_equal(*a, *b, name);
  }
  // Spot checks against add_sample on the values as written.
  for (std::size_t i : {std::size_t{0}, std::size_t{123457}, std::size_t{kMixedRows - 1}}) {
    const Vec3<double> l = direction_from_degrees(from_file.theta_i[i], from_file.phi_i[i]);
    EXPECT_EQ(from_file.lx[i], l.x());
    EXPECT_EQ(from_file.lz[i], l.z());
  }
  EXPECT_EQ(file_report.comments, fifo_report.comments);
  EXPECT_EQ(file_report.comment_lines, 1u + (kMixedRows - 1) / 9973 + 1);
  EXPECT_EQ(file_report.comments.back(),
            "comment before row " + std::to_string((kMixedRows - 1) / 9973 * 9973));
  EXPECT_EQ(file_report.negative_values, fifo_report.negative_values);
  EXPECT_GT(file_report.negative_values, 0u);
  EXPECT_EQ(file_report.data_rows, fifo_report.data_rows);
  EXPECT_EQ(file_report.warnings.size(), fifo_report.warnings.size());
}

// Parsed in runs at the same time, a file with several bad rows reports the first in file
// order, at its line, whichever run finds its error first.
TEST(CsvReadErrors, FirstErrorInFileOrder) {
  TempDir dir;
  std::string text = mixed_file(kMixedRows);
  const auto line_of = [&](std::size_t at) {
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  };
  const auto break_line_at = [&](std::size_t at) {
    const std::size_t start = text.rfind('\n', at) + 1;
    text.replace(start, 1, "x");
    return line_of(start);
  };
  // A late error found at once (near the start of the second run of the first chunk, 2 MiB
  // in), an early one found late (near the end of the first run).
  const int late = break_line_at((std::size_t{2} << 20) + 200);
  const int early = break_line_at((std::size_t{2} << 20) - 200);
  ASSERT_LT(early, late);
  const std::string path = dir.write("two.csv", text);
  try {
    read_samples_csv(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":" + std::to_string(early) + ":1: ", 0), 0u)
        << e.what();
  }
  // One in a later run of the first chunk, one in the second chunk: each at its line.
  for (const std::size_t at : {std::size_t{5} << 20, std::size_t{12} << 20}) {
    std::string one = mixed_file(kMixedRows);
    const std::size_t start = one.rfind('\n', at) + 1;
    one.replace(start, 1, "x");
    const int line = 1 + static_cast<int>(std::count(one.begin(), one.begin() + start, '\n'));
    const std::string p = dir.write("one.csv", one);
    try {
      read_samples_csv(p);
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p + ":" + std::to_string(line) + ":1: ", 0), 0u)
          << e.what();
    }
  }
}

// write -> read returns bit-identical angles, values and sigmas (shortest round-trip
// numbers), and comments come back as comments.
TEST(CsvWrite, RoundTripIsExact) {
  for (int channels : {1, 3}) {
    for (bool sigma : {false, true}) {
      TempDir dir;
      Dataset d = awkward_dataset(channels, sigma);
      // Recompute the vectors from the edited angles as a reader would.
      Dataset expected;
      expected.channels = d.channels;
      expected.has_sigma = d.has_sigma;
      for (std::size_t i = 0; i < d.size(); ++i) {
        double v[3], s[3];
        for (int ch = 0; ch < channels; ++ch) {
          v[ch] = d.brdf[ch][i];
          if (sigma) s[ch] = d.sigma[ch][i];
        }
        expected.add_sample(d.theta_i[i], d.phi_i[i], d.theta_o[i], d.phi_o[i], v,
                            sigma ? s : nullptr);
      }
      const std::string path = dir.file("rt.csv");
      write_samples_csv(path, expected, {"first line", "two\nlines"});
      CsvReadReport report;
      const Dataset back = read_samples_csv(path, &report);
      ASSERT_EQ(back.channels, channels);
      ASSERT_EQ(back.has_sigma, sigma);
      expect_bits_equal(back.theta_i, expected.theta_i, "theta_i");
      expect_bits_equal(back.phi_i, expected.phi_i, "phi_i");
      expect_bits_equal(back.theta_o, expected.theta_o, "theta_o");
      expect_bits_equal(back.phi_o, expected.phi_o, "phi_o");
      expect_bits_equal(back.lx, expected.lx, "lx");
      expect_bits_equal(back.vz, expected.vz, "vz");
      expect_bits_equal(back.hy, expected.hy, "hy");
      for (int ch = 0; ch < channels; ++ch) {
        expect_bits_equal(back.brdf[ch], expected.brdf[ch], "brdf");
        if (sigma) expect_bits_equal(back.sigma[ch], expected.sigma[ch], "sigma");
      }
      EXPECT_EQ(report.comments, (std::vector<std::string>{"first line", "two", "lines"}));
    }
  }
}

// The writer refuses values the reader would refuse, and then writes nothing: an existing
// file stays as it was and no temporary file is left.
TEST(CsvWrite, RefusesUnreadableValuesAndLeavesNoFile) {
  TempDir dir;
  const std::string path = dir.write("keep.csv", "old content");
  for (int what = 0; what < 4; ++what) {
    Dataset d = awkward_dataset(1, true);
    if (what == 0) d.brdf[0][100] = std::numeric_limits<double>::quiet_NaN();
    if (what == 1) d.sigma[0][100] = 0.0;
    if (what == 2) d.theta_i[100] = 91.0;
    if (what == 3) d.phi_o[100] = std::numeric_limits<double>::infinity();
    try {
      write_samples_csv(path, d);
      FAIL() << "no error for case " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("sample 100"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_all(path), "old content");
    EXPECT_EQ(dir.entries().size(), 1u);
  }
}

// The annotator appends intensity and brdf_model (= intensity / cos theta_i) computed from
// the model, keeps comments, blank lines and the original cells, and leaves brdf_model
// empty at theta_i = 90.
TEST(CsvAnnotate, AppendsModelColumns) {
  TempDir dir;
  const std::string in = dir.write("in.csv",
                                   "# measured\n"
                                   "theta_i,phi_i,theta_o,phi_o,note\n"
                                   "30,0,30,180,peak\n"
                                   "\n"
                                   "90,0,30,180,grazing\n"
                                   "45.5, 10 ,20,150,x");
  const ModelParams p = params_from_assignments(Lobe::kTakagi, {"a=1", "b=5", "c=40"});
  const std::string out = dir.file("out.csv");
  const CsvAnnotateReport rep = annotate_samples_csv(in, out, p);
  EXPECT_EQ(rep.data_rows, 3u);
  EXPECT_EQ(rep.undefined_brdf_rows, 1u);
  std::istringstream lines(read_all(out));
  std::vector<std::string> got;
  for (std::string l; std::getline(lines, l);) got.push_back(l);
  ASSERT_EQ(got.size(), 6u);
  EXPECT_EQ(got[0], "# measured");
  EXPECT_EQ(got[1], "theta_i,phi_i,theta_o,phi_o,note,intensity,brdf_model");
  EXPECT_EQ(got[3], "");
  // At the mirror geometry H = N and the lobe is 2c = 80 (ks = 1, kd = 0).
  const std::string peak = "30,0,30,180,peak,";
  ASSERT_EQ(got[2].rfind(peak, 0), 0u) << got[2];
  const std::string cells = got[2].substr(peak.size());
  const double intensity = std::stod(cells.substr(0, cells.find(',')));
  const double brdf = std::stod(cells.substr(cells.find(',') + 1));
  EXPECT_NEAR(intensity, 80.0, 1e-12);
  EXPECT_NEAR(brdf, 80.0 / std::cos(30 * kDegToRad), 1e-12);
  EXPECT_EQ(got[4].back(), ',');  // brdf_model left empty at theta_i = 90
  EXPECT_EQ(got[5].rfind("45.5, 10 ,20,150,x,", 0), 0u);
  // The annotated file itself is a readable sample file once it has values: the model
  // columns are then ignored as unknown columns.
}

// RGB models add per-channel columns; the input's values and sigmas are validated too;
// input and output may be the same file.
TEST(CsvAnnotate, RgbModelAndInPlace) {
  TempDir dir;
  const std::string path = dir.write("s.csv",
                                     "theta_i,phi_i,theta_o,phi_o,brdf,sigma\n"
                                     "30,0,30,180,-0.5,0.1\n");
  const ModelParams p = params_from_assignments(Lobe::kOhira, {"ks=0.9,0.6,0.3", "kd=0.1"});
  const CsvAnnotateReport rep = annotate_samples_csv(path, path, p);
  EXPECT_EQ(rep.negative_values, 1u);
  const std::string text = read_all(path);
  EXPECT_NE(text.find("sigma,intensity_r,intensity_g,intensity_b,brdf_model_r,brdf_model_g,"
                      "brdf_model_b\n"),
            std::string::npos)
      << text;
  CsvReadReport report;
  const Dataset d = read_samples_csv(path, &report);
  EXPECT_EQ(d.size(), 1u);
  EXPECT_EQ(report.ignored_columns.size(), 6u);
}

// Annotation errors are located like read errors and leave no output file; an already
// annotated input is refused.
TEST(CsvAnnotate, ErrorsLeaveNoOutput) {
  TempDir dir;
  const ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  const std::string in = dir.write("in.csv",
                                   "theta_i,phi_i,theta_o,phi_o\n"
                                   "30,0,30,180\n"
                                   "30,0,95,180\n");
  const std::string out = dir.file("out.csv");
  try {
    annotate_samples_csv(in, out, p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(in + ":3:6: column 'theta_o'", 0), 0u) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(dir.entries().size(), 1u);

  const std::string annotated = dir.write("ann.csv",
                                          "theta_i,phi_i,theta_o,phi_o,intensity\n"
                                          "30,0,30,180,1\n");
  try {
    annotate_samples_csv(annotated, out, p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(annotated + ":1:29: the input already has a column "
                                                      "'intensity'",
                                          0),
              0u)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace anisofit
