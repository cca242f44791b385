#include "report/density.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "render/image_io.h"

namespace anisofit::report {

int Grid::cell(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return -1;
  const double u = (x - x0) / (x1 - x0), v = (y1 - y) / (y1 - y0);
  if (u < 0.0 || u > 1.0 || v < 0.0 || v > 1.0) return -1;
  const int column = std::min(nx - 1, static_cast<int>(u * nx));
  const int row = std::min(ny - 1, static_cast<int>(v * ny));
  return row * nx + column;
}

std::string png_data_uri(const cv::Mat& image) {
  return "data:image/png;base64," + base64_encode(encode_png(image));
}

std::string grid_png(const Grid& grid,
                     const std::function<std::optional<svg::Colour>(int)>& colour) {
  cv::Mat image(grid.ny, grid.nx, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  for (int row = 0; row < grid.ny; ++row) {
    for (int column = 0; column < grid.nx; ++column) {
      const std::optional<svg::Colour> c = colour(row * grid.nx + column);
      if (!c || c->none) continue;
      image.at<cv::Vec4b>(row, column) =
          cv::Vec4b(static_cast<unsigned char>(c->b), static_cast<unsigned char>(c->g),
                    static_cast<unsigned char>(c->r), 255);
    }
  }
  return png_data_uri(image);
}

std::vector<Bin> bin_along_x(const std::vector<double>& x, const std::vector<double>& y, double x0,
                             double x1, int bins) {
  std::vector<std::vector<std::pair<double, double>>> members(std::max(bins, 1));
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || x[i] < x0 || x[i] > x1) continue;
    const int k = std::min(bins - 1, static_cast<int>((x[i] - x0) / (x1 - x0) * bins));
    members[k].push_back({x[i], y[i]});
  }
  std::vector<Bin> out;
  for (auto& m : members) {
    if (m.empty()) continue;
    Bin b;
    b.count = m.size();
    std::vector<double> values;
    for (const auto& [px, py] : m) b.x += px, b.mean += py, values.push_back(py);
    b.x /= m.size(), b.mean /= m.size();
    std::sort(values.begin(), values.end());
    // Percentiles by the nearest rank.
    auto rank = [&](double p) {
      const auto k = static_cast<std::size_t>(std::ceil(p * values.size()));
      return values[std::clamp<std::size_t>(k, 1, values.size()) - 1];
    };
    b.low = rank(0.1), b.high = rank(0.9);
    out.push_back(b);
  }
  return out;
}

}  // namespace anisofit::report
