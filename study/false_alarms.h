// The false-alarm table of the stability study: every warning that tests the data, counted on
// clean, correctly specified default fits (model T data fitted by T, relative noise) over
// designs and sizes, so that a warning's rate is measured where users meet it; docs/stability.md
// shows it and tests/study_false_alarm_test.cc asserts each rate is at most 5 %.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "samples/synthetic.h"

namespace anisofit::study {

// The codes counted: the warnings whose firing is a statement about the data (a test), not
// about the solution (bounds, convergence) or the options.
std::vector<std::string> alarm_codes();

struct AlarmCell {
  std::string name;  // e.g. "random, 60 samples"
  Design design;
  Noise noise;
  int fits = 0;
  std::map<std::string, int> fired;  // by code: fits that gave it
};

// The cells: the random design at 30 to 10^6 samples, the grid, planes, UTIA,
// half/difference and four-light designs, and one file with sigma; fits not yet run.
std::vector<AlarmCell> alarm_cells();

// Fits seeds 1 .. `seeds` of every cell by the default fit (one thread a fit, `jobs` at once)
// and counts the codes. The truth is model T with a/c 0.1, b/c 0.4, ks 0.8, kd 0.1, psi 0.
void count_alarms(std::vector<AlarmCell>* cells, int seeds, int jobs);

// The table as Markdown: a row per cell, a column per code, "k" fits of `fits`.
std::string alarm_table(const std::vector<AlarmCell>& cells);

}  // namespace anisofit::study
