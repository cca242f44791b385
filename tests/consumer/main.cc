// A program outside the project, built against the installed library (find_package(anisofit)):
// it evaluates a model T lobe, synthesises samples of a known model T, writes them as a CSV
// file and reads them back, fits model T to them and checks that the fit finds the truth.
// Usage: consumer SAMPLES.csv (the file it writes). Prints its findings and, last,
// "anisofit consumer: ok"; exits 1 when a check fails, 2 on an Error.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "brdf/frame.h"
#include "brdf/params.h"
#include "brdf/takagi.h"
#include "core/error.h"
#include "fit/options.h"
#include "fit/result.h"
#include "fit/solver.h"
#include "io/csv.h"
#include "io/fit_json.h"
#include "io/formats.h"
#include "samples/dataset.h"
#include "samples/synthetic.h"

namespace {

bool check(bool ok, const char* what) {
  if (!ok) std::printf("check failed: %s\n", what);
  return ok;
}

int run(const std::string& samples_path) {
  bool ok = true;

  // Model T's lobe at the normal half vector is the chord 2c.
  const anisofit::TakagiLobe<double> lobe(0.05, 0.25, 1.0, 0.0);
  const anisofit::Vec3<double> n(0.0, 0.0, 1.0);
  const double peak = lobe.value(n, n, n);
  std::printf("takagi lobe at the normal: %.6g\n", peak);
  ok &= check(peak == 2.0, "the lobe at the normal is 2c");

  // Samples of a known model T, through a CSV file and back.
  anisofit::ModelParams truth = anisofit::ModelParams::defaults(anisofit::Lobe::kTakagi);
  truth.s1 = 0.05, truth.s2 = 0.25, truth.s3 = 1.0, truth.ks[0] = 0.5, truth.kd[0] = 0.1;
  anisofit::Design design;
  design.kind = anisofit::DesignKind::kRandom;
  design.count = 2000;
  anisofit::Noise noise;
  noise.relative = 0.01;
  const anisofit::Dataset made = anisofit::synthesize(truth, design, noise, 1);
  anisofit::write_samples_csv(samples_path, made);
  const anisofit::Dataset data = anisofit::read_dataset(samples_path, anisofit::ReadOptions{});
  std::printf("samples read back: %zu\n", data.size());
  ok &= check(data.size() == made.size(), "every sample is read back");

  anisofit::FitOptions options;
  options.model = anisofit::FamilyMember::kTakagi;
  options.threads = 1;
  options.test_alternatives = false;
  const anisofit::FitResult fit = anisofit::fit(data, options);
  const anisofit::ModelParams& p = fit.params;
  std::printf("fitted %s: a/c %.3f, b/c %.3f, ks*c %.3f, kd %.3f\n",
              anisofit::fit_result_json(fit)["model"].get<std::string>().c_str(), p.s1 / p.s3,
              p.s2 / p.s3, p.ks[0] * p.s3, p.kd[0]);
  auto near = [](double x, double t) { return std::fabs(x / t - 1.0) < 0.05; };
  ok &= check(near(p.s1 / p.s3, 0.05), "a/c within 5 % of 0.05");
  ok &= check(near(p.s2 / p.s3, 0.25), "b/c within 5 % of 0.25");
  ok &= check(near(p.ks[0] * p.s3, 0.5), "ks*c within 5 % of 0.5");
  ok &= check(std::fabs(p.kd[0] - 0.1) < 0.01, "kd within 0.01 of 0.1");
  if (!ok) return 1;
  std::printf("anisofit consumer: ok\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer SAMPLES.csv\n");
    return 2;
  }
  try {
    return run(argv[1]);
  } catch (const anisofit::Error& e) {
    std::fprintf(stderr, "consumer: error: %s\n", e.what());
    return 2;
  }
}
