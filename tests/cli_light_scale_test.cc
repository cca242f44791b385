// `anisofit fit` on samples of four fixed lights, one 5 % brighter, run as a user runs it: the
// light_scale_differs warning in the JSON and on standard error, --free light-scale's scales
// in the JSON (valid against the schema's keys), and the option refused on samples without
// fixed lights (status 2, a sentence saying why, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/csv.h"
#include "samples/synthetic.h"
#include "tests/cli_test_util.h"
#include "tests/light_scale_test_util.h"

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
using anisofit::testing::read_all;

class CliLightScale : public Cli {
 protected:
  // The shared light-scale samples (tests/light_scale_test_util.h), seed 2, the light at
  // (30, 0) `factor` times too bright (the random design: no lights).
  void make(const std::string& name, double factor, bool lights = true) {
    anisofit::write_samples_csv((work() / name).string(),
                                anisofit::testing::four_light_samples(2, factor, 400, lights));
  }

  nlohmann::json fit_json(const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"fit", "l.csv", "--free", "psi", "--json-out", "out.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    last_ = run(args);
    EXPECT_EQ(last_.exit_code, 0) << last_.err;
    return nlohmann::json::parse(read_all(work() / "out.json"));
  }

  static bool warns(const nlohmann::json& j) {
    for (const nlohmann::json& w : j["warnings"]) {
      if (w["code"] == "light_scale_differs") return true;
    }
    return false;
  }

  CommandResult last_;
};

// Property: the default fit warns light_scale_differs, in the JSON and on standard error,
// saying --free light-scale; with --free light-scale the JSON has one scale per light, the
// bright one held at 1, the others within 3 errors of 1 / 1.05, and no warning.
TEST_F(CliLightScale, TheWarningAndTheScales) {
  make("l.csv", 1.05);
  const nlohmann::json held = fit_json({});
  EXPECT_TRUE(warns(held)) << held["warnings"].dump();
  EXPECT_NE(last_.err.find("--free light-scale fits one scale per light"), std::string::npos)
      << last_.err;
  const nlohmann::json freed = fit_json({"--free", "light-scale"});
  EXPECT_FALSE(warns(freed));
  ASSERT_EQ(freed["light_scales"].size(), 4u) << freed.dump();
  const nlohmann::json& bright = freed["light_scales"][0];
  EXPECT_EQ(bright["theta_i_deg"], 30.0);
  EXPECT_EQ(bright["phi_i_deg"], 0.0);
  EXPECT_TRUE(bright["held"].get<bool>());
  EXPECT_EQ(bright["scale"], 1.0);
  for (int g = 1; g < 4; ++g) {
    const nlohmann::json& l = freed["light_scales"][g];
    EXPECT_NEAR(l["scale"].get<double>(), 1.0 / 1.05, 3.0 * l["error"].get<double>()) << l.dump();
    EXPECT_EQ(l["samples"], 100);
  }
  EXPECT_EQ(freed["n_free"].get<int>(), held["n_free"].get<int>() + 3);
}

// Property: --free light-scale on samples without fixed lights (the random design) is a usage
// error: status 2, the sentence says why, and no JSON is written.
TEST_F(CliLightScale, RefusedWithoutFixedLights) {
  make("l.csv", 1.0, false);
  const CommandResult r = run({"fit", "l.csv", "--free", "light-scale", "--json-out", "bad.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("the samples do not fall under a few fixed lights"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(work() / "bad.json"));
}

}  // namespace
