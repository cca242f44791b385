// anisofit export --to mitsuba|pbrt and tabulate --utia FILE.exr on the command line.
#include <gtest/gtest.h>

#include "tests/cli_test_util.h"

namespace anisofit::testing {
namespace {

// A fit exported for each renderer: the file is written, the error table printed; an unknown
// renderer is a usage error (status 2) and writes nothing.
TEST_F(Cli, ExportWritesRendererMaterialsWithTheirErrors) {
  make_samples("s.csv");
  ASSERT_EQ(run({"fit", "s.csv", "--model", "takagi", "--json", "fit.json"}).exit_code, 0);
  for (const std::string to : {"mitsuba", "pbrt"}) {
    const CommandResult r = run({"export", "fit.json", "--to", to, "--out", "m." + to});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(work() / ("m." + to)));
    EXPECT_NE(r.out.find("grazing_same_side"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("relative RMS"), std::string::npos) << r.out;
  }
  const CommandResult bad = run({"export", "fit.json", "--to", "blender", "--out", "m.x"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(work() / "m.x"));
}

// tabulate --utia takes both forms of the table at once, by extension.
TEST_F(Cli, TabulateWritesTheUtiaImageAndBin) {
  const CommandResult r = run(
      {"tabulate", "--model", "takagi", "--param", "a=0.1", "--utia", "t.exr", "--utia", "t.bin"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("OpenEXR image"), std::string::npos) << r.out;
  EXPECT_EQ(fs::file_size(work() / "t.bin"), 248832u * 8u);
  const CommandResult f = run({"fit", "t.exr", "--model", "takagi", "--json", "-"});
  EXPECT_EQ(f.exit_code, 0) << f.err;
}

}  // namespace
}  // namespace anisofit::testing
