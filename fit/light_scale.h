// One light miscalibrated: a gonioreflectometer with a few fixed light directions whose
// lights are not equally bright (a lamp 5 % brighter than the others, a filter left in one
// arm). Every sample under that light is too bright by the same factor. Fitted as one
// calibration, the factor is taken for reflectance: with a weak lobe under four lights, one of
// them 5 % brighter, b/c was 3 to 5 and psi 4 to 6 of their standard errors off in 10 of 10
// seeds. Found here by a score test of one scale per light (fit/score_test.h), and fitted with
// --free light-scale: one scale per light, the brightest held at 1 (the model's amplitudes
// take the common scale).
//
// The samples carry no session (the sample files have no such column: io/csv.h), so the
// groups are the light directions alone.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/problem.h"
#include "fit/result.h"
#include "fit/score_test.h"
#include "samples/dataset.h"

namespace anisofit {

// Samples whose light directions are within kSameLightDeg of each other were measured under
// the same light (a fixed source's direction is written to a few digits; 0.01 deg is far
// below any instrument's step and far above a file's rounding).
inline constexpr double kSameLightDeg = 0.01;
// Groups are made only when there are 2 to kMaxLightGroups lights, each with at least
// kMinLightGroupSamples usable samples: the test's sandwich variance of a light's scale is a
// sum over that light's residuals, and with fewer than 20 its own noise inflates the test's
// false alarms; with many lights the design is a scan, not a few fixed sources (the random
// design has one light a sample: no groups, no test). The grid and UTIA designs (73 and more
// lights) are scans.
inline constexpr std::size_t kMinLightGroupSamples = 20;
inline constexpr int kMaxLightGroups = 32;

struct LightGroups {
  std::vector<int> of_sample;              // the group of each sample, -1 where not usable
  std::vector<double> theta_deg, phi_deg;  // each group's light direction
  std::vector<std::size_t> samples;        // each group's usable samples
  int size() const { return static_cast<int>(samples.size()); }
  bool empty() const { return samples.empty(); }
};

// The light groups of `data`, or none (and, with `why`, the reason in words: "the samples
// have 1000 light directions, more than 32", ...). One pass, stopping at the 33rd light.
LightGroups light_groups(const Dataset& data, std::string* why = nullptr);

// The test warns where p < kLightScaleAlpha (one test, over every light at once) and the
// lights' scales, as estimated, bias the model's shape (its shape ratios and psi: the
// amplitudes only take the scale of the light held at 1) by at least kLightScaleMaterial of a
// standard error: a bias well within the errors changes no conclusion drawn from them.
inline constexpr double kLightScaleAlpha = 1e-3;
inline constexpr double kLightScaleMaterial = 0.5;

struct LightScaleTest {
  bool made = false;
  ScoreTest test;     // of every light's scale but the reference's
  int reference = 0;  // the light held at 1
  // Per light: the scale (measured / true, relative to the reference) and its standard error
  // (0 for the reference), from the test's one step.
  std::vector<double> scale, error;
  // The largest bias of a shape variable (ratio or psi) the scales put into a fit that holds
  // them at 1, in that variable's standard errors.
  double bias_se = 0.0;
  // The fitted variables' covariance with the scales fitted too, less their covariance with
  // the scales held (p.n() square, zero rows and columns for variables at a bound): what
  // the scales' uncertainty adds.
  Eigen::MatrixXd added_covariance;
  std::vector<double> rtr;  // per light: the sum of squared residuals
};

// At the solution y of the problem (rd, p): the score test of one scale per light, the
// `reference` light held at 1 (-1: the brightest, as the one-step estimates find it). The
// added covariance is the sandwich's (HC1) or, with `plain` (a file's sigma), (J^T J)^-1's.
LightScaleTest light_scale_test(const ResidualData& rd, const Parametrization& p,
                                const std::vector<double>& y, const LightGroups& groups,
                                int threads, int reference, bool plain);

// The light_scale_differs warning of a test that warns (p < kLightScaleAlpha, bias at least
// kLightScaleMaterial), or none.
bool light_scale_warns(const LightScaleTest& t);
Warning light_scale_warning(const LightScaleTest& t, const LightGroups& groups);

// The test on a fit's solution, its warning added to *result where it warns. Nothing where
// the data have no light groups.
void light_scale_diagnostic(const ResidualData& rd, const Parametrization& p,
                            const std::vector<double>& y, int threads, bool plain,
                            FitResult* result);

// --free light-scale: at most kLightScaleRounds fits (fit/options.h), each of the data with
// every light's values (and sigmas) divided by its scale, from the previous solution; after
// each, the scales take the test's step, until every step is below kLightScaleSettled of its
// error.
inline constexpr double kLightScaleSettled = 0.1;

// Why --free light-scale cannot apply to `data` with `options` (the samples not under a few
// fixed lights; a loss whose scale is taken from the data), in a sentence; "" where it can.
std::string light_scale_refusal(const Dataset& data, const FitOptions& options);

// The data of `groups`' lights divided by `scale` (values and sigmas).
Dataset scaled_by_light(const Dataset& data, const LightGroups& groups,
                        const std::vector<double>& scale);

}  // namespace anisofit
