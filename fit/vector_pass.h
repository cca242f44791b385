// The residual pass of the commonest fits, written for the vector units: models T (and its
// isotropic member) and O, one channel, linear residuals, no robust loss. accumulate()
// (problem.h) hands such passes here; every other case keeps the general loop.
//
// The samples are taken kVectorLanes at a time, each lane its own running sums, and the lanes
// are added in lane order at the end: the sums are those of the general loop to rounding (they
// add the same terms in another order), and the same whatever the number of threads, as the
// parts of a pass are (core/parallel.h). The loop is compiled twice, for baseline x86-64 and
// for x86-64-v3 (AVX2 and FMA), and the processor picks one when the program starts; the two
// differ only by the rounding of fused multiply-adds.
#pragma once

#include <cstddef>

#include "fit/problem.h"

namespace anisofit {

inline constexpr int kVectorLanes = 4;

// Whether accumulate() for `rd` and `p` takes the vector pass.
bool vector_pass_applies(const ResidualData& rd, const Parametrization& p);

// accumulate() (problem.h) over samples [begin, end) for a case vector_pass_applies() accepts.
void vector_accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                       std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                       Accumulation* acc);

}  // namespace anisofit
