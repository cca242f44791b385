// Many samples drawn as few shapes. Beyond kAggregateAbove samples the report's per-sample
// charts (report/figures.h) bin their samples instead of drawing a mark for each, so that a
// page's size and drawing time stay bounded however large the file: a grid of cells drawn as
// one image (coverage, residual maps), or values binned along an axis, each bin drawn as its
// mean with its spread (the measured points of the slices). docs/report.md says what each
// chart draws then.
#pragma once

#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "report/svg.h"

namespace anisofit::report {

// Files of more samples than this are drawn binned.
inline constexpr std::size_t kAggregateAbove = 10000;
inline bool aggregated(std::size_t samples) { return samples > kAggregateAbove; }

// A regular grid of nx x ny cells over [x0, x1] x [y0, y1]; cell index = row * nx + column,
// row 0 at the top (y1), as in an image.
struct Grid {
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  int nx = 1, ny = 1;

  int cells() const { return nx * ny; }
  // The cell holding (x, y), -1 outside the grid (or for a non-finite point).
  int cell(double x, double y) const;
};

// The grid as an RGBA image, one pixel a cell, coloured by `colour` (transparent where it gives
// none), as a PNG data: URI.
std::string grid_png(const Grid& grid,
                     const std::function<std::optional<svg::Colour>(int)>& colour);

// A PNG data: URI of an 8-bit BGR or BGRA image.
std::string png_data_uri(const cv::Mat& image);

// The values of one bin: how many, the mean of their x and y, and the 10th and 90th
// percentiles of y (the bin's spread).
struct Bin {
  std::size_t count = 0;
  double x = 0.0, mean = 0.0, low = 0.0, high = 0.0;
};

// Points (x[i], y[i]) binned into `bins` equal intervals of [x0, x1] (points outside, or not
// finite, left out); the bins that hold a point, in order of x.
std::vector<Bin> bin_along_x(const std::vector<double>& x, const std::vector<double>& y, double x0,
                             double x1, int bins);

}  // namespace anisofit::report
