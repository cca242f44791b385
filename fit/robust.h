// Residual tails and robust losses: how far the residuals of a fit are from Gaussian noise,
// and the robust loss's scale taken from the data (--loss huber:auto, cauchy:auto).
//
// The noise level of a fit is estimated robustly, by the median absolute deviation of its
// residuals (in the residual units of the fit: (I_model - I_data) / sigma_I, or intensity
// units without sigma; the log residual likewise) times 1.4826, the normal consistency
// factor: outliers barely move it. Heavy tails and concentrated residuals are judged against
// the noise as a function of the model intensity, sigma(I) = sqrt(s0^2 + (s1 I)^2) (a floor
// and a relative term, the two an instrument has), fitted to the residuals by a capped
// Gaussian likelihood (robust_noise_curve), so that noise proportional to the signal (bright
// samples noisier than dark ones) is not mistaken for outliers or for a misfit where the
// surface is bright, at any number of samples: two parameters are estimated from every
// residual, where intensity bins needed a hundred residuals each. Log residuals keep the bins
// (at least 100 residuals a bin, at most 16): there the curve took the relative misfit of data
// made by another lobe for noise.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"
#include "samples/regions.h"

namespace anisofit {

inline constexpr double kMadToSigma = 1.4826;
// Huber's 1.345 and Cauchy's 2.385 noise levels: the scales that keep 95 % efficiency on
// Gaussian noise.
inline constexpr double kHuberFactor = 1.345, kCauchyFactor = 2.385;
// A residual beyond kTailZ local noise levels is in the tail; Gaussian noise puts 5.7e-7 of
// its residuals there. More than kHeavyTailShare (and at least kHeavyTailMin residuals) is a
// heavy tail.
inline constexpr double kTailZ = 5.0;
inline constexpr double kHeavyTailShare = 2e-3;
inline constexpr std::size_t kHeavyTailMin = 5;
// The tail test and the noise level look at an evenly spaced subsample of at most this many
// samples (a tail of 0.2 % is then seen in about 30 residuals).
inline constexpr std::size_t kTailSubsample = 16384;

// The residuals of `params` (member `model`) in the units of residual space `space`, for the
// usable samples among `rows` (every channel); with `levels`, also the model intensity of each.
// With `censoring`, a censored value's residual is that of min(value, ceiling), and 0 where the
// model is above it (as the fit has it).
std::vector<double> fit_residuals(const Dataset& data, FamilyMember model,
                                  const ModelParams& params, ResidualSpace space,
                                  const std::vector<std::size_t>& rows,
                                  std::vector<double>* levels = nullptr,
                                  const Censoring* censoring = nullptr);

// sigma(I) = sqrt(floor^2 + (relative I)^2); a residual r at I is z = r / sigma(I) - centre
// noise levels from the centre (the median of r / sigma(I)).
struct NoiseCurve {
  double floor = 0.0, relative = 0.0, centre = 0.0;
  double at(double intensity) const {
    return std::sqrt(floor * floor + relative * relative * intensity * intensity);
  }
};
// Residuals beyond kNoiseCap noise levels count as that many in the curve's likelihood (the
// scale consistent for Gaussian noise, Huber's proposal 2); kNoiseShapes shares of the relative
// term are tried, from a floor alone to relative noise alone, and the best refined between its
// neighbours.
inline constexpr double kNoiseCap = 2.5;
inline constexpr int kNoiseShapes = 9;
// The curve is fitted to an evenly spaced subsample of at most this many residuals.
inline constexpr std::size_t kNoiseCurveFit = 512;
// The curve of residuals `r` at model intensities `level` (all 0: a floor alone).
NoiseCurve robust_noise_curve(const std::vector<double>& r, const std::vector<double>& level);

// P(X > x) for X chi-square with n degrees of freedom (Wilson-Hilferty's approximation, within
// a few per cent of the tail's value down to 1e-6 for n >= 3).
double chi_square_upper_tail(double x, double n);

struct ResidualTails {
  std::size_t count = 0;   // residuals examined
  std::size_t beyond = 0;  // beyond kTailZ local noise levels
  double noise = 0.0;      // 1.4826 MAD of every residual examined (0 for an exact fit)
  NoiseCurve curve;        // the noise as a function of the model intensity
  // By angular region (samples/regions.h): the sum of squared residuals in local noise
  // levels, and how many residuals.
  std::array<double, kNumRegions> z2{};
  std::array<std::size_t, kNumRegions> in_region{};
  double share() const { return count ? static_cast<double>(beyond) / count : 0.0; }
  bool heavy() const { return beyond >= kHeavyTailMin && share() > kHeavyTailShare; }
};
ResidualTails residual_tails(const Dataset& data, const FitResult& fit, ResidualSpace space);

// Residuals concentrated in one region: the region's mean squared residual (in noise levels of
// the curve) at least kConcentrationRatio times the rest's, holding at least kConcentrationShare
// of the sum, over at least kConcentrationMinCount residuals and at most kConcentrationMaxSamples
// of them, and more than noise alike everywhere would give but with probability
// kConcentrationAlpha over the regions (its sum of squares against chi-square): the model
// misses something
// there (a retro-reflection peak, a lobe shape it cannot take). Returns the region (-1: none)
// and its share of the residuals and of the squared sum, and the ratio.
inline constexpr double kConcentrationRatio = 4.0;
inline constexpr double kConcentrationShare = 0.2;
inline constexpr std::size_t kConcentrationMinCount = 5;
inline constexpr double kConcentrationMaxSamples = 0.5;
inline constexpr double kConcentrationAlpha = 1e-3;
int concentrated_region(const ResidualTails& tails, double* sample_share, double* error_share,
                        double* ratio);

// Adds the residuals_concentrated warning where concentrated_region finds a region, and the
// heavy_tails warning to a fit without a robust loss whose residuals have a heavy
// tail, with the scale --loss huber:auto would use; records the tail in result->tails.
void heavy_tail_test(const Dataset& data, const FitOptions& options, FitResult* result);

// A fit with --loss KIND:auto (fit_once fits a dataset with options). First a least-squares
// fit. With sigma in the file (residuals in noise units): fits with the loss at kHuberFactor
// (kCauchyFactor) times the robust noise level of the previous fit's residuals, each from the
// previous solution, until the scale settles within 5 % (at most 4 robust fits). Without
// sigma, where the noise often follows the signal: the samples are weighted by the local
// noise level of the previous fit's residuals (robust, in bins of model intensity), and the
// loss is at kHuberFactor noise levels, re-estimated over three robust fits. The last fit is
// the result, its `loss` saying how the scale was found.
using FitFn = std::function<FitResult(const Dataset&, const FitOptions&)>;
FitResult fit_auto_scale(const Dataset& data, const FitOptions& options, const FitFn& fit_once);

// --init values that start a refit at a result's solution (psi in degrees; the gauge's
// parameter left out when the gauge holds it).
std::map<std::string, std::vector<double>> start_at(const FitResult& result,
                                                    const FitOptions& options);

}  // namespace anisofit
