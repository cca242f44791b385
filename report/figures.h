// The charts of a comparison report, as figures of SVG panels (report/charts.h):
//   coverage       the measurement design: (θi, θo) and a polar plot of the view
//                  directions about the light's azimuth, regions coloured, the
//                  grazing_same_side region shaded;
//   slices         BRDF of every candidate along in-plane and cross-plane slices at θi near
//                  30°, 60° and 80°, light along (φi = 0) or across (φi = 90°) the scratches,
//                  measured samples near each slice as dots;
//   residuals      signed relative residual of each candidate over the half vector's
//                  (hx, hy), grazing_same_side samples outlined, with a colour bar;
//   region errors  relative error by angular region for each candidate (log scale).
// Every curve, marker and bar says its value on hover. docs/report.md says how to read them.
#pragma once

#include "report/charts.h"
#include "report/context.h"

namespace anisofit::report {

charts::Figure coverage_figure(const Context& ctx);
charts::Figure slice_figure(const Context& ctx, double phi_i);
charts::Figure residual_figure(const Context& ctx);
charts::Figure region_figure(const Context& ctx);

// The symmetric-log position of a relative residual on the residual maps' colour scale
// (linear within ±1 %, saturated at ±100 %).
double residual_position(double relative_residual);

}  // namespace anisofit::report
