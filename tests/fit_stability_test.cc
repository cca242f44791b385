// The reduced stability map (docs/stability.md): a few seeds of every condition that the
// default fit is known to handle, run through `anisofit stability` as a user runs it, and
// the bundled datasets fitted by their true models. Properties checked:
//   - the default fit, and the model compare selects, are never wrong without a warning (no
//     "silent" outcome) in the asserted conditions;
//   - the clean reference condition is recovered (so that the classification itself can
//     tell right from wrong);
//   - the bundled datasets, fitted by the model that made them, raise no false alarm.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Conditions of the map in which the default fit must never be silently wrong. A condition
// joins this list when the fitter handles it (right, or says why it may not be); it never
// leaves it. Every condition of the map is listed; docs/stability.md's "Silent failures"
// section shows what the full map (more seeds) still finds.
const std::vector<std::string> kAssertedConditions = {
    "clean",
    "far start",
    "bound start",
    "near-isotropic",
    "a,b,c,ks free",
    "grazing only",
    "no peak",
    "half hemisphere",
    "in-plane",
    "O singular frame",
    "outliers 1%",
    "noise 10%",
    "noise 30%",
    "N = 10",
    "N = 200",
    "peak 1e4 x diffuse",
    "peak 1e-2 x diffuse",
    "narrow a/c 0.003",
    "broad b/c 0.95",
    "Ward data",
    "GGX data",
    "psi 5 deg held",
    "outliers 10%",
    "N = 50",
    "saturated 30%",
    "offset 0.03",
    "theta_i +0.5 deg",
    "weak lobe, 4 lights",
    "one light 5% bright",
};

constexpr int kSeeds = 5;         // per cell, default fit
constexpr int kCompareSeeds = 2;  // per cell, compare (it fits every member of the family)

std::string shell_quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

nlohmann::json run_map(const std::vector<std::string>& conditions, const std::string& method,
                       int seeds) {
  std::string pattern = (fs::temp_directory_path() / "anisofit-stability-XXXXXX").string();
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  std::string names;
  for (const std::string& c : conditions) names += (names.empty() ? "" : ";") + c;
  const std::string cmd = shell_quoted(ANISOFIT_BINARY) + " stability --seeds " +
                          std::to_string(seeds) + " --jobs 2 --methods " + shell_quoted(method) +
                          " --conditions " + shell_quoted(names) + " --json-out " +
                          shell_quoted((dir / "map.json").string()) + " 2> " +
                          shell_quoted((dir / "stderr").string());
  const int status = std::system(cmd.c_str());
  std::ifstream err(dir / "stderr");
  std::stringstream err_text;
  err_text << err.rdbuf();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << err_text.str();
  std::ifstream in(dir / "map.json");
  nlohmann::json out = nlohmann::json::parse(in, nullptr, false);
  fs::remove_all(dir);
  return out;
}

// Checks one method's cells: no silent fit anywhere, every seed run where the method
// applies (compare does not apply where the gauge is broken on purpose), and in the clean
// reference every fit reaches the truth.
void expect_never_silent(const std::string& method, int seeds) {
  const nlohmann::json map = run_map(kAssertedConditions, method, seeds);
  ASSERT_TRUE(map.is_object()) << "no JSON from anisofit stability";
  ASSERT_EQ(map["conditions"].size(), kAssertedConditions.size());
  for (const auto& c : map["conditions"]) {
    for (const auto& m : c["methods"]) {
      const bool not_applicable = method == "compare" && c["name"] == "a,b,c,ks free";
      EXPECT_EQ(m["fits"].get<int>(), not_applicable ? 0 : seeds) << c["name"];
      EXPECT_EQ(m["silent"].get<int>(), 0)
          << c["name"] << ", " << m["method"] << ": silent seeds " << m["silent seeds"].dump();
      if (c["name"] == "clean") {
        EXPECT_EQ(m["right"].get<int>(), seeds);
      }
    }
  }
}

// The default fit, in every asserted condition, is right or says why it may not be.
TEST(StabilityMap, DefaultFitIsNeverSilentlyWrong) { expect_never_silent("default", kSeeds); }

// So is the model that compare selects.
TEST(StabilityMap, CompareIsNeverSilentlyWrong) { expect_never_silent("compare", kCompareSeeds); }

// Runs `anisofit fit FILE --model MODEL --json-out OUT` and returns the result's JSON.
nlohmann::json run_fit(const fs::path& file, const std::string& model) {
  std::string pattern = (fs::temp_directory_path() / "anisofit-stability-XXXXXX").string();
  EXPECT_NE(mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  const std::string cmd = shell_quoted(ANISOFIT_BINARY) + " fit " + shell_quoted(file.string()) +
                          " --model " + shell_quoted(model) + " --json-out " +
                          shell_quoted((dir / "fit.json").string()) + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  std::ifstream in(dir / "fit.json");
  nlohmann::json out = nlohmann::json::parse(in, nullptr, false);
  fs::remove_all(dir);
  return out;
}

// The bundled datasets (data/synthetic/) fitted by the model that made them, with the
// default options, carry no warning: a warning there would be a false alarm on clean,
// well-designed data.
TEST(StabilityMap, BundledDatasetsRaiseNoFalseAlarm) {
  const fs::path dir = fs::path(ANISOFIT_SOURCE_DIR) / "data" / "synthetic";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    fs::path manifest_path = entry.path();
    manifest_path.replace_extension(".json");
    std::ifstream manifest_in(manifest_path);
    const nlohmann::json manifest = nlohmann::json::parse(manifest_in);
    const nlohmann::json r =
        run_fit(entry.path(), manifest["true_model"]["model"].get<std::string>());
    ASSERT_TRUE(r.is_object() && r.contains("warnings")) << entry.path();
    // A true statement is not an alarm: brushed metal has no diffuse term, and a fit that
    // puts kd on its bound 0 says so.
    const auto& kd = manifest["true_model"]["params"]["kd"];
    const bool no_diffuse =
        kd.is_array() ? std::all_of(kd.begin(), kd.end(), [](const auto& v) { return v == 0.0; })
                      : kd == 0.0;
    std::string alarms;
    for (const auto& w : r["warnings"]) {
      const std::string text = w.at("message").get<std::string>();
      if (no_diffuse && w.at("code") == "bound_active" &&
          w.at("parameter").get<std::string>().rfind("kd", 0) == 0)
        continue;
      alarms += "\n  " + text;
    }
    EXPECT_TRUE(alarms.empty()) << entry.path().filename() << alarms;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

}  // namespace
