// Synthetic data: designs produce the samples they promise (counts, angle ranges, retro
// cone, grazing samples), noise is reproducible for a seed and has the stated statistics,
// and the committed datasets in data/synthetic are exactly what their manifests' commands
// regenerate.
#include "samples/synthetic.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "brdf/frame.h"
#include "brdf/params.h"
#include "brdf/units.h"
#include "core/error.h"
#include "core/interrupt.h"
#include "io/csv.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;

double view_light_angle(const SampleAngles& s) {
  return angle_between_degrees(direction_from_degrees(s.theta_i, s.phi_i),
                               direction_from_degrees(s.theta_o, s.phi_o));
}

// Azimuth difference phi_o - phi_i wrapped to (-180, 180].
double azimuth_difference(const SampleAngles& s) {
  double d = std::fmod(s.phi_o - s.phi_i, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

void expect_in_hemisphere(const std::vector<SampleAngles>& samples, double ceiling) {
  for (const SampleAngles& s : samples) {
    ASSERT_GE(s.theta_i, 0.0);
    ASSERT_LE(s.theta_i, ceiling);
    ASSERT_GE(s.theta_o, 0.0);
    ASSERT_LE(s.theta_o, ceiling);
    ASSERT_GE(s.phi_i, 0.0);
    ASSERT_LT(s.phi_i, 360.0);
    ASSERT_GE(s.phi_o, 0.0);
    ASSERT_LT(s.phi_o, 360.0);
  }
}

// Grid: (1 + (n_theta - 1) n_phi)^2 samples without a retro cone; the cone removes the
// samples whose view is the light (grid neighbours are farther than 5 degrees apart);
// polar angles that would reach 90 are clamped to the 89.9 ceiling.
TEST(Design, GridCountsAndCeiling) {
  Design d;
  d.kind = DesignKind::kGrid;
  d.theta_step = 30.0;
  d.phi_step = 90.0;
  d.retro_cone = 0.0;
  const auto all = design_samples(d, 1);
  // thetas 0, 30, 60, 89.9; 4 azimuths; the normal once: 13 directions.
  EXPECT_EQ(all.size(), 13u * 13u);
  expect_in_hemisphere(all, 89.9);
  std::set<double> thetas;
  for (const auto& s : all) thetas.insert(s.theta_i);
  EXPECT_EQ(thetas, (std::set<double>{0.0, 30.0, 60.0, 89.9}));
  d.retro_cone = 5.0;
  const auto cone = design_samples(d, 1);
  EXPECT_EQ(cone.size(), 13u * 13u - 13u);
  for (const auto& s : cone) EXPECT_GE(view_light_angle(s), 5.0);
}

// Planes: every view lies in the incidence plane (phi_o = phi_i or phi_i + 180) or the
// cross plane (phi_i +- 90); the count follows from the scans, the normal view once per
// incidence, and the two retro samples (view = light at the normal and at 89.9 degrees on
// the back side) are dropped.
TEST(Design, PlanesScansAndCount) {
  Design d;
  d.kind = DesignKind::kPlanes;
  d.plane_phi_i = {0.0};
  d.theta_step = 45.0;  // incidence 0, 45, 89.9
  d.scan_step = 30.0;   // views 0, 30, 60, 89.9 in 4 planes, the normal once: 13
  const auto samples = design_samples(d, 1);
  EXPECT_EQ(samples.size(), 3u * 13u - 2u);
  expect_in_hemisphere(samples, 89.9);
  for (const auto& s : samples) {
    EXPECT_GE(view_light_angle(s), 5.0);
    if (s.theta_o == 0.0) continue;
    const double dphi = std::abs(azimuth_difference(s));
    EXPECT_TRUE(dphi == 0.0 || dphi == 90.0 || dphi == 180.0) << dphi;
  }
  d.plane_phi_i = {0.0, 30.0, 90.0};
  const auto three = design_samples(d, 1);
  std::set<double> azimuths;
  for (const auto& s : three) azimuths.insert(s.phi_i);
  EXPECT_EQ(azimuths, (std::set<double>{0.0, 30.0, 90.0}));
}

// UTIA: theta 0..75 step 15 and phi step 7.5 for light and view, the normal once: 241
// directions, 241^2 samples without a cone; with the 5 degree cone exactly the pairs at
// least 5 degrees apart remain.
TEST(Design, UtiaGrid) {
  Design d;
  d.kind = DesignKind::kUtia;
  d.retro_cone = 0.0;
  const auto all = design_samples(d, 1);
  EXPECT_EQ(all.size(), 241u * 241u);
  for (const auto& s : all) {
    EXPECT_EQ(std::fmod(s.theta_i, 15.0), 0.0);
    EXPECT_LE(s.theta_o, 75.0);
    EXPECT_EQ(std::fmod(s.phi_o, 7.5), 0.0);
  }
  const auto outside = static_cast<std::size_t>(std::count_if(
      all.begin(), all.end(), [](const SampleAngles& s) { return view_light_angle(s) >= 5.0; }));
  d.retro_cone = 5.0;
  EXPECT_EQ(design_samples(d, 1).size(), outside);
  EXPECT_LT(outside, all.size() - 241u);  // neighbours at theta 15 are < 5 degrees apart
}

// Random: exactly `count` samples, outside the retro cone, below the theta limit, and
// uniform in solid angle (cos theta uniform: mean 1/2 over the hemisphere; with a 60
// degree cap, mean (1 + cos 60) / 2 = 0.75).
TEST(Design, RandomUniformInSolidAngle) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 20000;
  d.retro_cone = 10.0;
  d.theta_max = 90.0;
  auto samples = design_samples(d, 7);
  ASSERT_EQ(samples.size(), 20000u);
  expect_in_hemisphere(samples, 89.9);
  double mean_cos = 0.0;
  for (const auto& s : samples) {
    EXPECT_GE(view_light_angle(s), 10.0);
    mean_cos += std::cos(s.theta_o * kDegToRad);
  }
  mean_cos /= samples.size();
  EXPECT_NEAR(mean_cos, 0.5, 0.01);
  d.theta_max = 60.0;
  d.retro_cone = 0.0;
  samples = design_samples(d, 7);
  mean_cos = 0.0;
  for (const auto& s : samples) {
    EXPECT_LE(s.theta_i, 60.0);
    mean_cos += std::cos(s.theta_i * kDegToRad);
  }
  EXPECT_NEAR(mean_cos / samples.size(), 0.75, 0.005);
}

// Grazing: N extra samples after the design, same side, theta_i and theta_o in
// [70, 89.9], |phi_o - phi_i| <= 60, outside the retro cone.
TEST(Design, GrazingSamplesPresentAndInRange) {
  Design d;
  d.kind = DesignKind::kGrid;
  d.theta_step = 45.0;
  d.phi_step = 90.0;
  const std::size_t base = design_samples(d, 3).size();
  d.grazing = 500;
  const auto samples = design_samples(d, 3);
  ASSERT_EQ(samples.size(), base + 500u);
  for (std::size_t i = base; i < samples.size(); ++i) {
    const SampleAngles& s = samples[i];
    EXPECT_GE(s.theta_i, 70.0);
    EXPECT_LE(s.theta_i, 89.9);
    EXPECT_GE(s.theta_o, 70.0);
    EXPECT_LE(s.theta_o, 89.9);
    EXPECT_LE(std::abs(azimuth_difference(s)), 60.0 + 1e-9);
    EXPECT_GE(view_light_angle(s), 5.0);
  }
}

// Designs that cannot be measured are refused with a message.
TEST(Design, RefusesImpossibleDesigns) {
  const auto refused = [](auto edit) {
    Design d;
    edit(d);
    EXPECT_THROW(design_samples(d, 1), Error);
  };
  refused([](Design& d) { d.theta_step = 0.0; });
  refused([](Design& d) { d.phi_step = -1.0; });
  refused([](Design& d) { d.theta_max = 95.0; });
  refused([](Design& d) { d.theta_ceiling = 90.0; });
  refused([](Design& d) { d.retro_cone = 90.0; });
  refused([](Design& d) { d.kind = DesignKind::kPlanes, d.plane_phi_i.clear(); });
  refused([](Design& d) { d.kind = DesignKind::kRandom, d.count = 0; });
  refused([](Design& d) { d.grazing = 10, d.theta_ceiling = 60.0; });
  refused([](Design& d) { d.theta_step = 0.01, d.phi_step = 0.01; });  // > 1e8 samples
  EXPECT_THROW(design_kind_from_name("spiral"), Error);
}

// The engine is std::mt19937_64, whose output the C++ standard fixes: the first draw of
// the default seed 5489 is 14514284786278117030, and uniform() keeps its top 53 bits.
TEST(Random, StreamIsPortable) {
  RandomStream rng(5489);
  EXPECT_EQ(rng.uniform(), static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
  EXPECT_NE(derived_seed(1, 1), derived_seed(1, 2));
  EXPECT_NE(derived_seed(1, 1), derived_seed(2, 1));
}

// Box-Muller draws are standard normal: mean 0, variance 1, 68.27% within one sigma.
TEST(Random, GaussianStatistics) {
  RandomStream rng(12345);
  constexpr int kN = 200000;
  double sum = 0.0, sum2 = 0.0;
  int within = 0;
  for (int i = 0; i < kN; ++i) {
    const double z = rng.gaussian();
    sum += z, sum2 += z * z;
    within += std::abs(z) < 1.0;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.01);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.015);
  EXPECT_NEAR(static_cast<double>(within) / kN, 0.6827, 0.005);
}

ModelParams plastic() {
  return params_from_assignments(Lobe::kTakagi, {"a=0.2", "b=0.4", "ks=0.3", "kd=0.2"});
}

Design random_design(std::size_t n) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = n;
  return d;
}

// Without noise the values are the model's BRDF: intensity / cos theta_i; at the mirror
// geometry of a grid that is (kd cos theta_i + 2 c ks) / cos theta_i.
TEST(Synthesize, NoiseFreeValuesAreTheModel) {
  Design d;
  d.kind = DesignKind::kGrid;
  const ModelParams p = plastic();
  const Dataset data = synthesize(p, d, Noise{}, 5);
  ASSERT_EQ(data.size(), design_samples(d, 5).size());
  bool found_mirror = false;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const auto in = intensity(p, data.light(i), data.view(i));
    EXPECT_EQ(data.brdf[0][i], brdf_from_intensity(in[0], data.lz[i]));
    if (data.theta_i[i] == 30.0 && data.phi_i[i] == 0.0 && data.theta_o[i] == 30.0 &&
        data.phi_o[i] == 180.0) {
      found_mirror = true;
      const double c30 = std::cos(30.0 * kDegToRad);
      EXPECT_NEAR(data.brdf[0][i], (0.2 * c30 + 2.0 * 1.0 * 0.3) / c30, 1e-12);
    }
  }
  EXPECT_TRUE(found_mirror);
}

// synthesize asks `interrupted` as it goes, through the design and the noise (every few
// thousand samples), and stops at the first true (Interrupted); unasked, the same bits.
TEST(Synthesize, StopsWhenAsked) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = 200000;
  Noise noise;
  noise.relative = 0.01;
  int asked = 0;
  const std::function<bool()> counting = [&] { return ++asked < 0; };
  const Dataset along = synthesize(plastic(), d, noise, 3, nullptr, counting);
  EXPECT_GE(asked, 3 * 200000 / 20000);  // the draws, the true values, the noise
  const int all = asked;
  asked = 0;
  const std::function<bool()> stop_halfway = [&] { return ++asked == all / 2; };
  EXPECT_THROW(synthesize(plastic(), d, noise, 3, nullptr, stop_halfway), Interrupted);
  EXPECT_EQ(asked, all / 2);
  const Dataset plain = synthesize(plastic(), d, noise, 3);
  EXPECT_EQ(along.brdf[0], plain.brdf[0]);
  // A grid design asks as it collects its geometries.
  asked = 0;
  d.kind = DesignKind::kGrid;
  d.theta_step = 5, d.phi_step = 10;  // 649^2 geometries
  EXPECT_EQ(design_samples(d, 1, counting).size(), design_samples(d, 1).size());
  EXPECT_GE(asked, 649 * 649 / 20000);
}

// Same seed, same bits; another seed, other noise; the design stream does not depend on
// the noise settings.
TEST(Synthesize, DeterministicForASeed) {
  Noise n;
  n.relative = 0.05;
  n.floor = 1e-3;
  const Dataset a = synthesize(plastic(), random_design(2000), n, 42);
  const Dataset b = synthesize(plastic(), random_design(2000), n, 42);
  const Dataset c = synthesize(plastic(), random_design(2000), n, 43);
  EXPECT_EQ(a.brdf[0], b.brdf[0]);
  EXPECT_EQ(a.theta_i, b.theta_i);
  EXPECT_NE(a.brdf[0], c.brdf[0]);
  n.relative = 0.2;
  const Dataset other_noise = synthesize(plastic(), random_design(2000), n, 42);
  EXPECT_EQ(a.theta_o, other_noise.theta_o);
  EXPECT_EQ(a.phi_o, other_noise.phi_o);
}

// Standard deviation of noisy/true - 1 over 1e5 samples is the requested relative sigma
// (within 3%); the mean is 0.
TEST(Synthesize, RelativeGaussianStatistics) {
  constexpr std::size_t kN = 100000;
  Noise n;
  n.relative = 0.02;
  const Dataset clean = synthesize(plastic(), random_design(kN), Noise{}, 11);
  const Dataset noisy = synthesize(plastic(), random_design(kN), n, 11);
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double r = noisy.brdf[0][i] / clean.brdf[0][i] - 1.0;
    sum += r, sum2 += r * r;
  }
  const double mean = sum / kN;
  const double sd = std::sqrt(sum2 / kN - mean * mean);
  EXPECT_NEAR(sd, 0.02, 0.02 * 0.03);
  EXPECT_NEAR(mean, 0.0, 5 * 0.02 / std::sqrt(double(kN)));
}

// Additive floor: noisy - true has standard deviation `floor`; photon counting:
// (noisy - true) / sqrt(gain true) is standard normal. Recorded sigmas are noise_sigma().
TEST(Synthesize, FloorAndPhotonStatistics) {
  constexpr std::size_t kN = 100000;
  const Dataset clean = synthesize(plastic(), random_design(kN), Noise{}, 17);
  Noise floor;
  floor.floor = 0.004;
  Noise photon;
  photon.photon_gain = 1e-3;
  photon.record_sigma = true;
  const Dataset a = synthesize(plastic(), random_design(kN), floor, 17);
  const Dataset b = synthesize(plastic(), random_design(kN), photon, 17);
  double sa = 0.0, sb = 0.0;
  for (std::size_t i = 0; i < kN; ++i) {
    const double f = clean.brdf[0][i];
    const double da = a.brdf[0][i] - f;
    const double zb = (b.brdf[0][i] - f) / std::sqrt(1e-3 * f);
    sa += da * da, sb += zb * zb;
    ASSERT_EQ(b.sigma[0][i], noise_sigma(photon, f));
  }
  EXPECT_NEAR(std::sqrt(sa / kN), 0.004, 0.004 * 0.03);
  EXPECT_NEAR(std::sqrt(sb / kN), 1.0, 0.03);
  EXPECT_FALSE(a.has_sigma);
}

// Outliers: about the requested fraction of samples (binomial, 5 sigma); with kMultiply
// exactly those rows are scaled by the factor and the others are untouched; with
// kReplace the values lie in [0, max true value].
TEST(Synthesize, OutliersAsDocumented) {
  constexpr std::size_t kN = 20000;
  const ModelParams p = params_from_assignments(Lobe::kTakagi, {"ks=0.9,0.6,0.3", "kd=0.1"});
  const Dataset clean = synthesize(p, random_design(kN), Noise{}, 23);
  Noise n;
  n.outlier_fraction = 0.1;
  n.outlier_factor = 10.0;
  SynthesisLog log;
  const Dataset d = synthesize(p, random_design(kN), n, 23, &log);
  const double expected = 0.1 * kN, spread = 5.0 * std::sqrt(kN * 0.1 * 0.9);
  EXPECT_NEAR(static_cast<double>(log.outlier_rows.size()), expected, spread);
  std::vector<bool> is_outlier(kN, false);
  for (std::size_t i : log.outlier_rows) is_outlier[i] = true;
  for (std::size_t i = 0; i < kN; ++i) {
    for (int ch = 0; ch < 3; ++ch) {
      const double want = clean.brdf[ch][i] * (is_outlier[i] ? 10.0 : 1.0);
      ASSERT_EQ(d.brdf[ch][i], want) << i;
    }
  }
  n.outlier_mode = OutlierMode::kReplace;
  const Dataset r = synthesize(p, random_design(kN), n, 23, &log);
  for (int ch = 0; ch < 3; ++ch) {
    const double max_true = *std::max_element(clean.brdf[ch].begin(), clean.brdf[ch].end());
    for (std::size_t i : log.outlier_rows) {
      EXPECT_GE(r.brdf[ch][i], 0.0);
      EXPECT_LE(r.brdf[ch][i], max_true);
    }
  }
}

// Recording sigma needs sigma > 0 everywhere: Ohira's lobe is exactly 0 away from the
// mirror direction, so relative-only noise cannot be recorded; a floor fixes it.
TEST(Synthesize, RecordedSigmaMustBePositive) {
  const ModelParams ohira = params_from_assignments(Lobe::kOhira, {"p=0.1", "q=0.3"});
  Noise n;
  n.relative = 0.01;
  n.record_sigma = true;
  try {
    synthesize(ohira, random_design(500), n, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("add a noise floor"), std::string::npos) << e.what();
  }
  n.floor = 1e-4;
  const Dataset d = synthesize(ohira, random_design(500), n, 1);
  EXPECT_TRUE(d.has_sigma);
  for (double s : d.sigma[0]) EXPECT_GT(s, 0.0);
}

// Bad noise settings are refused.
TEST(Synthesize, RefusesBadNoise) {
  const auto refused = [](auto edit) {
    Noise n;
    edit(n);
    EXPECT_THROW(synthesize(plastic(), random_design(10), n, 1), Error);
  };
  refused([](Noise& n) { n.relative = -0.1; });
  refused([](Noise& n) { n.floor = std::nan(""); });
  refused([](Noise& n) { n.outlier_fraction = 1.5; });
  refused([](Noise& n) { n.outlier_factor = 0.0; });
}

// --- The committed datasets ----------------------------------------------------------

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Splits a command line into words the way a POSIX shell does for plain words and
// single-quoted ones (all that manifests contain).
std::vector<std::string> shell_words(const std::string& line) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false, quoted = false;
  for (char c : line) {
    if (quoted) {
      if (c == '\'')
        quoted = false;
      else
        word += c;
    } else if (c == '\'') {
      quoted = in_word = true;
    } else if (c == ' ') {
      if (in_word) words.push_back(word), word.clear(), in_word = false;
    } else {
      word += c, in_word = true;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

std::string shell_quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Every manifest in data/synthetic names the command that made it; running that command
// (the built binary, in an empty directory) reproduces both the samples and the manifest
// byte for byte. regenerate.sh and README.md carry the same commands, the samples read
// back with the recorded count, and the whole directory stays well under 1 MB.
TEST(BundledDatasets, RegenerateByteIdentical) {
  const fs::path data_dir = fs::path(ANISOFIT_SOURCE_DIR) / "data" / "synthetic";
  const std::string script = read_all((data_dir / "regenerate.sh").string());
  const std::string readme = read_all((data_dir / "README.md").string());
  std::string pattern = (fs::temp_directory_path() / "anisofit-synth-XXXXXX").string();
  ASSERT_NE(mkdtemp(pattern.data()), nullptr);
  const fs::path tmp = pattern;
  int manifests = 0;
  std::uintmax_t total_bytes = 0;
  std::set<std::string> models;
  for (const auto& entry : fs::directory_iterator(data_dir)) {
    total_bytes += fs::file_size(entry.path());
    if (entry.path().extension() != ".json") continue;
    ++manifests;
    SCOPED_TRACE(entry.path().string());
    const auto manifest = nlohmann::json::parse(read_all(entry.path().string()));
    const std::string command = manifest.at("command");
    const std::string samples = manifest.at("samples_file");
    models.insert(manifest.at("true_model").at("model").get<std::string>());
    EXPECT_NE(script.find(command.substr(std::string("anisofit ").size())), std::string::npos)
        << "regenerate.sh lacks: " << command;
    EXPECT_NE(readme.find(command), std::string::npos) << "README.md lacks: " << command;

    const fs::path run_dir = tmp / entry.path().stem();
    fs::create_directories(run_dir);
    std::vector<std::string> words = shell_words(command);
    ASSERT_EQ(words.at(0), "anisofit");
    std::string shell =
        "cd " + shell_quoted(run_dir.string()) + " && " + shell_quoted(ANISOFIT_BINARY);
    for (std::size_t k = 1; k < words.size(); ++k) shell += " " + shell_quoted(words[k]);
    shell += " > /dev/null 2> " + shell_quoted((tmp / "stderr.txt").string());
    const int status = std::system(shell.c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << shell << "\n"
        << read_all((tmp / "stderr.txt").string());
    EXPECT_TRUE(read_all((run_dir / samples).string()) == read_all((data_dir / samples).string()))
        << samples << " differs from a fresh run of: " << command;
    EXPECT_TRUE(read_all((run_dir / entry.path().filename()).string()) ==
                read_all(entry.path().string()))
        << "the manifest differs from a fresh run of: " << command;
    const Dataset d = read_samples_csv((data_dir / samples).string());
    EXPECT_EQ(d.size(), manifest.at("sample_count").get<std::size_t>());
  }
  fs::remove_all(tmp);
  EXPECT_GE(manifests, 4);
  EXPECT_EQ(models, (std::set<std::string>{"ohira", "takagi"}));
  EXPECT_LT(total_bytes, 1000000u);
}

}  // namespace
}  // namespace anisofit
