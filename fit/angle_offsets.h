// Angle zero errors: an instrument whose encoders read every sample's angles a fixed amount off
// (fit/options.h AngleOffsets: dtheta-i, dtheta-o, dphi). Model T's lobe is narrow, so half a
// degree on theta_i moves it by a sizeable share of its width: on the stability map's clean
// data (2000 random samples, 1 % noise) ks*c came out 1-2 % (4-6 standard errors) off, and
// nothing said so. Found here by a score test of the three offsets held at 0 (fit/score_test.h)
// at the fit's own solution, from one pass over the residuals with the offsets' derivatives
// appended to the fitted variables' rows; fitted, with --free, by variable projection: the
// offsets applied to the samples' angles, the model refitted, the score test's step taken,
// until the step is within a tenth of its error.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "fit/score_test.h"
#include "samples/dataset.h"

namespace anisofit {

// A polar angle below this (degrees) is normal incidence (or view), where the azimuth is a
// convention (a file of directions gives 0 there) and the arm's plane, along which its offset
// would tilt it, is unknown: the offset is not applied to that direction and it contributes
// nothing to the offset's column. A sample recorded at theta_i = 90 stays there (unusable).
inline constexpr double kNormalThetaDeg = 1e-6;

// The dataset with its angles corrected for offsets `at` (radians, fit/options.h): the true
// angles theta_i - dtheta_i, theta_o - dtheta_o, phi_i + dphi/2, phi_o - dphi/2, a negative
// polar angle taken through the normal (|theta|, phi + 180), one beyond 90 held at 90, and
// every direction recomputed from them.
Dataset with_angle_offsets(const Dataset& data, const std::array<double, kAngleOffsetCount>& at);

// Sums over the residuals of rows z = [the fit's row (p.n() values), d r / d offset (3 values,
// per radian)] at solver variables y: jtj = sum z z^T, jtr = sum z r, meat = sum r^2 z z^T.
// `recorded` holds the file's angles and `at` the offsets rd's dataset was corrected by (the
// columns are derivatives there). Exact derivatives: the directions and the model are
// evaluated with dual numbers (ceres::Jet) in the three offsets. The target's dependence on
// theta_i (I = f cos theta_i) is in the column; the weights' is not (a sigma that moves with the
// angle moves the likelihood's normalisation with it, and the two cancel to first order).
struct OffsetSums {
  Eigen::MatrixXd jtj, meat;
  Eigen::VectorXd jtr;
};
OffsetSums angle_offset_sums(const Dataset& recorded,
                             const std::array<double, kAngleOffsetCount>& at,
                             const ResidualData& rd, const Parametrization& p,
                             const std::vector<double>& y, int threads);

// The default fit's test looks at an evenly spaced subsample of at most this many samples: a
// pass with the offsets' derivatives (dual numbers) costs about ten of the fit's own, and at
// 4096 it added 15 % to the default fit of 10^4 samples (0.8 ms); at 2048 theta_i read 0.5 deg
// high on the reference data is still found on 10 of 10 seeds (9 of 10 at 1024), and the fit
// of 10^3 to 10^6 samples costs what it did before the test within noise (fit_bench).
inline constexpr std::size_t kAngleTestSubsample = 2048;

// The sums of angle_offset_sums over that subsample of rd's samples (all of them when there are
// few enough); *n_residuals the residuals summed.
OffsetSums angle_offset_test_sums(const Dataset& recorded,
                                  const std::array<double, kAngleOffsetCount>& at,
                                  const ResidualData& rd, const Parametrization& p,
                                  const std::vector<double>& y, int threads,
                                  std::size_t* n_residuals);

// The default fit's test of the three offsets held at 0, joint (one chi-square test of
// those the samples determine, each estimate adjusted for the others, so that one warning gives
// all three): warns (angle_offset) when p < kAngleOffsetAlpha and the offsets, freed, would
// move a fitted variable by at least kAngleOffsetMaterial of its standard error (the
// first-order shift -A^-1 B step of the variables, A and B the fitted rows' and the offsets'
// sums): an offset that moves nothing by a fraction of its error changes no conclusion.
// An offset the samples do not determine (its column, the fitted ones projected out, below
// kAngleOffsetIdentified of its own size: lambert's view offsets, a design that never moves
// the view) is left out of the test.
inline constexpr double kAngleOffsetAlpha = 1e-3;
inline constexpr double kAngleOffsetMaterial = 0.5;
inline constexpr double kAngleOffsetIdentified = 1e-8;
struct AngleOffsetTest {
  ScoreTest score;
  std::vector<int> tested;                         // offsets tested (0, 1, 2)
  std::array<double, kAngleOffsetCount> deg{};     // one-step estimates, degrees (0: untested)
  std::array<double, kAngleOffsetCount> se_deg{};  // their standard errors (NaN: untested)
  double bias = 0.0;                               // largest shift, in standard errors
  int biased = -1;                                 // solver variable of that shift
};
// `offsets` are those to test (0, 1, 2); those `angles` frees are fitted (regressors of the
// test, as the model's variables inside their bounds are) and not tested.
AngleOffsetTest angle_offset_test(const OffsetSums& sums, const Parametrization& p,
                                  const std::vector<double>& y, std::size_t n_residuals,
                                  const std::vector<int>& offsets, const AngleOffsets& angles);
// The angle_offset warning of a test, when it fires.
void angle_offset_warning(const AngleOffsetTest& test, const Parametrization& p, FitResult* result);

// The freed offsets' step at the solution (fitted, the others held where `at` has them) and
// the model variables' covariance terms with the offsets' uncertainty in them: *acc's jtj and
// meat become those of the model's estimating equations with the offsets profiled out (the
// Schur complement A - B C^-1 B^T and L M L^T, L = [I, -B C^-1]), whose sandwich is the model
// block of the joint sandwich over [model variables, offsets]. Throws Error naming the option
// when a freed offset is not determined by the samples.
// Returns the profiling itself (for the leverage meat below).
struct ProfiledOffsets {
  std::vector<int> inside;   // the model's variables inside their bounds
  std::vector<int> offsets;  // the freed offsets' indices in the sums (p.n() + j)
  Eigen::MatrixXd bc;        // B C^-1, p.n() x offsets
  // L M L^T of a meat M over [model variables, offsets] (the sums' indices).
  Eigen::MatrixXd profile(const Eigen::MatrixXd& joint_meat) const;
  // The inverse of the joint information over [inside, offsets], over the sums' indices
  // (zero rows for the rest): the HC4 meat's bread.
  Eigen::MatrixXd joint_bread(const OffsetSums& sums) const;
};
ProfiledOffsets profile_angle_offsets(const OffsetSums& sums, const Parametrization& p,
                                      const std::vector<double>& y, std::size_t n_residuals,
                                      const AngleOffsets& angles, Accumulation* acc,
                                      FitResult* result);

// The freed offsets' standard errors (result->angle_offsets.se_deg) from the joint covariance
// over [model variables, offsets]: the joint bread alone where the file's sigma weighs the
// residuals (joint_meat empty), else the sandwich bread M bread times `meat_factor` (HC1's
// n / (n - k), or 1 for an HC4 meat).
void angle_offset_errors(const OffsetSums& sums, const ProfiledOffsets& profiled,
                         const Eigen::MatrixXd& joint_meat, double meat_factor, FitResult* result);

// The HC4 meat (fit/problem.h leverage_meat) over the rows of angle_offset_sums, each
// residual's leverage z^T bread z taken with the offsets' columns in z: so that small samples'
// errors with free offsets are the same sandwich as the fit's without.
Eigen::MatrixXd angle_offset_leverage_meat(const Dataset& recorded,
                                           const std::array<double, kAngleOffsetCount>& at,
                                           const ResidualData& rd, const Parametrization& p,
                                           const std::vector<double>& y,
                                           const Eigen::MatrixXd& bread, int threads);

// The rounds of the variable projection, and the step below which it has converged (in the
// step's standard errors).
inline constexpr int kAngleRounds = 8;
inline constexpr double kAngleStepTolerance = 0.1;

}  // namespace anisofit
