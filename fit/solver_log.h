// What Ceres says, and where. A fit that fails says so in one sentence of its own
// (fit/solver.cc), not in Ceres's log lines.
#pragma once

#include <string>

namespace anisofit {

// Ceres logs through glog on standard error (a start it refuses, an evaluation that failed),
// before its summary says the same: the user saw "WARNING: Logging before
// InitGoogleLogging() ..." and "E... trust_region_minimizer.cc:71] Terminating: ..." ahead of
// the error. glog is kept to fatal messages (a broken invariant of Ceres itself: an abort, a
// bug). Every Ceres solve of fit/ calls this first; it acts once a process.
void quiet_solver_log();

// A Ceres failure's summary message as one line of words: its first line, without the final
// period; for a parameter block Ceres refuses (its address, its size, lines of values), what
// was wrong with the start.
std::string solver_failure_text(const std::string& message);

}  // namespace anisofit
