// The model a scene needs (report/renders.h): on isotropic data the scene's choice is the
// isotropic model; on strongly anisotropic data seen at the paper's figure-10 geometry it
// is model T; on mildly anisotropic data seen head-on, under a light from above, the
// isotropic model's render cannot be told from model T's, the choice is takagi-iso although
// the samples support takagi, and the sentence says why with the numbers. Fits and renders
// are small (two candidates, no folds, 96-pixel renders) to keep the test fast.
#include <gtest/gtest.h>

#include <string>

#include "brdf/params.h"
#include "fit/selection.h"
#include "report/context.h"
#include "report/renders.h"
#include "samples/synthetic.h"

namespace anisofit {
namespace {

struct SceneOutcome {
  std::string selected;  // label of the candidate the samples support
  std::string scene;     // label of the one the scene needs
  std::string sentence;
  double iso_delta_e_p99 = 0.0;
};

SceneOutcome scene_choice(const std::vector<std::string>& truth, const SceneSpec& spec) {
  Design design;
  design.kind = DesignKind::kRandom;
  design.count = 1500;
  design.grazing = 100;
  Noise noise;
  noise.relative = 0.01;
  const Dataset data = synthesize(params_from_assignments(Lobe::kTakagi, truth), design, noise, 11);
  CompareOptions compare;
  compare.folds = 0;
  compare.with_psi_free = false;
  compare.members = {FamilyMember::kTakagiIso, FamilyMember::kTakagi};
  const Selection sel = compare_models(data, compare);
  ReportInput in;
  in.data = &data;
  in.selection = &sel;
  in.data_path = "synthetic";
  const report::Context ctx(in);
  ReportOptions options;
  options.render_size = 96;
  options.render_samples = 1;
  options.scene = spec;
  const report::RenderSet r = report::make_renders(ctx, options, nullptr);
  SceneOutcome out;
  out.selected = sel.candidates[sel.selected].label;
  out.scene = sel.candidates[r.choice.chosen].label;
  out.sentence = r.choice.sentence;
  for (const report::SceneRow& row : r.choice.rows) {
    if (sel.candidates[row.candidate].label == "takagi-iso")
      out.iso_delta_e_p99 = row.difference.delta_e_p99;
  }
  return out;
}

TEST(SceneModel, IsotropicDataNeedTheIsotropicModel) {
  const SceneOutcome o = scene_choice({"a=0.2", "b=0.2", "c=1", "ks=0.4", "kd=0.1"}, SceneSpec{});
  EXPECT_EQ(o.selected, "takagi-iso");
  EXPECT_EQ(o.scene, "takagi-iso") << o.sentence;
}

TEST(SceneModel, StrongAnisotropyAtFigureTenNeedsModelT) {
  const SceneOutcome o =
      scene_choice({"a=0.05", "b=0.25", "c=1", "ks=0.9", "kd=0.02"}, SceneSpec{});
  EXPECT_EQ(o.selected, "takagi");
  EXPECT_EQ(o.scene, "takagi") << o.sentence;
  EXPECT_GT(o.iso_delta_e_p99, report::kSceneDeltaE);
  EXPECT_NE(o.sentence.find("takagi-iso"), std::string::npos) << o.sentence;
}

TEST(SceneModel, MildAnisotropySeenHeadOnNeedsOnlyTheIsotropicModel) {
  SceneSpec head_on;
  head_on.kind = SceneKind::kDisk;
  head_on.light_theta = 0.0, head_on.light_phi = 0.0;
  head_on.view_theta = 0.0, head_on.view_phi = 0.0;
  const SceneOutcome o = scene_choice({"a=0.3", "b=0.33", "c=1", "ks=0.3", "kd=0.2"}, head_on);
  EXPECT_EQ(o.selected, "takagi");
  EXPECT_EQ(o.scene, "takagi-iso") << o.sentence;
  EXPECT_LE(o.iso_delta_e_p99, report::kSceneDeltaE);
  // The report says why, with the number it decided on.
  EXPECT_NE(o.sentence.find("cannot be told from takagi"), std::string::npos) << o.sentence;
  EXPECT_NE(o.sentence.find("CIEDE2000"), std::string::npos) << o.sentence;
}

}  // namespace
}  // namespace anisofit
