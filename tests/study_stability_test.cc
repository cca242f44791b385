// The pieces of the stability study (study/): the conditions grid, the methods, the starts
// and the verdict on one fit, in process and without fitting. The full map runs through the
// command line in fit_stability_test.cc. Properties checked:
//   - every condition and method can be chosen by name on the command line (names unique,
//     non-empty, free of the ';' that separates them) and every condition says what it is;
//   - the reference condition "clean" is the reference surface of the fitting tests;
//   - a condition's data are a function of its seed, never empty, and hold only the samples
//     it keeps;
//   - a start names psi only when psi is free (a held psi given as a start would be the
//     value the fit keeps), in the fitted member's names and order;
//   - compare applies everywhere but where the gauge is broken on purpose;
//   - the verdict: right within tolerance, "within errors" only for a miss the fit's own
//     standard errors cover (or could not state), warned or silent otherwise by whether the
//     fit warned; psi compared modulo 180 and only when identifiable; data made by another
//     model without ks and without error bars.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/angles.h"
#include "fit_test_util.h"
#include "study/stability_conditions.h"
#include "study/stability_verdict.h"

namespace anisofit::study {
namespace {

const Condition& named(const std::vector<Condition>& all, const std::string& name) {
  for (const Condition& c : all) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no condition '" << name << "'";
  return all.front();
}

TEST(StabilityGrid, NamesCanBeChosenOnTheCommandLine) {
  std::set<std::string> seen;
  for (const Condition& c : conditions()) {
    EXPECT_FALSE(c.name.empty());
    EXPECT_EQ(c.name.find(';'), std::string::npos) << c.name;
    EXPECT_TRUE(seen.insert(c.name).second) << "two conditions named '" << c.name << "'";
    EXPECT_FALSE(c.what.empty()) << c.name;
  }
  seen.clear();
  for (const Method& m : methods()) {
    EXPECT_FALSE(m.name.empty());
    EXPECT_EQ(m.name.find(';'), std::string::npos) << m.name;
    EXPECT_TRUE(seen.insert(m.name).second) << "two methods named '" << m.name << "'";
  }
  EXPECT_EQ(methods().front().name, "default");
}

TEST(StabilityGrid, CleanIsTheReferenceSurfaceOfTheFittingTests) {
  const std::vector<Condition> all = conditions();
  const Condition& clean = all.front();
  EXPECT_EQ(clean.name, "clean");
  const ModelParams want = testing::reference_truth();
  EXPECT_EQ(clean.truth.kind, TruthKind::kModel);
  EXPECT_EQ(clean.fitted, FamilyMember::kTakagi);
  EXPECT_EQ(clean.truth.model.lobe, want.lobe);
  EXPECT_EQ(clean.truth.model.s1, want.s1);
  EXPECT_EQ(clean.truth.model.s2, want.s2);
  EXPECT_EQ(clean.truth.model.s3, want.s3);
  EXPECT_EQ(clean.truth.model.ks[0], want.ks[0]);
  EXPECT_EQ(clean.truth.model.kd[0], want.kd[0]);
  EXPECT_EQ(clean.truth.model.psi, want.psi);
  EXPECT_EQ(clean.design.kind, DesignKind::kRandom);
  EXPECT_EQ(clean.design.count, 2000u);
  EXPECT_FALSE(clean.keep);
}

TEST(StabilityGrid, DataAreAFunctionOfTheSeedAndKeepWhatTheConditionKeeps) {
  for (const Condition& c : conditions()) {
    const Dataset a = make_data(c, 1), again = make_data(c, 1), other = make_data(c, 2);
    ASSERT_FALSE(a.empty()) << c.name;
    ASSERT_EQ(a.size(), again.size()) << c.name;
    EXPECT_EQ(a.brdf[0], again.brdf[0]) << c.name;
    EXPECT_EQ(a.theta_i, again.theta_i) << c.name;
    EXPECT_NE(a.brdf[0], other.brdf[0]) << c.name;
    if (c.keep) {
      for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(c.keep(a, i)) << c.name << " " << i;
    }
  }
}

TEST(StabilityGrid, StartsNamePsiOnlyWhenItIsFree) {
  for (const Condition& c : conditions()) {
    const bool ohira = c.fitted == FamilyMember::kOhira;
    const std::string s1 = ohira ? "p" : "a", s2 = ohira ? "q" : "b";
    const auto held = start_values(c, false), free = start_values(c, true);
    EXPECT_EQ(held.count("psi"), 0u) << c.name;
    EXPECT_EQ(free.count("psi"), 1u) << c.name;
    for (const auto* init : {&held, &free}) {
      ASSERT_EQ(init->count(s1), 1u) << c.name;
      ASSERT_EQ(init->count(s2), 1u) << c.name;
      EXPECT_EQ(init->count("ks"), 1u) << c.name;
      EXPECT_EQ(init->count("kd"), 1u) << c.name;
      if (!ohira) {
        EXPECT_LE(init->at(s1)[0], init->at(s2)[0]) << c.name << ": T has a <= b";
      }
    }
    if (c.start == Start::kAtBound) {
      EXPECT_EQ(held.at("ks")[0], 0.0) << c.name;
      EXPECT_EQ(held.at("kd")[0], 0.0) << c.name;
    }
  }
}

TEST(StabilityGrid, CompareAppliesWhereverTheGaugeIsKept) {
  const std::vector<Method> all = methods();
  for (const Condition& c : conditions()) {
    for (const Method& m : all) {
      EXPECT_EQ(applies(c, m), !(m.compare && c.free_everything)) << c.name << ", " << m.name;
    }
  }
  EXPECT_FALSE(applies(named(conditions(), "a,b,c,ks free"), all.back()));
  EXPECT_TRUE(all.back().compare);
}

// ---- The verdict -------------------------------------------------------------------------

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The clean truth, its quantities and a fit that reports exactly them with small errors.
Truth clean_truth() { return conditions().front().truth; }

FitResult fit_reporting(double a_c, double b_c, double ks_c, double psi_deg, double se,
                        double psi_se) {
  FitResult r;
  r.invariants = {{"a/c", {a_c}}, {"b/c", {b_c}}, {"ks*c", {ks_c}}};
  r.invariant_stderrs = {{"a/c", {se}}, {"b/c", {se}}, {"ks*c", {se}}};
  r.values = {{"psi", {psi_deg}}};
  if (!std::isnan(psi_se)) r.stderrs = {{"psi", {psi_se}}};
  return r;
}

TEST(StabilityVerdict, TheTruthWithinToleranceIsRight) {
  const TruthInvariants t = truth_invariants(clean_truth(), FamilyMember::kTakagi);
  EXPECT_TRUE(t.psi_matters);  // b/a = 5
  EXPECT_EQ(judge(t, fit_reporting(0.05, 0.25, 0.5, 0.0, 1e-4, kNaN)).outcome, Outcome::kRight);
  // 4 % off everywhere and psi 1.5 deg off: within the 5 % and 2 deg tolerances.
  EXPECT_EQ(judge(t, fit_reporting(0.052, 0.24, 0.52, 1.5, 1e-4, kNaN)).outcome, Outcome::kRight);
  // psi is a direction: 179 deg is 1 deg from 0.
  EXPECT_EQ(judge(t, fit_reporting(0.05, 0.25, 0.5, 179.0, 1e-4, kNaN)).outcome, Outcome::kRight);
  EXPECT_DOUBLE_EQ(psi_miss_deg(179.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(psi_miss_deg(-95.0, 90.0), 5.0);
}

TEST(StabilityVerdict, AMissIsHonestOnlyWhenItsOwnErrorsCoverIt) {
  const TruthInvariants t = truth_invariants(clean_truth(), FamilyMember::kTakagi);
  // a/c 20 % off (0.01) with a standard error of 0.003: within 4 of them.
  EXPECT_EQ(judge(t, fit_reporting(0.06, 0.25, 0.5, 0.0, 0.003, kNaN)).outcome,
            Outcome::kWithinErrors);
  // An unknown error says how little the fit knows.
  EXPECT_EQ(judge(t, fit_reporting(0.06, 0.25, 0.5, 0.0, kNaN, kNaN)).outcome,
            Outcome::kWithinErrors);
  // The same miss with an error of 0.001 is a claim the fit cannot back: silent, or warned
  // when the fit carries a warning.
  FitResult wrong = fit_reporting(0.06, 0.25, 0.5, 0.0, 0.001, kNaN);
  EXPECT_EQ(judge(t, wrong).outcome, Outcome::kSilent);
  wrong.warnings.push_back(Warning(WarningCode::kNotConverged));
  EXPECT_EQ(judge(t, wrong).outcome, Outcome::kWarned);
  // A fit without the truth's quantities at all (another member) misses them.
  FitResult lambert;
  EXPECT_EQ(judge(t, lambert).outcome, Outcome::kSilent);
}

TEST(StabilityVerdict, AHeldPsiHasNoErrorToCoverItsMiss) {
  const TruthInvariants t = truth_invariants(clean_truth(), FamilyMember::kTakagi);
  EXPECT_EQ(judge(t, fit_reporting(0.05, 0.25, 0.5, 10.0, 1e-4, kNaN)).outcome, Outcome::kSilent);
  EXPECT_EQ(judge(t, fit_reporting(0.05, 0.25, 0.5, 10.0, 1e-4, 5.0)).outcome,
            Outcome::kWithinErrors);
  EXPECT_EQ(judge(t, fit_reporting(0.05, 0.25, 0.5, 10.0, 1e-4, 1.0)).outcome, Outcome::kSilent);
}

TEST(StabilityVerdict, PsiIsNotComparedWhenTheLobeIsNearlyRound) {
  const TruthInvariants t =
      truth_invariants(named(conditions(), "near-isotropic").truth, FamilyMember::kTakagi);
  EXPECT_FALSE(t.psi_matters);
  EXPECT_EQ(judge(t, fit_reporting(0.1, 0.105, 0.5, 80.0, 1e-4, kNaN)).outcome, Outcome::kRight);
}

TEST(StabilityVerdict, DataOfAnotherModelAreJudgedOnTheShapeAlone) {
  const TruthInvariants t =
      truth_invariants(named(conditions(), "Ward data").truth, FamilyMember::kTakagi);
  EXPECT_TRUE(t.mismatch);
  EXPECT_EQ(t.tolerance, kMismatchTolerance);
  const double a_c = t.values.at("a/c"), b_c = t.values.at("b/c");
  // ks has no counterpart in Ward's model: any ks*c is right.
  EXPECT_EQ(judge(t, fit_reporting(a_c, b_c, 123.0, t.psi_deg, 1e-4, kNaN)).outcome,
            Outcome::kRight);
  // A miss of the shape is never covered by error bars: they assume the model.
  EXPECT_EQ(judge(t, fit_reporting(2 * a_c, b_c, 0.5, t.psi_deg, 1.0, 1.0)).outcome,
            Outcome::kSilent);
}

}  // namespace
}  // namespace anisofit::study
