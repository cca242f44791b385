// Saturated samples: an instrument that saturates reports its largest reading for every
// sample whose true value is above it, so the file's largest value is shared by a pile of
// samples that say only "at least this much". Fitted as measured, they pull the lobe's peak
// down and its width out (model T clipped at 30 % of its peak: a/c and b/c 2.5 times too large,
// ks*c 3 times too small). Found here, and fitted as censored (fit/problem.h ResidualData):
// the model is asked to reach the ceiling there, and costs nothing above it.
#pragma once

#include <cstddef>
#include <vector>

#include "core/warning.h"
#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

// Values within this relative distance of a value are tied with it (a file's text rounds
// values to some digits; 1e-9 is far below any measurement's resolution and far above a
// double's rounding).
inline constexpr double kTieTolerance = 1e-9;

// The pile-up test, per channel, over the usable samples. A measurement that did not saturate
// has its largest value once when its values are continuous (ties have probability zero), and
// when they are quantised (an 8-bit camera: a handful of distinct values) its top value is no
// more common than the value next below it: near a smooth maximum the density of values is
// flat (a peak sampled in two dimensions) or rises as 1 / sqrt(peak - v) (a scan through it,
// one dimension), which puts at most 2.4 times as many samples in the top quantisation step as
// in the one below. Saturation puts every sample above the ceiling at the top value. So with
// k samples tied at the largest value and m tied at the next distinct value below it, the null
// hypothesis is k ~ Binomial(k + m, kPileUpNullShare) (3/4: three times the next value's count,
// more than the scan's 2.4), and a pile-up is found when P(X >= k) < kPileUpAlpha (1e-3 a
// channel: the false-alarm rate on quantised data, at most; 0 on continuous data, which never
// ties), with at least kPileUpMin samples tied. On continuous data that saturated (m = 1) it
// takes 32 tied samples; an 8-bit file clipped at 30 % of its peak has hundreds.
// Where more than half of the samples share the largest value, the data are a plateau (a
// constant BRDF, as noise-free lambert data are) and nothing is censored: give --ceiling.
// And a channel whose largest value is 0 or less, or that has no other value, has no ceiling.
inline constexpr double kPileUpNullShare = 0.75;
inline constexpr double kPileUpAlpha = 1e-3;
inline constexpr std::size_t kPileUpMin = 5;

// P(X >= k) for X ~ Binomial(n, p).
double binomial_upper_tail(std::size_t k, std::size_t n, double p);

// What find_saturation reports of a channel.
struct ChannelSaturation {
  std::size_t at_top = 0, at_next = 0;  // samples tied at the largest value, at the next one
  std::size_t usable = 0;               // usable samples of the channel
  std::size_t censored = 0;             // samples censored (0: none)
  double top = 0.0;                     // the largest value (BRDF, 1/sr)
  double p_value = 1.0;                 // of the pile-up test (1 where not made)
};

// The censoring `ceiling` asks for on `data`: kAuto, the pile-up test above on every channel
// (a channel that has one is censored at its largest value); kGiven, every sample at or above
// ceiling.value (within kTieTolerance); kNone, nothing; over `threads` threads (the same result
// whatever their number). With `channels`, what each channel showed. One pass over the values finds
// the largest and its ties; a second, only where they are enough to test, the next value below.
Censoring find_saturation(const Dataset& data, const Ceiling& ceiling, int threads = 1,
                          std::vector<ChannelSaturation>* channels = nullptr);

// The `saturated` warning of each channel `censoring` censors samples of.
std::vector<Warning> saturation_warnings(const Dataset& data, const Ceiling& ceiling,
                                         const std::vector<ChannelSaturation>& channels);

}  // namespace anisofit
