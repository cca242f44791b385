// Stage 1 of a fit: where the polish starts.
//
// Without a guess, a grid of lobe shapes (and psi when free) is scored on an evenly spaced
// subsample of at most kGridSubsample samples; for each shape the linear coefficients
// (ks, kd, ka) are solved exactly by non-negative least squares (variable projection), so a
// shape is scored at its best coefficients. With --init values, one start is made from them,
// missing shape values taking the table defaults and missing linear coefficients solved for.
#pragma once

#include <cstddef>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "samples/dataset.h"

namespace anisofit {

inline constexpr std::size_t kGridSubsample = 4096;

// A start in solver variables, with its score (1/2 the weighted squared residuals of the
// grid's subsample at the best linear coefficients; 0 for a user start).
struct Start {
  double score = 0.0;
  std::vector<double> y;
};

// m indices evenly spread over [0, n) (all of them when n <= m).
std::vector<std::size_t> subsample_indices(std::size_t n, std::size_t m);

// The best options.starts shapes of the grid, best first.
std::vector<Start> grid_starts(const Dataset& data, const ResidualData& rd,
                               const Parametrization& p, const FitOptions& options);

// The start made from options.init. Throws Error when --init holds the gauge's parameter.
std::vector<double> user_start(const Dataset& data, const ResidualData& rd,
                               const Parametrization& p, const FitOptions& options);

// The user's start when options.init is given, else the grid's.
std::vector<Start> find_starts(const Dataset& data, const ResidualData& rd,
                               const Parametrization& p, const FitOptions& options);

}  // namespace anisofit
