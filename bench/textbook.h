// The fit of model T as a Ceres user writes it from the textbook, shared by fit_bench's
// "textbook" methods (the fit alone, on a Dataset in memory) and textbook_fit (the whole
// program, from the CSV file): one ceres::AutoDiffCostFunction a sample on the residual below,
// parameters (a, b, ks, kd) with c = 1 and psi = 0 held, the start and the bounds.
//
// Header-only on Ceres and brdf/takagi.h, so that textbook_fit links nothing of anisofit's
// libraries (a user's program would not load them).
#pragma once

#include <ceres/ceres.h>

#include <array>

#include "brdf/takagi.h"

namespace anisofit::textbook {

// The residual of one sample: intensity kd cos(theta_i) + ks lobe_T(h; a, b, c = 1) minus
// the measured intensity (the BRDF times cos theta_i), unweighted.
struct SampleResidual {
  double hx, hy, hz, cos_i, target;
  template <typename T>
  bool operator()(const T* const x, T* r) const {
    const Vec3<T> h{T(hx), T(hy), T(hz)};
    const T lobe = takagi_lobe(h, x[0], x[1], T(1.0), T(1.0), T(0.0));
    r[0] = x[3] * cos_i + x[2] * lobe - target;
    return true;
  }
};

// The shared start: a = b = 0.2, then ks, kd by linear least squares on the samples (unit
// weights), kept >= 0. add() each usable sample (cos theta_i > 0), then start().
class Start {
 public:
  static constexpr double kAB = 0.2;
  void add(double hx, double hy, double hz, double cos_i, double target) {
    const double lobe = takagi_lobe(Vec3<double>{hx, hy, hz}, kAB, kAB, 1.0, 1.0, 0.0);
    ll_ += lobe * lobe, lc_ += lobe * cos_i, cc_ += cos_i * cos_i;
    lt_ += lobe * target, ct_ += cos_i * target;
  }
  // (a, b, ks, kd).
  std::array<double, 4> start() const {
    const double det = ll_ * cc_ - lc_ * lc_;
    double ks = (lt_ * cc_ - ct_ * lc_) / det, kd = (ct_ * ll_ - lt_ * lc_) / det;
    if (kd < 0) kd = 0, ks = lt_ / ll_;
    if (ks < 0) ks = 0, kd = ct_ / cc_;
    return {kAB, kAB, ks, kd};
  }

 private:
  double ll_ = 0, lc_ = 0, cc_ = 0, lt_ = 0, ct_ = 0;
};

// Bounds: a, b in [1e-4, 1], ks, kd >= 0.
inline void set_bounds(ceres::Problem* problem, double* x) {
  for (int j = 0; j < 2; ++j) {
    problem->SetParameterLowerBound(x, j, 1e-4);
    problem->SetParameterUpperBound(x, j, 1.0);
  }
  problem->SetParameterLowerBound(x, 2, 0.0);
  problem->SetParameterLowerBound(x, 3, 0.0);
}

}  // namespace anisofit::textbook
