// `anisofit fit --ceiling`, run as a user runs it: a ceiling given on the command line censors
// the samples at it (the `saturated` warning in the JSON, with its numbers, and on standard
// error), `none` turns the default detection off, and a value that is not a ceiling is
// refused with a sentence naming the option (status 2, a usage error).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/csv.h"
#include "samples/synthetic.h"
#include "tests/cli_test_util.h"

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
using anisofit::testing::read_all;

class CliSaturation : public Cli {
 protected:
  // Model T, 3000 random samples, 1 % noise, clipped at 30 % of the lobe's peak and
  // quantised to 8 bits; returns the ceiling (the top reading) and counts the samples at it.
  double make_saturated(const std::string& name, std::size_t* at) {
    anisofit::ModelParams t = anisofit::ModelParams::defaults(anisofit::Lobe::kTakagi);
    t.s1 = 0.1, t.s2 = 0.4, t.s3 = 1.0, t.ks[0] = 0.8, t.kd[0] = 0.1;
    anisofit::Design d;
    d.kind = anisofit::DesignKind::kRandom;
    d.count = 3000;
    anisofit::Noise n;
    n.relative = 0.01;
    anisofit::Dataset data = anisofit::synthesize(t, d, n, 4);
    // The lobe's peak: the BRDF kd + 2 ks c at normal incidence, in the mirror direction.
    const double top = t.kd[0] + 2.0 * t.ks[0] * t.s3;
    const double step = 0.3 * top / 255.0, ceiling = 255.0 * step;
    *at = 0;
    for (double& v : data.brdf[0]) {
      v = std::round(std::min(v, 0.3 * top) / step) * step;
      *at += v == ceiling;
    }
    anisofit::write_samples_csv((work() / name).string(), data);
    return ceiling;
  }

  nlohmann::json fit_json(const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"fit", "sat.csv", "--json-out", "out.json", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    last_ = run(args);
    EXPECT_EQ(last_.exit_code, 0) << last_.err;
    return nlohmann::json::parse(read_all(work() / "out.json"));
  }

  static const nlohmann::json* saturated(const nlohmann::json& j) {
    for (const nlohmann::json& w : j["warnings"]) {
      if (w["code"] == "saturated") return &w;
    }
    return nullptr;
  }

  CommandResult last_;
};

// Property: --ceiling V censors the samples at V: the JSON's `saturated` warning has their
// count (counted here), share and the ceiling, marked as given, and standard error says it.
TEST_F(CliSaturation, AGivenCeilingIsReportedWithItsNumbers) {
  std::size_t at = 0;
  const double ceiling = make_saturated("sat.csv", &at);
  ASSERT_GE(at, 100u);
  // The ceiling as a user types it: 17 significant digits, which read back to the same double.
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", ceiling);
  const nlohmann::json j = fit_json({"--ceiling", text});
  const nlohmann::json* w = saturated(j);
  ASSERT_NE(w, nullptr) << j["warnings"].dump();
  EXPECT_EQ((*w)["count"].get<double>(), static_cast<double>(at));
  EXPECT_NEAR((*w)["share"].get<double>(), static_cast<double>(at) / 3000.0, 1e-12);
  EXPECT_DOUBLE_EQ((*w)["ceiling"].get<double>(), ceiling);
  EXPECT_EQ((*w)["source"], "given");
  EXPECT_NE(last_.err.find("sit at the ceiling"), std::string::npos) << last_.err;
}

// Property: --ceiling none fits every value as measured: no `saturated` warning, where the
// default (auto) finds the pile-up on the same file.
TEST_F(CliSaturation, NoneTurnsTheDetectionOff) {
  std::size_t at = 0;
  make_saturated("sat.csv", &at);
  const nlohmann::json detected = fit_json({});
  ASSERT_NE(saturated(detected), nullptr);
  EXPECT_EQ((*saturated(detected))["source"], "detected");
  EXPECT_EQ(saturated(fit_json({"--ceiling", "none"})), nullptr);
}

// Property: a value that is not a ceiling (negative, zero, NaN, infinite, text, a number with
// trailing text) is refused before anything is read or written: status 2, one sentence naming
// --ceiling and what it takes.
TEST_F(CliSaturation, ABadCeilingIsRefusedWithASentence) {
  std::size_t at = 0;
  make_saturated("sat.csv", &at);
  for (const std::string bad : {"-0.5", "0", "nan", "inf", "high", "0.3x", ""}) {
    const CommandResult r = run({"fit", "sat.csv", "--ceiling", bad, "--json-out", "bad.json"});
    EXPECT_EQ(r.exit_code, 2) << "'" << bad << "': " << r.err;
    EXPECT_NE(r.err.find("--ceiling"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is not a ceiling: give the BRDF value"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(work() / "bad.json")) << bad;
  }
}

// Property: compare treats the saturated samples as fit does in every candidate: the report
// names the pile-up, and the held-out error of the true model (T) is that of the noise (within
// 1.5 times its in-sample rmse) and below lambert's, as censored held-out samples count only
// below the ceiling; --ceiling is refused there as in fit.
TEST_F(CliSaturation, CompareCensorsEveryCandidateAndItsHeldOutError) {
  std::size_t at = 0;
  make_saturated("sat.csv", &at);
  const CommandResult r = run({"compare", "sat.csv", "--out", "rep", "--folds", "2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_all(work() / "rep" / "report.json"));
  bool named = false;
  for (const nlohmann::json& w : j["warnings"]) {
    named =
        named || w["sentence"].get<std::string>().find("sit at the ceiling") != std::string::npos;
  }
  EXPECT_TRUE(named) << j["warnings"].dump();
  double takagi = 0.0, takagi_rmse = 0.0, lambert = 0.0;
  for (const nlohmann::json& m : j["models"]) {
    if (m["label"] == "takagi") takagi = m["heldout_rmse"], takagi_rmse = m["rmse"];
    if (m["label"] == "lambert") lambert = m["heldout_rmse"];
  }
  EXPECT_GT(takagi, 0.0);
  EXPECT_LT(takagi, 1.5 * takagi_rmse);
  EXPECT_LT(takagi, lambert);
  const CommandResult bad = run({"compare", "sat.csv", "--out", "rep2", "--ceiling", "nan"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--ceiling: 'nan' is not a ceiling"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(work() / "rep2"));
}

}  // namespace
