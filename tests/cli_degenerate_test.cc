// Data at the edges, run as a user runs it (the built binary): every member of the family
// fitted, and compared, on samples that are all zero, all negative, constant, dark noise
// around zero, a single row, or far from 1 in their units. Each run ends cleanly (status 0, or 1
// with one sentence where the data cannot be fitted at all) and writes no NaN or infinity; a fit
// whose model is zero everywhere says so, and gives no standard error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_test_util.h"

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
using anisofit::testing::read_all;
namespace fs = std::filesystem;

const std::vector<std::string> kModels = {"lambert", "takagi-iso", "takagi", "ohira"};

// The text a reader sees: without the base64 of embedded images (data: URIs), whose letters
// spell anything. (A loop: std::regex recurses over a run of megabytes.)
std::string without_data_uris(const std::string& text) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t uri = text.find("data:"); uri != std::string::npos;
       uri = text.find("data:", at)) {
    out.append(text, at, uri - at);
    at = text.find_first_of("\"')", uri);
    if (at == std::string::npos) at = text.size();
  }
  out.append(text, at, std::string::npos);
  return out;
}

// A NaN or an infinity as a number would print it ("nan", "-nan", "inf", "Infinity", "NaN"),
// not inside a word ("information", "infinite").
bool has_non_finite(const std::string& text) {
  static const std::regex token("(^|[^A-Za-z_])[-+]?(nan|inf|infinity)([^A-Za-z_]|$)",
                                std::regex::icase);
  return std::regex_search(without_data_uris(text), token);
}

std::string first_non_finite(const std::string& text) {
  static const std::regex token(".{0,60}(^|[^A-Za-z_])[-+]?(nan|inf|infinity)([^A-Za-z_]|$).{0,20}",
                                std::regex::icase);
  std::smatch m;
  const std::string seen = without_data_uris(text);
  return std::regex_search(seen, m, token) ? m.str() : "";
}

bool has_warning(const nlohmann::json& j, const std::string& code) {
  for (const auto& w : j.at("warnings")) {
    if (w.at("code") == code) return true;
  }
  return false;
}

class Degenerate : public Cli {
 protected:
  // The geometries of a synth design (model T, 200 random samples) with the BRDF replaced by
  // `brdf(row, value)` (value: the design's BRDF); the first `rows` rows only when rows > 0.
  void write_data(const std::string& name, const std::function<double(int, double)>& brdf,
                  int rows = 0) {
    make_samples("geometry.csv");
    std::istringstream in(read_all(work() / "geometry.csv"));
    std::ofstream out(work() / name);
    std::string line;
    int row = 0;
    bool header = false;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const std::string head = line.substr(0, line.rfind(','));
      if (!header) {
        ASSERT_EQ(line, "theta_i,phi_i,theta_o,phi_o,brdf");
        out << line << "\n";
        header = true;
        continue;
      }
      if (rows > 0 && row >= rows) break;
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.17g",
                    brdf(row++, std::stod(line.substr(line.rfind(',') + 1))));
      out << head << "," << cell << "\n";
    }
  }

  void write_all() {
    write_data("zero.csv", [](int, double) { return 0.0; });
    write_data("negative.csv", [](int, double) { return -1.5; });
    write_data("constant.csv", [](int, double) { return 0.7; });
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 1e-3);
    write_data("dark.csv", [&](int, double) { return noise(rng); });
    write_data(
        "one.csv", [](int, double) { return 0.3; }, 1);
  }

  // `fit FILE --model M --json-out out.json`: status 0, or 1 with one sentence; no NaN or
  // infinity in the summary, the messages or the JSON.
  nlohmann::json fit(const std::string& file, const std::string& model, bool may_refuse) {
    const std::string json = file + "-" + model + ".json";
    const CommandResult r = run({"fit", file, "--model", model, "--json-out", json});
    const std::string what = "fit " + file + " --model " + model;
    if (may_refuse && r.exit_code == 1) {
      EXPECT_NE(r.err.find("anisofit: error: "), std::string::npos) << what << ": " << r.err;
      EXPECT_FALSE(fs::exists(work() / json)) << what;
      return nullptr;
    }
    EXPECT_EQ(r.exit_code, 0) << what << ": " << r.err;
    EXPECT_FALSE(has_non_finite(r.out)) << what << ": " << first_non_finite(r.out);
    EXPECT_FALSE(has_non_finite(r.err)) << what << ": " << first_non_finite(r.err);
    if (r.exit_code != 0) return nullptr;
    const std::string text = read_all(work() / json);
    EXPECT_FALSE(has_non_finite(text)) << what << ": " << first_non_finite(text);
    return nlohmann::json::parse(text);
  }

  // `compare FILE --out DIR`: status 0 and no NaN or infinity in what it prints or in the
  // report's text files; or status 1 with one sentence when `may_refuse`.
  nlohmann::json compare(const std::string& file, bool may_refuse) {
    const std::string dir = file + "-report";
    const CommandResult r = run({"compare", file, "--out", dir, "--quiet"});
    const std::string what = "compare " + file;
    if (may_refuse && r.exit_code == 1) {
      EXPECT_NE(r.err.find("anisofit: error: "), std::string::npos) << what << ": " << r.err;
      EXPECT_FALSE(fs::exists(work() / dir)) << what;
      return nullptr;
    }
    EXPECT_EQ(r.exit_code, 0) << what << ": " << r.err;
    EXPECT_FALSE(has_non_finite(r.out)) << what << ": " << first_non_finite(r.out);
    EXPECT_FALSE(has_non_finite(r.err)) << what << ": " << first_non_finite(r.err);
    if (r.exit_code != 0) return nullptr;
    for (const auto& entry : fs::directory_iterator(work() / dir)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".json" && ext != ".html" && ext != ".svg") continue;
      const std::string text = read_all(entry.path());
      EXPECT_FALSE(has_non_finite(text))
          << what << ": " << entry.path().filename() << ": " << first_non_finite(text);
    }
    return nlohmann::json::parse(read_all(work() / dir / "report.json"));
  }
};

// Every member on every kind of data: a clean end, finite output.
TEST_F(Degenerate, EveryMemberFitsEveryDataCleanly) {
  write_all();
  for (const std::string file : {"zero.csv", "negative.csv", "constant.csv", "dark.csv"}) {
    for (const std::string& model : kModels) fit(file, model, false);
  }
  // One sample: at least as many free parameters as residuals, so no fit; a sentence says so.
  for (const std::string& model : kModels) {
    const nlohmann::json j = fit("one.csv", model, true);
    EXPECT_TRUE(j.is_null()) << model << ": " << j.dump();
  }
}

// A model that is zero everywhere (kd, and ks, at 0) on data that holds no signal: the
// parameters sit at their bounds with no standard error, and a warning says in words that
// the data holds no signal the model can fit.
TEST_F(Degenerate, AZeroModelSaysTheDataHoldsNoSignal) {
  write_all();
  for (const std::string file : {"zero.csv", "negative.csv"}) {
    for (const std::string& model : kModels) {
      const nlohmann::json j = fit(file, model, false);
      if (j.is_null()) continue;
      const std::string what = file + " " + model;
      EXPECT_EQ(j.at("params").at("kd"), 0.0) << what;
      EXPECT_TRUE(j.at("stderr").at("kd").is_null()) << what << ": " << j.at("stderr").dump();
      for (const auto& [name, se] : j.at("stderr").items()) {
        EXPECT_TRUE(se.is_null()) << what << ": " << name << " = " << se;
      }
      EXPECT_TRUE(has_warning(j, "no_signal")) << what << ": " << j.at("warnings").dump();
      EXPECT_TRUE(j.at("first_order").at("decrement").is_number()) << what;
      EXPECT_EQ(j.at("n_free"), model == "lambert" ? 1 : model == "takagi-iso" ? 3 : 4) << what;
    }
  }
}

// A zero UTIA table (6 x 48 x 6 x 48 RGB cells of float64 zeros) holds no signal either.
TEST_F(Degenerate, AZeroUtiaTableHoldsNoSignal) {
  {
    std::ofstream out(work() / "zero.bin", std::ios::binary);
    const std::vector<char> zeros(6 * 48 * 6 * 48 * 3 * sizeof(double), 0);
    out.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
  }
  for (const std::string model : {"lambert", "takagi"}) {
    const nlohmann::json j = fit("zero.bin", model, false);
    if (j.is_null()) continue;
    EXPECT_TRUE(has_warning(j, "no_signal")) << model << ": " << j.at("warnings").dump();
  }
}

// Sigmas so large that every weighted residual's square underflows (1e200 on values of order
// 1): the fit would see no data, and says so, naming the sample, instead of returning a zero
// model (or crashing, for lambert).
TEST_F(Degenerate, SigmasTooLargeForTheValuesAreRefused) {
  make_samples("s.csv");
  std::istringstream in(read_all(work() / "s.csv"));
  std::ofstream out(work() / "huge_sigma.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    out << line << (line.rfind("theta_i", 0) == 0 ? ",sigma" : ",1e200") << "\n";
  }
  out.close();
  for (const std::string& model : kModels) {
    const CommandResult r = run({"fit", "huge_sigma.csv", "--model", model});
    EXPECT_EQ(r.exit_code, 1) << model << ": " << r.err;
    EXPECT_NE(r.err.find("the sigmas are too large for the values"), std::string::npos)
        << model << ": " << r.err;
    EXPECT_NE(r.err.find("sigma 1e+200"), std::string::npos) << model << ": " << r.err;
  }
}

// compare on the same data: a clean end; on data without signal nothing is selected, and the
// reason says why; one sample is refused (fewer samples than folds).
TEST_F(Degenerate, CompareEndsCleanlyOnEveryData) {
  write_all();
  for (const std::string file : {"zero.csv", "negative.csv"}) {
    const nlohmann::json j = compare(file, false);
    if (j.is_null()) continue;
    EXPECT_TRUE(j.at("selected_model").is_null()) << file << ": " << j.at("reason");
    EXPECT_NE(j.at("reason").get<std::string>().find("no signal"), std::string::npos)
        << file << ": " << j.at("reason");
  }
  for (const std::string file : {"constant.csv", "dark.csv"}) compare(file, false);
  const nlohmann::json one = compare("one.csv", true);
  EXPECT_TRUE(one.is_null()) << one.dump();
}

// Data far from 1 in its units: the fits do not depend on the units, and neither does the
// report: renders of values beyond a 32-bit pixel (1e50) or below it (1e-50) are made at a
// common power of two and say so, chart labels of 1e40 are powers of ten (a 41-digit label
// made the chart too small for it, and 1e50 crashed in the renders' difference colours).
TEST_F(Degenerate, CompareOfDataFarFromOneInItsUnitsWritesItsReport) {
  for (const double scale : {1e20, 1e40, 1e50, 1e-50}) {
    const std::string file =
        "scaled_" + std::to_string(static_cast<int>(std::log10(scale))) + ".csv";
    write_data(file, [&](int, double value) { return value * scale; });
    const nlohmann::json j = compare(file, false);
    if (j.is_null()) continue;
    EXPECT_EQ(j.at("selected_model"), "takagi") << file << ": " << j.at("reason");
    const double radiance_scale = j.at("scene").at("radiance_scale").get<double>();
    if (scale == 1e20) {
      EXPECT_EQ(radiance_scale, 1.0) << file;  // a 32-bit pixel holds it as it is
    } else {
      // A power of two that brings the models' peak to [1, 2).
      EXPECT_GT(radiance_scale * scale, 0.05) << file;
      EXPECT_LT(radiance_scale * scale, 2.0) << file;
    }
  }
}

}  // namespace
