// Score tests of parameters the fit held: the ambient term ka at 0 (an offset the instrument
// did not subtract: a dark level, stray light) and the scratch direction psi at its value.
// Both from one pass over the residuals at the held solution (fit/score_test.h), so a clean
// fit pays for a pass, not for a refit; a refit only where a test finds evidence, to report
// what freeing the parameter gives.
#pragma once

#include <vector>

#include "fit/diagnostics.h"
#include "fit/options.h"
#include "fit/problem.h"
#include "fit/score_test.h"

namespace anisofit {

struct HeldScores {
  bool ka_tested = false, psi_tested = false;
  ScoreTest ka;   // ka of every channel held at 0, df = channels
  ScoreTest psi;  // psi held (takagi, ohira), df = 1; step in radians
};

// The level of both tests: a held parameter is questioned only below this p-value (a
// false alarm on at most 1 in 1000 clean fits where the test's chi-square holds; the
// sandwich's HC1 variance is low at a few tens of residuals, hence a strict level).
inline constexpr double kHeldTestAlpha = 1e-3;

// The tests the fit's options ask for (test_alternatives, or test_held_ka for ka alone): ka
// where it is held (not --free ka), psi where it is held for takagi and ohira. With a robust
// loss the sums are those of the robustified residuals (the score sum psi(r) j, the meat
// sum psi(r)^2 j j^T), the M-estimator's score test to the order of Ceres' curvature
// correction. `internal` are the fit's options in internal units (its gauge), `y` the
// solution under `p`.
HeldScores held_scores(const ResidualData& rd, const Parametrization& p, const FitOptions& internal,
                       const std::vector<double>& y, int threads);

}  // namespace anisofit

namespace anisofit {

// With ka held at 0 and its score test below kHeldTestAlpha: refits with ka free from the
// solution and warns (ka_held_misfits, saying --free ka) when that moves kd or a gauge
// invariant (a/c, b/c, ks c) by more than kOffsetMaterial of its standard errors: an offset
// too small to move any of them is not worth a warning, however significant.
inline constexpr double kOffsetMaterial = 1.0;
void held_ka_test(const FitOptions& options, const HeldScores& scores, const RefitFn& refit,
                  FitResult* result);

}  // namespace anisofit
