// The residual pass of the fits with a lobe, written for the vector units: models T (and its
// isotropic member) and O, one channel or three, linear or log residuals, with or without a
// robust loss, up to kMaxFixedSize free variables. accumulate() (problem.h) hands such passes
// here; Lambert's members and wider problems keep the general loop. One channel of linear
// residuals without a loss (the commonest fit) has a pass of its own; the others take the
// general loop's steps four samples at a time: the lobe and its gradient once for every
// channel, the log and the loss's rho lane by lane.
//
// The samples are taken kVectorLanes at a time, each lane its own running sums, and the lanes
// are added in lane order at the end: the sums are those of the general loop to rounding (they
// add the same terms in another order), and the same whatever the number of threads, as the
// parts of a pass are (core/parallel.h). The loop is compiled twice, for baseline x86-64 and
// for x86-64-v3 (AVX2 and FMA), and the processor picks one when the program starts; the two
// differ only by the rounding of fused multiply-adds.
#pragma once

#include <array>
#include <cstddef>

#include "fit/problem.h"
#include "samples/regions.h"

namespace anisofit {

inline constexpr int kVectorLanes = 4;

// Whether accumulate() for `rd` and `p` takes the vector pass.
bool vector_pass_applies(const ResidualData& rd, const Parametrization& p);

// accumulate() (problem.h) over samples [begin, end) for a case vector_pass_applies() accepts.
void vector_accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                       std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                       Accumulation* acc);

// The sums region_errors (fit/diagnostics.h) forms over the samples a fit used (weight_at(0, i)
// > 0): per region, the squared intensity errors I_model - I_data and the squared measured
// intensities of every channel and the residuals counted; over all regions, the squared
// errors and the residuals; and the samples whose lobe is within [shoulder_low,
// shoulder_high]. The lobe is taken four samples at a time as in the pass above, the region
// of each sample from classify_samples() (samples/regions.h), so the regions are those of
// classify_sample() exactly and the sums those of a scalar loop to rounding.
struct RegionErrorSums {
  std::array<double, kNumRegions> se{}, sd{};
  std::array<std::size_t, kNumRegions> count{};
  double se_all = 0.0;
  std::size_t used = 0, shoulder = 0;
};
struct RegionErrorModel {
  const double* x = nullptr;  // full parameters of rd.channels channels (brdf/model.h)
  bool has_lobe = true;       // false: the lobe is 0 (lambert)
  Lobe lobe = Lobe::kTakagi;
  double shoulder_low = 0.0, shoulder_high = 0.0;  // the lobe's shoulder, in lobe units
};
void vector_region_sums(const ResidualData& rd, const RegionErrorModel& model, std::size_t begin,
                        std::size_t end, RegionErrorSums* sums);

}  // namespace anisofit
