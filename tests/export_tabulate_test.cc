// Tabulation (export/tabulate.h) read back by the readers and fitted: the model is recovered.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "export/fitted_model.h"
#include "export/tabulate.h"
#include "fit/solver.h"
#include "io/formats.h"
#include "tests/fit_test_util.h"
#include "tests/io_format_test_util.h"

namespace anisofit {
namespace {

using testing::error_of;
using testing::fresh_dir;
using testing::invariant_errors;

ModelParams brushed_truth(double b) {
  ModelParams t = ModelParams::defaults(Lobe::kTakagi);
  t.channels = 3;
  t.s1 = 0.12, t.s2 = b, t.s3 = 1.0;
  t.psi = 20 * kDegToRad;
  t.ks = {0.9, 0.7, 0.5};
  t.kd = {0.05, 0.1, 0.2};
  return t;
}

// Property: a model T tabulated on the UTIA grid, read back and fitted with psi free, gives
// back its gauge-invariant quantities and psi (the grid holds the table exactly, in float64).
TEST(Tabulate, UtiaGridRecoversTheModel) {
  const auto dir = fresh_dir("tab");
  const ModelParams truth = brushed_truth(0.45);
  tabulate_utia((dir / "t.bin").string(), truth);
  const Dataset d = read_dataset((dir / "t.bin").string(), {});
  ASSERT_EQ(d.size(), 288u * 288u);
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  o.free_psi = true;
  const FitResult r = fit(d, o);
  const auto e = invariant_errors(r.params, truth);
  EXPECT_LT(e.max_shape(), 1e-6) << r.termination;
  EXPECT_LT(e.psi_deg, 1e-4);
}

// Property: the same table as an OpenEXR image (float: values rounded to 24 bits, a relative
// 6e-8) reads back to the .bin's samples within float rounding and is recovered as well, to
// what float storage allows.
TEST(Tabulate, UtiaImageRecoversTheModel) {
  const auto dir = fresh_dir("tab");
  const ModelParams truth = brushed_truth(0.45);
  tabulate_utia((dir / "t.exr").string(), truth);
  tabulate_utia((dir / "t.bin").string(), truth);
  const Dataset e = read_dataset((dir / "t.exr").string(), {});
  const Dataset b = read_dataset((dir / "t.bin").string(), {});
  ASSERT_EQ(e.size(), b.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    ASSERT_EQ(e.theta_i[i], b.theta_i[i]);
    ASSERT_EQ(e.phi_o[i], b.phi_o[i]);
    ASSERT_NEAR(e.brdf[1][i], b.brdf[1][i], 1e-7 * std::fabs(b.brdf[1][i]) + 1e-300);
  }
  FitOptions o;
  o.model = FamilyMember::kTakagi;
  o.free_psi = true;
  const FitResult r = fit(e, o);
  const auto err = invariant_errors(r.params, truth);
  EXPECT_LT(err.max_shape(), 1e-5) << r.termination;
  EXPECT_LT(err.psi_deg, 1e-3);
}

// Property: the isotropic limit (a = b) tabulated on the MERL grid (90 x 90 x 180, every 7th
// cell read) is recovered by takagi-iso; the file is read as isotropic.
TEST(Tabulate, MerlGridRecoversTheIsotropicLimit) {
  const auto dir = fresh_dir("tab");
  ModelParams truth = brushed_truth(0.12);
  truth.psi = 0;
  tabulate_merl((dir / "t.binary").string(), truth);
  EXPECT_EQ(std::filesystem::file_size(dir / "t.binary"), 12u + 3u * 90 * 90 * 180 * 8);
  ReadOptions ro;
  ro.domain.subsample = 7;
  ro.domain.max_theta_deg = 85;
  ReadReport rep;
  const Dataset d = read_dataset((dir / "t.binary").string(), ro, &rep);
  EXPECT_TRUE(d.isotropic);
  EXPECT_GT(d.size(), 50000u);
  FitOptions o;
  o.model = FamilyMember::kTakagiIso;
  const FitResult r = fit(d, o);
  const auto e = invariant_errors(r.params, truth);
  EXPECT_LT(e.max_shape(), 1e-6) << r.termination << " " << rep.domain;
}

// A fit file's model is what tabulate uses: params by name, psi in degrees, RGB arrays.
TEST(Tabulate, ReadsTheModelOfAFitFile) {
  const auto dir = fresh_dir("tab");
  testing::write_text(dir / "f.json",
                      R"({"model": "takagi", "params": {"a": 0.1, "b": 0.3, "c": 1, "psi": 30,
                          "ks": [0.9, 0.8, 0.7], "kd": 0.05, "ka": 0}})");
  const FittedModel m = read_fitted_model((dir / "f.json").string());
  EXPECT_EQ(m.member, FamilyMember::kTakagi);
  EXPECT_EQ(m.params.channels, 3);
  EXPECT_DOUBLE_EQ(m.params.psi, 30 * kDegToRad);
  EXPECT_EQ(m.params.ks[2], 0.7);
  EXPECT_EQ(m.params.kd[1], 0.05);
  testing::write_text(dir / "n.json", R"({"model": "takagi", "params": {"a": null}})");
  EXPECT_NE(error_of([&] { read_fitted_model((dir / "n.json").string()); }).find("params.a"),
            std::string::npos);
  testing::write_text(dir / "x.json", R"({"params": {}})");
  EXPECT_NE(error_of([&] { read_fitted_model((dir / "x.json").string()); }).find("no \"model\""),
            std::string::npos);
}

// A fit file lacking a parameter its model needs is refused naming it, not completed with
// the table's default (a = 0.1 was silently taken); takagi-iso's b is its a; ka, held at 0
// by a fit unless freed, may be left out.
TEST(Tabulate, AFitFileLackingAParameterIsRefusedNamingIt) {
  const auto dir = fresh_dir("tab");
  testing::write_text(dir / "a.json", R"({"model": "takagi", "params": {"b": 0.3, "c": 1,
                          "psi": 0, "ks": 1, "kd": 0.1}})");
  const std::string a = error_of([&] { read_fitted_model((dir / "a.json").string()); });
  EXPECT_NE(a.find("params.a is missing: takagi needs it"), std::string::npos) << a;
  testing::write_text(dir / "psi.json", R"({"model": "ohira", "params": {"p": 0.1, "q": 0.3,
                          "r": 1, "ks": 1, "kd": 0.1}})");
  const std::string psi = error_of([&] { read_fitted_model((dir / "psi.json").string()); });
  EXPECT_NE(psi.find("params.psi is missing: ohira needs it"), std::string::npos) << psi;
  testing::write_text(dir / "l.json", R"({"model": "lambert", "params": {"ka": 0.1}})");
  const std::string kd = error_of([&] { read_fitted_model((dir / "l.json").string()); });
  EXPECT_NE(kd.find("params.kd is missing: lambert needs it"), std::string::npos) << kd;
  // What a fit writes is enough: takagi-iso gives a, c, ks, kd, and its b is a.
  testing::write_text(dir / "iso.json", R"({"model": "takagi-iso", "params": {"a": 0.2,
                          "c": 1, "ks": 1, "kd": 0.1}})");
  const FittedModel iso = read_fitted_model((dir / "iso.json").string());
  EXPECT_EQ(iso.params.s2, 0.2);
  EXPECT_EQ(iso.params.ka[0], 0.0);
  testing::write_text(dir / "iso_b.json", R"({"model": "takagi-iso", "params": {"a": 0.2,
                          "b": 0.3, "c": 1, "ks": 1, "kd": 0.1}})");
  const std::string b = error_of([&] { read_fitted_model((dir / "iso_b.json").string()); });
  EXPECT_NE(b.find("takagi-iso has b = a"), std::string::npos) << b;
}

// A fit file that cannot be one is an Error (the user's), never another exception: a
// directory, a number beyond a double, lists of different lengths, keys of the wrong type.
TEST(Tabulate, AFileThatIsNoFitFileIsAnError) {
  const auto dir = fresh_dir("tab");
  std::filesystem::create_directories(dir / "d.json");
  const std::string d = error_of([&] { read_fitted_model((dir / "d.json").string()); });
  EXPECT_NE(d.find("is a directory, not a fit file"), std::string::npos) << d;
  testing::write_text(dir / "n.json", std::string(400, '9'));
  const std::string n = error_of([&] { read_fitted_model((dir / "n.json").string()); });
  EXPECT_NE(n.find("holds a number too large for a double"), std::string::npos) << n;
  EXPECT_LT(n.size(), 200u) << n;
  testing::write_text(dir / "e.json", R"({"model": "takagi", "params": {"a": 1e400}})");
  const std::string e = error_of([&] { read_fitted_model((dir / "e.json").string()); });
  EXPECT_NE(e.find("'1e400'"), std::string::npos) << e;
  testing::write_text(dir / "k.json", R"({"model": "takagi", "params": {"a": 0.1, "b": 0.3,
                          "c": 1, "psi": 0, "ks": [1, 1, 1], "kd": [0.1, 0.1]}})");
  const std::string k = error_of([&] { read_fitted_model((dir / "k.json").string()); });
  EXPECT_NE(k.find("params.ks has 3 values and params.kd 2"), std::string::npos) << k;
  testing::write_text(dir / "m.json", R"({"models": [5], "selected_index": 0})");
  const std::string m = error_of([&] { read_fitted_model((dir / "m.json").string()); });
  EXPECT_NE(m.find("models[0], the selected candidate, is not an object"), std::string::npos) << m;
  // A comparison that selected nothing has no model to export.
  testing::write_text(dir / "r.json", R"({"models": [{"label": "lambert", "model": "lambert",
      "params": {"kd": 0}}], "selected_index": 0, "selected_model": null,
      "reason": "no model is selected: the data hold no signal any model can fit"})");
  const std::string r = error_of([&] { read_fitted_model((dir / "r.json").string()); });
  EXPECT_NE(r.find("the comparison selected no model (the data hold no signal"), std::string::npos)
      << r;
}

// A value the table's format cannot hold is refused naming the model's term, with nothing
// written: ks = 1e300 (ks c within the range of docs/models.md) gives a BRDF beyond a 32-bit
// float in the .exr and beyond a double times the MERL scale near grazing; the .bin holds it.
TEST(Tabulate, AValueTheFormatCannotHoldIsRefusedNamingTheTerm) {
  const auto dir = fresh_dir("tab");
  ModelParams big = ModelParams::defaults(Lobe::kTakagi);
  big.ks[0] = 1e300;
  const std::string merl = error_of([&] { tabulate_merl((dir / "t.binary").string(), big); });
  EXPECT_NE(merl.find("more than the MERL binary"), std::string::npos) << merl;
  EXPECT_NE(merl.find("ks times c (1e+300 x 1) is too large"), std::string::npos) << merl;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.binary"));
  const std::string exr = error_of([&] { tabulate_utia((dir / "t.exr").string(), big); });
  EXPECT_NE(exr.find("32-bit float"), std::string::npos) << exr;
  EXPECT_NE(exr.find("ks times c (1e+300 x 1) is too large"), std::string::npos) << exr;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.exr"));
  tabulate_utia((dir / "t.bin").string(), big);
  EXPECT_TRUE(std::filesystem::exists(dir / "t.bin"));
}

}  // namespace
}  // namespace anisofit
