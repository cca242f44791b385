// Points where a test makes a run receive a signal at a known step, so that a test of what a
// signal does there is deterministic (no timer hoping to fall inside a stage).
//
//   ANISOFIT_TEST_SIGNAL_AT=STEP  the run raises SIGINT at itself when it reaches STEP
//
// Unset (every run but a test's), a point costs one getenv. The steps are named where they
// are placed: "fit: after starts" (the polish follows), "fit: after lambert refit" (the
// psi-free refit of the held psi's test follows), in fit/solver.cc.
#pragma once

namespace anisofit {

void test_signal_point(const char* step);

}  // namespace anisofit
