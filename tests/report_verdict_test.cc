// The selection rule as a pure function (fit/selection.h, select_candidate) and its words
// (report/verdict.h, selection_reason), on candidates made by hand: no fit is run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/warning.h"
#include "fit/selection.h"
#include "report/verdict.h"

namespace anisofit {
namespace {

Candidate candidate(FamilyMember m, bool psi, int n_free, double bic, double heldout = NAN,
                    double stderr_ = 0.0) {
  Candidate c;
  c.label = candidate_label(m, psi);
  c.options.model = m;
  c.options.free_psi = psi;
  c.fit.model = m;
  c.fit.n_free = n_free;
  c.fit.bic = bic;
  c.heldout_rmse = heldout;
  c.heldout_stderr = stderr_;
  return c;
}

Selection selection(std::vector<Candidate> candidates) {
  Selection s;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) lowest = std::min(lowest, c.fit.bic);
  for (Candidate& c : candidates) c.delta_bic = c.fit.bic - lowest;
  s.candidates = std::move(candidates);
  s.verdict = select_candidate(s.candidates);
  s.selected = s.verdict.selected;
  return s;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Property: the lowest BIC wins, weighed against the best simpler candidate, and the words say
// what the winner says of the surface with the BIC difference.
TEST(SelectionVerdict, TheLowestBicWinsAndIsWeighedAgainstTheBestSimpler) {
  const Selection s = selection({candidate(FamilyMember::kLambert, false, 1, 500.0),
                                 candidate(FamilyMember::kTakagiIso, false, 4, 300.0),
                                 candidate(FamilyMember::kTakagi, false, 5, 100.0),
                                 candidate(FamilyMember::kOhira, false, 5, 180.0)});
  EXPECT_EQ(s.verdict.kind, SelectionVerdict::Kind::kSelected);
  EXPECT_EQ(s.verdict.selected, 2);
  EXPECT_EQ(s.verdict.simpler, 1);  // takagi-iso's BIC is below lambert's
  EXPECT_EQ(s.verdict.rival, 3);
  EXPECT_EQ(s.verdict.richer, -1);
  const std::string r = report::selection_reason(s);
  EXPECT_TRUE(has(r, "anisotropy supported, as microfacet ellipsoid (takagi)")) << r;
  EXPECT_TRUE(has(r, "BIC +200 for takagi-iso")) << r;
  EXPECT_TRUE(has(r, "BIC +80 for ohira")) << r;
}

// Property: a simpler candidate within kBicIndifference of the lowest BIC is preferred, and the
// words say the richer one's advantage is not positive evidence.
TEST(SelectionVerdict, ASimplerCandidateWithinTheIndifferenceIsPreferred) {
  const Selection s = selection({candidate(FamilyMember::kLambert, false, 1, 500.0),
                                 candidate(FamilyMember::kTakagiIso, false, 4, 101.5),
                                 candidate(FamilyMember::kTakagi, false, 5, 100.0)});
  EXPECT_EQ(s.verdict.selected, 1);
  EXPECT_EQ(s.verdict.richer, 2);
  const std::string r = report::selection_reason(s);
  EXPECT_TRUE(has(r, "the isotropic model suffices")) << r;
  EXPECT_TRUE(has(r, "(within 2: not positive evidence for the extra parameters)")) << r;
}

// Property: a rank-deficient candidate is never selected, however low its BIC, and is named
// as not considered.
TEST(SelectionVerdict, ARankDeficientCandidateIsNotConsidered) {
  std::vector<Candidate> c = {candidate(FamilyMember::kLambert, false, 1, 500.0),
                              candidate(FamilyMember::kTakagi, false, 5, 10.0)};
  c[1].fit.rank_deficient = true;
  const Selection s = selection(c);
  EXPECT_EQ(s.verdict.selected, 0);
  EXPECT_EQ(s.verdict.rank_deficient, std::vector<int>{1});
  const std::string r = report::selection_reason(s);
  EXPECT_TRUE(has(r, "a diffuse surface suffices")) << r;
  EXPECT_TRUE(has(r, "not considered, as the design cannot identify their parameters: takagi"))
      << r;
}

// Property: when every candidate is rank deficient nothing is selected, the index shows the
// lowest BIC, and the words say to measure more geometries.
TEST(SelectionVerdict, NothingIdentifiableSelectsNothing) {
  std::vector<Candidate> c = {candidate(FamilyMember::kTakagiIso, false, 4, 50.0),
                              candidate(FamilyMember::kTakagi, false, 5, 40.0)};
  c[0].fit.rank_deficient = c[1].fit.rank_deficient = true;
  const Selection s = selection(c);
  EXPECT_EQ(s.verdict.kind, SelectionVerdict::Kind::kNoneIdentifiable);
  EXPECT_EQ(s.verdict.selected, 1);
  EXPECT_EQ(report::selection_reason(s),
            "no model is selected: the design cannot identify the parameters of any candidate "
            "(takagi-iso, takagi are all rank deficient); measure more geometries");
}

// Property: a held-out error lower than the selected one's by more than twice the standard
// error of the difference is named; one within it is not.
TEST(SelectionVerdict, AHeldOutErrorThatDisagreesIsNamed) {
  const Selection s = selection({candidate(FamilyMember::kLambert, false, 1, 500.0, 0.10, 0.01),
                                 candidate(FamilyMember::kTakagi, false, 5, 100.0, 0.20, 0.01)});
  EXPECT_EQ(s.verdict.lower_heldout, 0);
  EXPECT_TRUE(
      has(report::selection_reason(s), "note: lambert has a lower held-out RMSE (0.1 vs 0.2)"));
  const Selection close =
      selection({candidate(FamilyMember::kLambert, false, 1, 500.0, 0.19, 0.01),
                 candidate(FamilyMember::kTakagi, false, 5, 100.0, 0.20, 0.01)});
  EXPECT_EQ(close.verdict.lower_heldout, -1);
}

// Property: when the supported candidate carries the no-signal warning nothing is selected,
// and the words name the parameters at 0.
TEST(SelectionVerdict, NoSignalSelectsNothing) {
  std::vector<Candidate> c = {candidate(FamilyMember::kLambert, false, 1, 10.0)};
  c[0].fit.warnings.push_back(
      Warning(WarningCode::kNoSignal, {{"parameters", std::vector<std::string>{"kd"}}}));
  const Selection s = selection(c);
  EXPECT_EQ(s.verdict.kind, SelectionVerdict::Kind::kNoSignal);
  const std::string r = report::selection_reason(s);
  EXPECT_TRUE(has(r, "no model is selected: the data hold no signal")) << r;
  EXPECT_TRUE(has(r, "(kd at 0)")) << r;
}

}  // namespace
}  // namespace anisofit
