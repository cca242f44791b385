// BRDF Explorer export (export/explorer.h): the program behind the shader evaluates to the
// model of brdf/ in any frame, and its GLSL compiles.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "brdf/units.h"
#include "export/explorer.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

ModelParams model(Lobe lobe, int channels) {
  ModelParams m = ModelParams::defaults(lobe);
  m.channels = channels;
  if (lobe == Lobe::kTakagi) {
    m.s1 = 0.1, m.s2 = 0.35, m.s3 = 1.0;
  } else {
    m.s1 = 0.2, m.s2 = 0.05, m.s3 = 1.0;
  }
  m.psi = 25 * kDegToRad;
  m.ks = {0.9, 0.6, 0.3};
  m.kd = {0.05, 0.1, 0.2};
  return m;
}

Vec3<double> random_direction(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double z = u(rng), phi = 2 * kPi * u(rng), s = std::sqrt(1 - z * z);
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// Property: at random light and view directions above the surface, in a randomly turned
// frame (N, X, Y), the program gives the model's BRDF intensity / cos theta_i of the same
// directions in the local frame, for T and O, one channel and RGB, to 1e-12 relative.
TEST(Explorer, ProgramMatchesTheModelInAnyFrame) {
  std::mt19937_64 rng(5);
  for (Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    for (int channels : {1, 3}) {
      const ModelParams m = model(lobe, channels);
      const ShaderProgram p = explorer_program(m);
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(0.7, Vec3<double>(1, 2, 3).normalized()).toRotationMatrix();
      int compared = 0;
      for (int k = 0; k < 2000; ++k) {
        const Vec3<double> l = random_direction(rng), v = random_direction(rng);
        const auto in = intensity(m, l, v);
        const Vec3<double> f =
            p.evaluate(turn * l, turn * v, turn * Vec3<double>::UnitZ(),
                       turn * Vec3<double>::UnitX(), turn * Vec3<double>::UnitY());
        for (int c = 0; c < 3; ++c) {
          const double want = brdf_from_intensity(in[channels == 3 ? c : 0], l.z());
          ASSERT_NEAR(f[c], want, 1e-12 * std::max(1.0, std::fabs(want)))
              << lobe_name(lobe) << " " << channels << " " << k;
        }
        compared += in[0] > m.kd[0] * l.z() * 1.01;  // the lobe contributes
      }
      EXPECT_GT(compared, 100) << "too few samples inside the lobe to test it";
    }
  }
  // Below the horizon the shader returns 0.
  const ShaderProgram p = explorer_program(model(Lobe::kTakagi, 1));
  EXPECT_EQ(p.evaluate({0.1, 0, -0.9}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0})[0], 0.0);
}

// The .brdf file holds the sliders at the model's values and a shader block that
// glslangValidator (Debian's glslang-tools) compiles as a fragment shader once the sliders
// are declared as uniforms, as BRDF Explorer declares them.
TEST(Explorer, FileCompilesWithGlslang) {
  const auto dir = testing::fresh_dir("explorer");
  for (Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    const ModelParams m = model(lobe, 3);
    const std::string file = explorer_brdf_file(m, {"a comment"});
    ASSERT_EQ(file.rfind("analytic\n", 0), 0u);
    EXPECT_NE(file.find("# a comment\n"), std::string::npos);
    EXPECT_NE(file.find("\nfloat psi -90 90 25"), std::string::npos) << file;
    const auto begin = file.find("::begin shader\n"), end = file.find("::end shader");
    ASSERT_NE(begin, std::string::npos);
    ASSERT_NE(end, std::string::npos);
    std::string frag = "#version 410 core\n";
    const ShaderProgram program = explorer_program(m);
    for (const auto& s : program.sliders()) frag += "uniform float " + s.name + ";\n";
    frag += file.substr(begin + 15, end - begin - 15);
    frag +=
        "out vec4 color;\nvoid main() {\n  color = vec4(BRDF(vec3(0.3, 0.1, 0.9), "
        "vec3(-0.2, 0.4, 0.8), vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0)), 1.0);\n}\n";
    const auto path = dir / (std::string(lobe_name(lobe)) + ".frag");
    testing::write_text(path, frag);
    const std::string cmd =
        "glslangValidator -S frag " + path.string() + " > " + (dir / "log.txt").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream log(dir / "log.txt");
    const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    EXPECT_EQ(rc, 0) << "glslangValidator failed (install glslang-tools: scripts/install-deps.sh)\n"
                     << text << "\n"
                     << frag;
  }
}

// The shader computes in 32-bit floats: a model beyond them (ks = 1e300, inside the ranges of
// docs/models.md) is refused naming the term, where 1e+300 was written into a float slider.
TEST(Explorer, AModelBeyondAFloatIsRefusedNamingTheTerm) {
  ModelParams m = model(Lobe::kTakagi, 1);
  m.ks[0] = 1e300;
  const std::string e = testing::error_of([&] { explorer_brdf_file(m, {}); });
  EXPECT_NE(e.find("the top of the shader's slider ks is 4e+300, more than a 32-bit float"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("ks times c (1e+300 x 1) is too large"), std::string::npos) << e;
}

}  // namespace
}  // namespace anisofit
