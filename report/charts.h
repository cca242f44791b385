// Charts of the comparison report, drawn with OpenCV into 8-bit BGR images (CV_8UC3) that
// render/image_io.h write_png writes as they are.
//
// A Plot is one panel: a frame with ticks and labelled axes (linear or log), shaded regions,
// line and marker series, text labels in data coordinates, and a legend. A BarChart is grouped
// bars over named categories. The residual maps colour each sample by a diverging colour map
// (blue below zero, white at zero, red above) whose colour bar draw_colour_bar makes.
//
// Text is OpenCV's Hershey simplex font, which has only ASCII glyphs: labels spell angles as
// "theta_o (deg)" and units in brackets. Colours are cv::Scalar in OpenCV's B, G, R order
// (rgb() builds one from R, G, B). Nothing here knows of models or data: report.cc turns
// fits and samples into series.
#pragma once

#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace anisofit::charts {

// OpenCV colour (B, G, R) from red, green, blue in [0, 255].
cv::Scalar rgb(int r, int g, int b);

enum class Scale { kLinear, kLog };

struct Axis {
  std::string label;            // quantity and unit, e.g. "theta_o (deg)", "BRDF (1/sr)"
  double min = 0.0, max = 1.0;  // log axes need 0 < min < max
  Scale scale = Scale::kLinear;
  std::vector<double> ticks;             // empty: linear_ticks or log_ticks of the range
  std::vector<std::string> tick_labels;  // empty: tick_label of each tick
};

// Ticks at steps of 1, 2 or 5 times a power of ten, about `target` of them, inside [min, max].
std::vector<double> linear_ticks(double min, double max, int target = 6);
// Powers of ten inside [min, max] (0 < min < max); when the range holds fewer than two,
// also 2x and 5x multiples, so that every log axis shows at least two labelled ticks.
std::vector<double> log_ticks(double min, double max);
// Text of a tick: as many decimals as the step needs (linear); 0.01 ... 1000 written out,
// smaller and larger powers as 1e-5 (log).
std::string tick_label(double value, Scale scale, double step);

enum class Stroke { kSolid, kDashed, kDotted };
enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond };

inline const cv::Scalar kNoColour(-1, -1, -1);

// A polyline and/or markers. Non-finite points break the line and draw no marker. Points
// outside the y range of a plot are drawn on its edge (a curve of zeros on a log axis runs
// along the floor); points outside the x range are left out.
struct Series {
  std::string name;  // legend entry; empty: not in the legend
  std::vector<double> x, y;
  cv::Scalar colour = cv::Scalar(0, 0, 0);
  bool line = true;
  Stroke stroke = Stroke::kSolid;
  int thickness = 2;
  Marker marker = Marker::kNone;
  int marker_radius = 3;
  bool marker_filled = true;
  std::vector<cv::Scalar> point_colours;  // per-point marker fill; overrides colour
  cv::Scalar outline = kNoColour;         // marker outline (kNoColour: none)
  int outline_thickness = 1;
};

// A shaded area: the rectangle [x0, x1] x [y0, y1] in data coordinates (infinite bounds reach
// the frame), or the polygon given by `polygon` (x, y pairs) when that is not empty.
struct Shade {
  double x0 = -std::numeric_limits<double>::infinity();
  double x1 = std::numeric_limits<double>::infinity();
  double y0 = -std::numeric_limits<double>::infinity();
  double y1 = std::numeric_limits<double>::infinity();
  std::vector<cv::Point2d> polygon;
  cv::Scalar colour = cv::Scalar(220, 220, 255);
  std::string name;  // legend entry (a filled square); empty: none
};

enum class Align { kLeft, kCentre, kRight };

// Text at a point in data coordinates (the baseline's left end, centre or right end).
struct Label {
  double x = 0.0, y = 0.0;
  std::string text;
  cv::Scalar colour = cv::Scalar(60, 60, 60);
  double scale = 0.4;
  Align align = Align::kLeft;
};

enum class LegendPlace { kNone, kTopRight, kTopLeft, kBottomRight, kBottomLeft };

struct Plot {
  int width = 480, height = 360;  // the whole panel, margins included, pixels
  std::string title;
  std::vector<std::string> notes;  // smaller lines under the title
  Axis x, y;
  bool frame = true;          // false: no frame, ticks or axis labels (polar plots)
  bool equal_aspect = false;  // one data unit is as long along x as along y
  bool grid = true;           // light grid lines at the ticks
  LegendPlace legend = LegendPlace::kTopRight;
  std::vector<Shade> shades;
  std::vector<Series> series;  // drawn in order, later on top
  std::vector<Label> labels;
};

// Draws the panel. Throws Error for an empty or inverted range, or a log axis with min <= 0.
cv::Mat draw(const Plot& plot);

// Grouped bars: for each category (along x) one bar per group, side by side.
struct BarGroup {
  std::string name;  // legend entry
  cv::Scalar colour;
  std::vector<double> values;  // one per category; NaN: no bar (e.g. no samples there)
};

struct BarChart {
  int width = 900, height = 380;
  std::string title;
  std::vector<std::string> notes;
  std::vector<std::string> categories;
  std::vector<std::string> category_notes;  // a second line under each category, may be empty
  std::vector<BarGroup> groups;
  Axis y;  // label, range and scale of the values; bars rise from y.min
  std::function<std::string(double)> value_label;  // text above each bar; empty: none
  LegendPlace legend = LegendPlace::kTopLeft;
};

cv::Mat draw(const BarChart& chart);

// Diverging colour map: t in [-1, 1] (clamped) from dark blue (-1) through white (0) to dark
// red (+1), perceptually ordered on each side, symmetric in lightness.
cv::Scalar diverging_colour(double t);

// Position in [-1, 1] of a signed value on a symmetric-log scale: linear within
// +-linear_width, logarithmic beyond, +-1 at +-limit (clamped). Lets one colour scale show
// both 1 % and 100 % residuals.
double symlog_position(double value, double linear_width, double limit);

// A vertical colour bar for a map t -> colour over t in [-1, 1] (top = +1): ticks at
// positions (in [-1, 1]) with their labels, and a rotated label on the right.
struct ColourBar {
  int width = 110, height = 360;
  std::string label;
  std::vector<double> positions;
  std::vector<std::string> tick_labels;
  std::function<cv::Scalar(double)> map = diverging_colour;
};

cv::Mat draw_colour_bar(const ColourBar& bar);

// Legend entries drawn as a strip under a figure of several panels that share one legend.
struct LegendEntry {
  std::string name;
  cv::Scalar colour;
  bool line = true;
  Stroke stroke = Stroke::kSolid;
  int thickness = 2;
  Marker marker = Marker::kNone;
  bool marker_filled = true;
  cv::Scalar outline = kNoColour;
  bool shade = false;  // a filled square (a Shade)
};

std::vector<LegendEntry> legend_entries(const Plot& plot);
cv::Mat legend_strip(const std::vector<LegendEntry>& entries, int width);

// A strip of `width` pixels holding a line of text (a figure's title), centred.
cv::Mat title_strip(const std::string& text, int width, double scale = 0.6);

// Panels laid out in rows of `columns`, each row as high as its tallest panel, on white.
cv::Mat tile(const std::vector<cv::Mat>& panels, int columns);
// Images stacked top to bottom (left-aligned) or side by side (top-aligned), on white.
cv::Mat stack_vertical(const std::vector<cv::Mat>& images);
cv::Mat stack_horizontal(const std::vector<cv::Mat>& images);

}  // namespace anisofit::charts
