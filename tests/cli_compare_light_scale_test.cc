// `anisofit compare --free light-scale` on samples of four fixed lights, one 5 % brighter, run
// as a user runs it: the scales in report.json, the summary and the page; every candidate
// fitted to the divided data (no light_scale_differs, the scales counted in n_free); without
// the option the comparison's candidates warn light_scale_differs; the option refused on
// samples without fixed lights (status 2, a sentence, nothing written).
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

class CliCompareLightScale : public Cli {
 protected:
  // The shared light-scale samples (tests/light_scale_test_util.h), seed 2, the light at
  // (30, 0) `factor` times too bright (the random design: no lights).
  void make(const std::string& name, double factor, bool lights = true) {
    anisofit::write_samples_csv((work() / name).string(),
                                anisofit::testing::four_light_samples(2, factor, 400, lights));
  }

  nlohmann::json compare_json(const std::string& out, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"compare",   "l.csv", "--out",      out,
                                     "--threads", "2",     "--json-out", out + ".json"};
    args.insert(args.end(), extra.begin(), extra.end());
    last_ = run(args);
    EXPECT_EQ(last_.exit_code, 0) << last_.err;
    return nlohmann::json::parse(read_all(work() / (out + ".json")));
  }

  static bool warns(const nlohmann::json& model) {
    for (const nlohmann::json& w : model["warnings"]) {
      if (w["code"] == "light_scale_differs") return true;
    }
    return false;
  }

  static const nlohmann::json& selected(const nlohmann::json& report) {
    for (const nlohmann::json& m : report["models"]) {
      if (m["label"] == report["selected_label"]) return m;
    }
    ADD_FAILURE() << "no model " << report["selected_label"];
    return report["models"][0];
  }

  CommandResult last_;
};

// Property: without the option the comparison says the lights differ: its selected
// candidate warns light_scale_differs and the report's warnings say --free light-scale.
TEST_F(CliCompareLightScale, WarnsWithoutTheOption) {
  make("l.csv", 1.05);
  const nlohmann::json held = compare_json("held", {});
  EXPECT_TRUE(warns(selected(held))) << selected(held)["warnings"].dump();
  EXPECT_NE(held["warnings"].dump().find("--free light-scale"), std::string::npos)
      << held["warnings"].dump();
  EXPECT_FALSE(held.contains("light_scales"));
  EXPECT_FALSE(held["options"]["free_light_scale"].get<bool>());
}

// Property: with --free light-scale the report gives one scale per light, the bright one held
// at 1 and the others within 3 errors of 1 / 1.05; no candidate warns light_scale_differs
// (each saw the divided data); each candidate's n_free is the held comparison's + 3 (BIC
// counts the scales in every candidate alike) and its own scales are the report's; the summary
// on standard output and the page list the scales.
TEST_F(CliCompareLightScale, TheScalesInTheReport) {
  make("l.csv", 1.05);
  const nlohmann::json held = compare_json("held", {});
  const nlohmann::json freed = compare_json("freed", {"--free", "light-scale"});
  EXPECT_TRUE(freed["options"]["free_light_scale"].get<bool>());
  ASSERT_TRUE(freed.contains("light_scales")) << freed.dump().substr(0, 2000);
  const nlohmann::json& scales = freed["light_scales"];
  EXPECT_NE(scales["estimated_by"].get<std::string>().find("(psi free)"), std::string::npos);
  EXPECT_GE(scales["rounds"].get<int>(), 2);  // the first round's scales are all 1
  const nlohmann::json& lights = scales["lights"];
  ASSERT_EQ(lights.size(), 4u) << lights.dump();
  EXPECT_EQ(lights[0]["theta_i_deg"], 30.0);
  EXPECT_EQ(lights[0]["phi_i_deg"], 0.0);
  EXPECT_TRUE(lights[0]["held"].get<bool>());
  EXPECT_EQ(lights[0]["scale"], 1.0);
  for (int g = 1; g < 4; ++g) {
    const nlohmann::json& l = lights[g];
    EXPECT_FALSE(l["held"].get<bool>());
    EXPECT_NEAR(l["scale"].get<double>(), 1.0 / 1.05, 3.0 * l["error"].get<double>()) << l.dump();
  }
  ASSERT_EQ(freed["models"].size(), held["models"].size());
  for (std::size_t k = 0; k < freed["models"].size(); ++k) {
    const nlohmann::json& m = freed["models"][k];
    EXPECT_FALSE(warns(m)) << m["label"];
    EXPECT_EQ(m["n_free"].get<int>(), held["models"][k]["n_free"].get<int>() + 3) << m["label"];
    ASSERT_EQ(m["light_scales"].size(), 4u) << m["label"];
    for (int g = 0; g < 4; ++g) EXPECT_EQ(m["light_scales"][g]["scale"], lights[g]["scale"]);
  }
  EXPECT_NE(last_.out.find("light scales (estimated once by"), std::string::npos) << last_.out;
  const std::string page = read_all(work() / "freed" / "report.html");
  EXPECT_NE(page.find("<h3>Light scales</h3>"), std::string::npos);
}

// Property: --free light-scale on samples without fixed lights (the random design) is a usage
// error said before any fit: status 2, the sentence says why, and neither the report folder
// nor the JSON is written. Another parameter to free is a usage error too.
TEST_F(CliCompareLightScale, RefusedWithoutFixedLights) {
  make("l.csv", 1.0, false);
  CommandResult r =
      run({"compare", "l.csv", "--out", "rep", "--free", "light-scale", "--json-out", "bad.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("the samples do not fall under a few fixed lights"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(work() / "rep"));
  EXPECT_FALSE(std::filesystem::exists(work() / "bad.json"));
  r = run({"compare", "l.csv", "--out", "rep", "--free", "psi"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("compare frees light-scale only"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(work() / "rep"));
}

}  // namespace
