// The eval and synth commands, run as a user runs them (the built binary): eval --json
// reproduces the formulas of docs/models.md at hand-checked points, bad options give a message
// and a non-zero exit, sample files are annotated, synth writes samples and manifest or
// nothing.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_test_util.h"

namespace {

using anisofit::testing::Cli;
using anisofit::testing::CommandResult;
using anisofit::testing::read_all;
namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<std::string> angles(double ti, double pi, double to, double po) {
  return {"--theta-i", std::to_string(ti), "--phi-i", std::to_string(pi),
          "--theta-o", std::to_string(to), "--phi-o", std::to_string(po)};
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// docs/models.md, model T, written out independently of brdf/: H = (L + V)/|L + V|,
// (hu, hv, hw) = (H.M, H.(N x M), H.N), lobe = 2 (hw/c) / ((hu/a)^2 + (hv/b)^2 + (hw/c)^2).
double takagi_lobe_by_hand(double ti, double pi, double to, double po, double a, double b, double c,
                           double psi_deg) {
  const double l[3] = {std::sin(ti * kDeg) * std::cos(pi * kDeg),
                       std::sin(ti * kDeg) * std::sin(pi * kDeg), std::cos(ti * kDeg)};
  const double v[3] = {std::sin(to * kDeg) * std::cos(po * kDeg),
                       std::sin(to * kDeg) * std::sin(po * kDeg), std::cos(to * kDeg)};
  double h[3] = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
  const double n = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  for (double& x : h) x /= n;
  const double cp = std::cos(psi_deg * kDeg), sp = std::sin(psi_deg * kDeg);
  const double hu = h[0] * cp + h[1] * sp, hv = -h[0] * sp + h[1] * cp, hw = h[2];
  const double d = (hu / a) * (hu / a) + (hv / b) * (hv / b) + (hw / c) * (hw / c);
  return 2.0 * (hw / c) / d;
}

// At theta_i = theta_o = 30, phi_i = 0, phi_o = 180 the half vector is the normal, so the
// takagi lobe is 2c = 80 for a=1 b=5 c=40: intensity 80 (ks = 1, kd = 0), brdf 80/cos 30.
TEST_F(Cli, EvalTakagiAtTheMirrorGeometry) {
  const auto j = eval_json(concat({"--model", "takagi", "--param", "a=1", "--param", "b=5",
                                   "--param", "c=40", "--param", "ks=1"},
                                  angles(30, 0, 30, 180)));
  EXPECT_NEAR(j.at("intensity").get<double>(), 80.0, 1e-12);
  EXPECT_NEAR(j.at("brdf").get<double>(), 80.0 / std::cos(30 * kDeg), 1e-12);
  EXPECT_NEAR(j.at("lobe").get<double>(), 80.0, 1e-12);
  EXPECT_TRUE(j.at("warnings").empty());
}

// Off the peak, with psi, kd and ks: intensity = kd cos theta_i + ks lobe_T, the lobe
// computed by hand from docs/models.md.
TEST_F(Cli, EvalTakagiOffPeakMatchesTheFormula) {
  const double lobe = takagi_lobe_by_hand(45, 0, 20, 150, 0.1, 0.3, 1.0, 30.0);
  const double expected = 0.5 * std::cos(45 * kDeg) + 2.0 * lobe;
  const auto j =
      eval_json(concat({"--model", "takagi", "--param", "a=0.1", "--param", "b=0.3", "--param",
                        "c=1", "--param", "ks=2", "--param", "kd=0.5", "--param", "psi=30"},
                       angles(45, 0, 20, 150)));
  EXPECT_NEAR(j.at("lobe").get<double>(), lobe, 1e-12 * lobe);
  EXPECT_NEAR(j.at("intensity").get<double>(), expected, 1e-12 * expected);
  EXPECT_NEAR(j.at("brdf").get<double>(), expected / std::cos(45 * kDeg), 1e-12 * expected);
}

// Model O: with the view along the mirror direction W the lobe is 2r; at grazing
// same-side geometry (80, 0, 80, 0) the eye is more than 90 degrees from W and the lobe is
// exactly 0 (docs/models.md claim 2), leaving kd cos theta_i.
TEST_F(Cli, EvalOhiraMirrorAndGrazing) {
  const std::vector<std::string> model = {"--model", "ohira",  "--param", "p=0.1",
                                          "--param", "q=0.3",  "--param", "r=1.5",
                                          "--param", "ks=0.5", "--param", "kd=0.2"};
  const auto mirror = eval_json(concat(model, angles(40, 20, 40, 200)));
  EXPECT_NEAR(mirror.at("lobe").get<double>(), 3.0, 1e-12);
  EXPECT_NEAR(mirror.at("intensity").get<double>(), 0.2 * std::cos(40 * kDeg) + 1.5, 1e-12);
  const auto grazing = eval_json(concat(model, angles(80, 0, 80, 0)));
  EXPECT_EQ(grazing.at("lobe").get<double>(), 0.0);
  EXPECT_NEAR(grazing.at("intensity").get<double>(), 0.2 * std::cos(80 * kDeg), 1e-15);
}

// Three values of ks make the model RGB: intensity and brdf become [r, g, b] arrays.
TEST_F(Cli, EvalRgbGivesArrays) {
  const auto j = eval_json(concat({"--model", "takagi", "--param", "a=1", "--param", "b=5",
                                   "--param", "c=40", "--param", "ks=0.5,0.25,0.125"},
                                  angles(30, 0, 30, 180)));
  ASSERT_TRUE(j.at("intensity").is_array());
  ASSERT_EQ(j.at("intensity").size(), 3u);
  EXPECT_NEAR(j["intensity"][0].get<double>(), 40.0, 1e-12);
  EXPECT_NEAR(j["intensity"][2].get<double>(), 10.0, 1e-12);
  EXPECT_NEAR(j["brdf"][1].get<double>(), 20.0 / std::cos(30 * kDeg), 1e-12);
}

// At theta_i = 90 the BRDF (intensity / cos theta_i) is undefined: null in JSON with a
// warning that says why, and a sentence in text mode.
TEST_F(Cli, EvalAtNinetyDegreesHasNoBrdf) {
  const std::vector<std::string> args =
      concat({"eval", "--model", "takagi", "--param", "kd=0.3"}, angles(90, 0, 30, 180));
  const auto j = eval_json({args.begin() + 1, args.end()});
  EXPECT_TRUE(j.at("brdf").is_null());
  ASSERT_EQ(j.at("warnings").size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("theta_i = 90"), std::string::npos);
  const CommandResult text = run(args);
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("brdf       undefined (theta_i = 90 deg"), std::string::npos) << text.out;
}

// Text mode prints one readable line per quantity, and domain warnings go to stderr.
TEST_F(Cli, EvalTextMode) {
  const CommandResult r =
      run(concat({"eval", "--model", "takagi", "--param", "a=0.5", "--param", "b=0.2"},
                 angles(30, 0, 30, 180)));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("intensity  "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("brdf       "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: a > b"), std::string::npos) << r.err;
}

// Bad options: a message naming the problem on stderr, exit status 1, nothing on stdout.
TEST_F(Cli, EvalBadOptionsFail) {
  const auto expect_failure = [&](const std::vector<std::string>& args, const std::string& text) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.exit_code, 1) << text;
    EXPECT_NE(r.err.find(text), std::string::npos) << "stderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  const auto point = angles(30, 0, 30, 180);
  expect_failure(concat({"eval", "--model", "takagi", "--param", "zz=1"}, point),
                 "unknown parameter 'zz' for model takagi");
  expect_failure(concat({"eval", "--model", "takagi", "--param", "a=abc"}, point),
                 "parameter 'a': 'abc' is not a number");
  expect_failure(concat({"eval", "--model", "takagi", "--param", "c=-1"}, point),
                 "parameter 'c' must be > 0");
  expect_failure(concat({"eval", "--model", "ohira", "--param", "a=1"}, point),
                 "unknown parameter 'a' for model ohira");
  expect_failure({"eval", "--model", "takagi", "--theta-i", "95", "--phi-i", "0", "--theta-o", "30",
                  "--phi-o", "0"},
                 "--theta-i must be in [0, 90] degrees");
  expect_failure({"eval", "--model", "takagi", "--theta-i", "30"}, "--phi-i is required");
  expect_failure({"eval", "--model", "takagi", "--samples", "x.csv"}, "--samples needs --out");
  expect_failure({"eval", "--model", "takagi", "--samples", "missing.csv", "--out", "o.csv"},
                 "cannot read 'missing.csv'");
  const CommandResult usage = run({"eval", "--model", "takagi", "--theta-i", "abc"});
  EXPECT_NE(usage.exit_code, 0);  // a CLI11 usage error
}

// eval --samples annotates every row with the model's columns and reports bad rows with
// their file, line and column.
TEST_F(Cli, EvalAnnotatesASampleFile) {
  std::ofstream(work() / "in.csv") << "theta_i,phi_i,theta_o,phi_o,brdf\n"
                                      "30,0,30,180,90\n"
                                      "45,0,20,150,-0.1\n";
  const CommandResult r = run({"eval", "--model", "takagi", "--param", "a=1", "--param", "b=5",
                               "--param", "c=40", "--samples", "in.csv", "--out", "out.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 negative BRDF values"), std::string::npos) << r.err;
  const std::string out = read_all(work() / "out.csv");
  EXPECT_EQ(out.rfind("theta_i,phi_i,theta_o,phi_o,brdf,intensity,brdf_model\n30,0,30,180,90,", 0),
            0u)
      << out;
  std::ofstream(work() / "bad.csv") << "theta_i,phi_i,theta_o,phi_o\n30,0,30,1x0\n";
  const CommandResult bad =
      run({"eval", "--model", "takagi", "--samples", "bad.csv", "--out", "o.csv"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bad.csv:2:9: column 'phi_o': '1x0' is not a number"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(work() / "o.csv"));
}

// synth writes the samples and a manifest with the truth (names, gauge invariants,
// design, noise, seed, the command as given); on an error it writes neither.
TEST_F(Cli, SynthWritesSamplesAndManifestOrNothing) {
  const CommandResult r =
      run({"synth",         "--model",  "takagi",      "--param", "a=0.05",
           "--param",       "b=0.25",   "--param",     "c=2",     "--param",
           "ks=0.5",        "--design", "random",      "--count", "300",
           "--grazing",     "20",       "--noise-rel", "0.01",    "--noise-floor=1e-4",
           "--write-sigma", "--seed",   "9",           "--out",   "s.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = nlohmann::json::parse(read_all(work() / "s.json"));
  EXPECT_EQ(m.at("sample_count").get<int>(), 320);
  EXPECT_EQ(m.at("seed").get<int>(), 9);
  const auto& truth = m.at("true_model");
  EXPECT_EQ(truth.at("params").at("b").get<double>(), 0.25);
  EXPECT_NEAR(truth.at("gauge_invariant").at("a/c").get<double>(), 0.025, 1e-15);
  EXPECT_NEAR(truth.at("gauge_invariant").at("ks*c").get<double>(), 1.0, 1e-15);
  EXPECT_EQ(m.at("design").at("kind"), "random");
  EXPECT_EQ(m.at("noise").at("relative").get<double>(), 0.01);
  EXPECT_EQ(m.at("command").get<std::string>(),
            "anisofit synth --model takagi --param a=0.05 --param b=0.25 --param c=2 --param "
            "ks=0.5 --design random --count 300 --grazing 20 --noise-rel 0.01 --noise-floor "
            "1e-4 --write-sigma --seed 9 --out s.csv");
  const std::string csv = read_all(work() / "s.csv");
  EXPECT_NE(csv.find("theta_i,phi_i,theta_o,phi_o,brdf,sigma\n"), std::string::npos);

  const auto expect_nothing_written = [&](const std::vector<std::string>& args,
                                          const std::string& text) {
    const CommandResult bad = run(args);
    EXPECT_EQ(bad.exit_code, 1);
    EXPECT_NE(bad.err.find(text), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(work() / "t.csv"));
    EXPECT_FALSE(fs::exists(work() / "t.json"));
  };
  expect_nothing_written({"synth", "--model", "takagi", "--design", "grid", "--count", "10",
                          "--seed", "1", "--out", "t.csv"},
                         "--count does not apply to --design grid");
  expect_nothing_written({"synth", "--model", "ohira", "--design", "random", "--noise-rel", "0.01",
                          "--write-sigma", "--seed", "1", "--out", "t.csv"},
                         "add a noise floor");
  expect_nothing_written(
      {"synth", "--model", "takagi", "--design", "spiral", "--seed", "1", "--out", "t.csv"},
      "unknown design 'spiral'");
  expect_nothing_written({"synth", "--model", "takagi", "--design", "grid", "--theta-ceiling", "90",
                          "--seed", "1", "--out", "t.csv"},
                         "theta ceiling must be in (0, 90)");
  expect_nothing_written({"synth", "--model", "takagi", "--design", "grid", "--seed", "1", "--out",
                          "no-such-dir/t.csv"},
                         "does not exist");
  // No stray temporary files either.
  int files = 0;
  for (const auto& e : fs::directory_iterator(work())) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

}  // namespace
