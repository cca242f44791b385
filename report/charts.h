// Charts of the comparison report and of the benchmarks, drawn as SVG (report/svg.h).
//
// A Plot is one panel: a frame with ticks and labelled axes (linear or log), shaded regions,
// line and marker series, text labels in data coordinates, and a legend. A BarChart is grouped
// bars over named categories. The residual maps colour each sample by a diverging colour map
// (blue below zero, white at zero, red above) whose colour bar draw_colour_bar makes.
//
// Text is real text: labels say "θo (°)", "‖model − data‖", log ticks "10⁻³". Every series
// shows its name on hover, every marker and every hover point its title (SVG <title>, no
// script). A Figure is several panels sharing a title and a legend: the HTML page lays its
// panels out to fit the screen, compose() tiles them into one drawing for the .svg file.
// Nothing here knows of models or data: report/figures.cc turns fits and samples into series.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "report/svg.h"

namespace anisofit::charts {

using svg::Colour;
using svg::rgb;

enum class Scale { kLinear, kLog };

struct Axis {
  std::string label;            // quantity and unit, e.g. "θo (°)", "BRDF (1/sr)"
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
// smaller and larger powers as 10⁻⁵, 2×10⁻⁵ (log).
std::string tick_label(double value, Scale scale, double step);

enum class Stroke { kSolid, kDashed, kDotted };
enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond };

// A polyline and/or markers. Non-finite points break the line and draw no marker. Points
// outside the y range of a plot are drawn on its edge (a curve of zeros on a log axis runs
// along the floor); points outside the x range are left out.
struct Series {
  std::string name;  // legend entry and hover text of the line; empty: not in the legend
  std::vector<double> x, y;
  Colour colour = rgb(0, 0, 0);
  bool line = true;
  Stroke stroke = Stroke::kSolid;
  double thickness = 2.0;
  Marker marker = Marker::kNone;
  double marker_radius = 3.0;
  bool marker_filled = true;
  std::vector<Colour> point_colours;  // per-point marker fill; overrides colour
  Colour outline = svg::kNone;        // marker outline (kNone: none)
  double outline_thickness = 1.0;
  // Hover text per point ("" for none): the marker's title, or for a line without markers
  // an invisible spot at the point that shows it.
  std::vector<std::string> point_titles;
  // A spread per point (binned data: the range of the bin's values): when both are as long as
  // x, a vertical bar from y_low to y_high under each marker, in the series' colour.
  std::vector<double> y_low, y_high;
};

// A raster image (a data: URI) stretched over [x0, x1] x [y0, y1] in data coordinates, drawn
// above the grid and under the series: a density or a map binned from many samples.
struct Raster {
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  std::string href;
  bool pixelated = true;  // one block per cell, not smoothed
};

// A shaded area: the rectangle [x0, x1] x [y0, y1] in data coordinates (infinite bounds reach
// the frame), or the polygon given by `polygon` (data coordinates) when that is not empty.
struct Shade {
  double x0 = -std::numeric_limits<double>::infinity();
  double x1 = std::numeric_limits<double>::infinity();
  double y0 = -std::numeric_limits<double>::infinity();
  double y1 = std::numeric_limits<double>::infinity();
  std::vector<svg::Point> polygon;
  Colour colour = rgb(255, 220, 220);
  std::string name;  // legend entry (a filled square) and hover text; empty: none
};

enum class Align { kLeft, kCentre, kRight };

// Text at a point in data coordinates (the baseline's left end, centre or right end).
struct Label {
  double x = 0.0, y = 0.0;
  std::string text;
  Colour colour = rgb(60, 60, 60);
  double size = 12.0;
  Align align = Align::kLeft;
};

enum class LegendPlace { kNone, kTopRight, kTopLeft, kBottomRight, kBottomLeft };

struct Plot {
  double width = 480, height = 360;  // the whole panel, margins included
  std::string title;
  std::vector<std::string> notes;  // smaller lines under the title
  Axis x, y;
  bool frame = true;          // false: no frame, ticks or axis labels (polar plots)
  bool equal_aspect = false;  // one data unit is as long along x as along y
  bool grid = true;           // light grid lines at the ticks
  LegendPlace legend = LegendPlace::kTopRight;
  std::vector<Shade> shades;
  std::vector<Raster> rasters;
  std::vector<Series> series;  // drawn in order, later on top
  std::vector<Label> labels;
};

// Draws the panel. Throws Error for an empty or inverted range, or a log axis with min <= 0.
svg::Canvas draw(const Plot& plot);

// Grouped bars: for each category (along x) one bar per group, side by side.
struct BarGroup {
  std::string name;  // legend entry
  Colour colour;
  std::vector<double> values;  // one per category; NaN: no bar (e.g. no samples there)
};

struct BarChart {
  double width = 900, height = 380;
  std::string title;
  std::vector<std::string> notes;
  std::vector<std::string> categories;
  std::vector<std::string> category_notes;  // a second line under each category, may be empty
  std::vector<BarGroup> groups;
  Axis y;  // label, range and scale of the values; bars rise from y.min
  std::function<std::string(double)> value_label;  // text above each bar and on hover
  LegendPlace legend = LegendPlace::kTopLeft;
};

svg::Canvas draw(const BarChart& chart);
// The same bars laid out for a narrow screen, `width` wide: one block per category (its name
// and note on a line), under it one horizontal bar per group on the log or linear scale of
// chart.y (drawn along x, its ticks on top), the value to the right of each bar.
svg::Canvas draw_rows(const BarChart& chart, double width);

// Diverging colour map: t in [-1, 1] (clamped) from dark blue (-1) through white (0) to dark
// red (+1), perceptually ordered on each side, symmetric in lightness.
Colour diverging_colour(double t);

// Position in [-1, 1] of a signed value on a symmetric-log scale: linear within
// +-linear_width, logarithmic beyond, +-1 at +-limit (clamped). Lets one colour scale show
// both 1 % and 100 % residuals.
double symlog_position(double value, double linear_width, double limit);

// A vertical colour bar for a map t -> colour over t in [-1, 1] (top = +1): ticks at
// positions (in [-1, 1]) with their labels, and a rotated label on the right.
struct ColourBar {
  double width = 110, height = 360;
  std::string label;
  std::vector<double> positions;
  std::vector<std::string> tick_labels;
  std::function<Colour(double)> map = diverging_colour;
};

svg::Canvas draw_colour_bar(const ColourBar& bar);

// Legend entries of a figure whose panels share one legend.
struct LegendEntry {
  std::string name;
  Colour colour;
  bool line = true;
  Stroke stroke = Stroke::kSolid;
  double thickness = 2.0;
  Marker marker = Marker::kNone;
  bool marker_filled = true;
  Colour outline = svg::kNone;
  bool shade = false;  // a filled square (a Shade)
};

std::vector<LegendEntry> legend_entries(const Plot& plot);
// The entries laid out left to right in rows `width` wide.
svg::Canvas legend_strip(const std::vector<LegendEntry>& entries, double width);
// The symbol of one entry alone (for a legend written as HTML text beside it).
svg::Canvas legend_symbol(const LegendEntry& entry);

// A strip `width` wide holding a line of text (a figure's title), centred.
svg::Canvas title_strip(const std::string& text, double width, double size = 16.0);

// Panels laid out in rows of `columns`, each row as high as its tallest panel.
svg::Canvas tile(const std::vector<svg::Canvas>& panels, int columns);
// Drawings stacked top to bottom (left-aligned) or side by side (top-aligned).
svg::Canvas stack_vertical(const std::vector<svg::Canvas>& parts);
svg::Canvas stack_horizontal(const std::vector<svg::Canvas>& parts);

// Several panels with one title, one legend and an optional colour bar.
struct Figure {
  std::string title;
  std::string subtitle;
  std::vector<svg::Canvas> panels;
  // Drawn instead of `panels` on a narrow screen (the page's stylesheet chooses; empty: the
  // panels everywhere). The composed drawing uses `panels`.
  std::vector<svg::Canvas> narrow_panels;
  int columns = 3;  // of the composed drawing
  std::vector<LegendEntry> legend;
  svg::Canvas colour_bar;  // width 0: none
};

// The whole figure as one drawing (the .svg file): title, panels tiled, colour bar on the
// right, legend below.
svg::Canvas compose(const Figure& figure);

}  // namespace anisofit::charts
