#include "report/charts.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/format.h"

namespace anisofit::charts {
namespace {

using svg::Anchor;
using svg::Canvas;
using svg::Point;
using svg::TextStyle;

const Colour kBlack = rgb(0, 0, 0);
const Colour kGrid = rgb(232, 232, 232);
const Colour kText = rgb(30, 30, 30);
const Colour kNote = rgb(90, 90, 90);

constexpr double kTickSize = 11.0;
constexpr double kLabelSize = 12.5;
constexpr double kTitleSize = 14.0;
constexpr double kNoteSize = 11.0;
constexpr double kLegendSize = 12.0;

Anchor anchor_of(Align a) {
  return a == Align::kCentre ? Anchor::kMiddle
                             : (a == Align::kRight ? Anchor::kEnd : Anchor::kStart);
}

std::string dash_of(Stroke stroke, double thickness) {
  if (stroke == Stroke::kDashed) return "9 5";
  if (stroke == Stroke::kDotted) return "2 " + format_sig(3.0 + thickness, 3);
  return {};
}

void marker(Canvas& c, Point p, Marker m, double r, bool filled, Colour fill, Colour outline,
            double outline_width, const std::string& title) {
  const Colour f = filled ? fill : svg::kNone;
  const Colour o = !outline.none ? outline : (filled ? svg::kNone : fill);
  switch (m) {
    case Marker::kNone:
      return;
    case Marker::kCircle:
      c.circle(p, r, f, o, outline_width, title);
      return;
    case Marker::kSquare:
      c.polygon({{p.x - r, p.y - r}, {p.x + r, p.y - r}, {p.x + r, p.y + r}, {p.x - r, p.y + r}}, f,
                o, outline_width, title);
      return;
    case Marker::kTriangle:
      c.polygon(
          {{p.x, p.y - 1.2 * r}, {p.x + 1.1 * r, p.y + 0.8 * r}, {p.x - 1.1 * r, p.y + 0.8 * r}}, f,
          o, outline_width, title);
      return;
    case Marker::kDiamond:
      c.polygon(
          {{p.x, p.y - 1.3 * r}, {p.x + 1.3 * r, p.y}, {p.x, p.y + 1.3 * r}, {p.x - 1.3 * r, p.y}},
          f, o, outline_width, title);
      return;
  }
}

struct Area {
  double x = 0, y = 0, w = 0, h = 0;
};

// Data to drawing coordinates inside the plot area.
struct Transform {
  Area area;
  Axis x, y;
  static double u(const Axis& a, double v) {
    if (a.scale == Scale::kLog)
      return (std::log10(v) - std::log10(a.min)) / (std::log10(a.max) - std::log10(a.min));
    return (v - a.min) / (a.max - a.min);
  }
  double px(double v) const { return area.x + u(x, v) * area.w; }
  double py(double v) const { return area.y + area.h - u(y, v) * area.h; }
  double py_clamped(double v) const {
    if (y.scale == Scale::kLog && !(v > 0.0)) return area.y + area.h;
    return std::clamp(py(v), area.y, area.y + area.h);
  }
  double px_clamped(double v) const {
    if (x.scale == Scale::kLog && !(v > 0.0)) return area.x;
    return std::clamp(px(v), area.x, area.x + area.w);
  }
  bool x_inside(double v) const {
    const double lo = std::min(x.min, x.max), hi = std::max(x.min, x.max);
    const double eps = 1e-9 * (hi - lo);
    return v >= lo - eps && v <= hi + eps;
  }
};

void check_axis(const Axis& a, const char* which) {
  if (!std::isfinite(a.min) || !std::isfinite(a.max) || !(a.max > a.min)) {
    throw Error(std::string("chart: empty or inverted ") + which + " range");
  }
  if (a.scale == Scale::kLog && !(a.min > 0.0)) {
    throw Error(std::string("chart: log ") + which + " axis needs a positive minimum");
  }
}

std::vector<double> axis_ticks(const Axis& a) {
  if (!a.ticks.empty()) return a.ticks;
  return a.scale == Scale::kLog ? log_ticks(a.min, a.max) : linear_ticks(a.min, a.max);
}

std::vector<std::string> axis_tick_labels(const Axis& a, const std::vector<double>& ticks) {
  if (!a.tick_labels.empty()) return a.tick_labels;
  const double step = ticks.size() >= 2 ? std::abs(ticks[1] - ticks[0]) : 1.0;
  std::vector<std::string> labels;
  for (double t : ticks) labels.push_back(tick_label(t, a.scale, step));
  return labels;
}

void draw_symbol(Canvas& c, const LegendEntry& e, Point left_mid, double length) {
  if (e.shade) {
    c.rect(left_mid.x, left_mid.y - 6, length, 12, e.colour, rgb(170, 170, 170), 1);
    return;
  }
  if (e.line) {
    c.polyline({left_mid, {left_mid.x + length, left_mid.y}}, e.colour, e.thickness,
               dash_of(e.stroke, e.thickness));
  }
  if (e.marker != Marker::kNone) {
    marker(c, {left_mid.x + length / 2, left_mid.y}, e.marker, 4, e.marker_filled, e.colour,
           e.outline, e.outline.none ? 1 : 1.5, {});
  }
}

constexpr double kSymbol = 28.0;
constexpr double kLegendRow = 19.0;

void legend_box(Canvas& c, const std::vector<LegendEntry>& entries, const Area& area,
                LegendPlace place) {
  if (entries.empty() || place == LegendPlace::kNone) return;
  double text_w = 0;
  for (const LegendEntry& e : entries)
    text_w = std::max(text_w, svg::text_width(e.name, kLegendSize));
  const double w = kSymbol + 18 + text_w;
  const double h = kLegendRow * entries.size() + 6;
  const bool right = place == LegendPlace::kTopRight || place == LegendPlace::kBottomRight;
  const bool top = place == LegendPlace::kTopRight || place == LegendPlace::kTopLeft;
  const double x0 = right ? area.x + area.w - w - 6 : area.x + 6;
  const double y0 = top ? area.y + 6 : area.y + area.h - h - 6;
  c.rect(x0, y0, w, h, rgb(255, 255, 255), rgb(180, 180, 180), 1, {}, 0.85);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yc = y0 + 3 + kLegendRow * (i + 0.5);
    draw_symbol(c, entries[i], {x0 + 6, yc}, kSymbol);
    c.text({x0 + 12 + kSymbol, yc + 4}, entries[i].name, {kLegendSize, kText});
  }
}

// Title and note lines centred at x_centre; returns the height they take.
double heading(Canvas* c, const std::string& title, const std::vector<std::string>& notes,
               double x_centre) {
  double y = 4;
  if (!title.empty()) {
    y += kTitleSize + 2;
    if (c) c->text({x_centre, y}, title, {kTitleSize, kText, Anchor::kMiddle, true});
    y += 4;
  }
  for (const std::string& n : notes) {
    y += kNoteSize + 3;
    if (c) c->text({x_centre, y}, n, {kNoteSize, kNote, Anchor::kMiddle});
  }
  return y + 8;
}

void frame_and_ticks(Canvas& c, const Transform& t, bool grid, bool x_ticks = true) {
  const Area& a = t.area;
  const std::vector<double> xt = axis_ticks(t.x), yt = axis_ticks(t.y);
  const std::vector<std::string> xl = axis_tick_labels(t.x, xt), yl = axis_tick_labels(t.y, yt);
  if (x_ticks) {
    for (std::size_t i = 0; i < xt.size(); ++i) {
      if (!t.x_inside(xt[i])) continue;
      const double x = t.px(xt[i]);
      if (grid) c.line({x, a.y}, {x, a.y + a.h}, kGrid, 1);
      c.line({x, a.y + a.h}, {x, a.y + a.h + 5}, kBlack, 1);
      if (i < xl.size())
        c.text({x, a.y + a.h + 8 + kTickSize}, xl[i], {kTickSize, kText, Anchor::kMiddle});
    }
  }
  const double lo = std::min(t.y.min, t.y.max), hi = std::max(t.y.min, t.y.max);
  for (std::size_t i = 0; i < yt.size(); ++i) {
    if (yt[i] < lo - 1e-9 * (hi - lo) || yt[i] > hi + 1e-9 * (hi - lo)) continue;
    const double y = t.py(yt[i]);
    if (grid) c.line({a.x, y}, {a.x + a.w, y}, kGrid, 1);
    c.line({a.x - 5, y}, {a.x, y}, kBlack, 1);
    if (i < yl.size()) c.text({a.x - 8, y + 4}, yl[i], {kTickSize, kText, Anchor::kEnd});
  }
}

double y_tick_label_width(const Axis& y) {
  const std::vector<double> ticks = axis_ticks(y);
  const std::vector<std::string> labels = axis_tick_labels(y, ticks);
  double w = 0;
  for (const std::string& l : labels) w = std::max(w, svg::text_width(l, kTickSize));
  return w;
}

std::string superscript(int e) {
  static const char* kDigits[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string s = e < 0 ? "⁻" : "";
  const std::string digits = std::to_string(std::abs(e));
  for (char d : digits) s += kDigits[d - '0'];
  return s;
}

}  // namespace

std::vector<double> linear_ticks(double min, double max, int target) {
  std::vector<double> ticks;
  if (!(max > min) || !std::isfinite(min) || !std::isfinite(max)) return ticks;
  const double raw = (max - min) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * 0.999) {
      step = m * mag;
      break;
    }
  }
  const double first = std::ceil(min / step - 1e-9) * step;
  for (int k = 0;; ++k) {
    double v = first + k * step;
    if (v > max + 1e-9 * step) break;
    if (std::abs(v) < 1e-12 * step) v = 0.0;
    ticks.push_back(v);
    if (k > 1000) break;
  }
  return ticks;
}

std::vector<double> log_ticks(double min, double max) {
  std::vector<double> ticks;
  if (!(min > 0.0) || !(max > min)) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(min) + 1e-9));
  const int k1 = static_cast<int>(std::ceil(std::log10(max) - 1e-9));
  int decades_inside = 0;
  for (int k = k0; k <= k1; ++k) {
    const double v = std::pow(10.0, k);
    if (v >= min * (1 - 1e-9) && v <= max * (1 + 1e-9)) ++decades_inside;
  }
  const bool fine = decades_inside < 2;
  // Far more than a dozen decades: label every second or third one.
  const int stride = std::max(1, (k1 - k0) / 8 + ((k1 - k0) > 8 ? 1 : 0));
  for (int k = k0; k <= k1; ++k) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      if (m == 1.0 && !fine && (k - k0) % stride != 0) continue;
      const double v = m * std::pow(10.0, k);
      if (v >= min * (1 - 1e-9) && v <= max * (1 + 1e-9)) ticks.push_back(v);
    }
  }
  return ticks;
}

std::string tick_label(double value, Scale scale, double step) {
  if (scale == Scale::kLog) {
    const double k = std::log10(value);
    if (k < -2.5 || k > 3.5) {
      const int e = static_cast<int>(std::floor(k + 1e-9));
      const double m = value / std::pow(10.0, e);
      const std::string power = "10" + superscript(e);
      if (std::abs(m - 1.0) < 1e-6) return power;
      return format_fixed(m, 0) + "×" + power;
    }
    return format_sig(value, 6);
  }
  // Data far from 1 in its units (values of 1e40, or steps of 1e-9) would need dozens of
  // digits in fixed notation, wider than the chart: a power of ten instead, "2.5×10⁴⁰".
  if (value != 0.0 && (std::fabs(value) >= 1e7 || (step > 0.0 && step < 1e-6))) {
    const int e = static_cast<int>(std::floor(std::log10(std::fabs(value)) + 1e-9));
    const double m = value / std::pow(10.0, e);
    std::string mantissa = format_sig(std::fabs(m), 3);
    std::string s = std::abs(std::fabs(m) - 1.0) < 1e-6 ? "10" + superscript(e)
                                                        : mantissa + "×10" + superscript(e);
    return (m < 0 ? "−" : "") + s;
  }
  int decimals = 0;
  if (step > 0.0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (step > 0.0 && std::abs(step * std::pow(10.0, decimals) -
                             std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;  // steps of 2.5 units of the last place
  }
  std::string s = format_fixed(value, std::min(decimals, 8));
  if (s.starts_with('-') && std::stod(s) == 0.0) s.erase(0, 1);
  if (s.starts_with('-')) s.replace(0, 1, "−");
  return s;
}

std::vector<LegendEntry> legend_entries(const Plot& plot) {
  std::vector<LegendEntry> entries;
  for (const Shade& s : plot.shades) {
    if (s.name.empty()) continue;
    LegendEntry e;
    e.name = s.name;
    e.colour = s.colour;
    e.shade = true;
    entries.push_back(e);
  }
  for (const Series& s : plot.series) {
    if (s.name.empty()) continue;
    LegendEntry e;
    e.name = s.name;
    e.colour = s.point_colours.empty() ? s.colour : s.point_colours.front();
    e.line = s.line;
    e.stroke = s.stroke;
    e.thickness = s.thickness;
    e.marker = s.marker;
    e.marker_filled = s.marker_filled;
    e.outline = s.outline;
    entries.push_back(e);
  }
  return entries;
}

Canvas draw(const Plot& plot) {
  check_axis(plot.x, "x");
  check_axis(plot.y, "y");
  Canvas c(plot.width, plot.height);
  const double top = heading(nullptr, plot.title, plot.notes, 0);
  const double left = plot.frame ? 4 + kLabelSize + 10 + y_tick_label_width(plot.y) + 10 : 10;
  const double bottom = plot.frame ? 8 + kLabelSize + 10 + kTickSize + 12 : 10;
  const double right = 14;
  Area area{left, top, plot.width - left - right, plot.height - top - bottom};
  if (area.w < 20 || area.h < 20) throw Error("chart: panel too small for its labels");
  if (plot.equal_aspect) {
    const double sx = (plot.x.max - plot.x.min), sy = (plot.y.max - plot.y.min);
    const double unit = std::min(area.w / sx, area.h / sy);
    const double w = unit * sx, h = unit * sy;
    area = Area{area.x + (area.w - w) / 2, area.y + (area.h - h) / 2, w, h};
  }
  const Transform t{area, plot.x, plot.y};
  heading(&c, plot.title, plot.notes, plot.width / 2);

  for (const Shade& s : plot.shades) {
    if (!s.polygon.empty()) {
      std::vector<Point> poly;
      for (const Point& p : s.polygon) poly.push_back({t.px(p.x), t.py(p.y)});
      c.polygon(poly, s.colour, svg::kNone, 1, s.name);
      continue;
    }
    const double x0 = std::isfinite(s.x0) ? t.px_clamped(s.x0) : area.x;
    const double x1 = std::isfinite(s.x1) ? t.px_clamped(s.x1) : area.x + area.w;
    const double y0 = std::isfinite(s.y0) ? t.py_clamped(s.y0) : area.y + area.h;
    const double y1 = std::isfinite(s.y1) ? t.py_clamped(s.y1) : area.y;
    if (std::abs(x1 - x0) > 0 && std::abs(y1 - y0) > 0)
      c.rect(std::min(x0, x1), std::min(y0, y1), std::abs(x1 - x0), std::abs(y1 - y0), s.colour,
             svg::kNone, 1, s.name);
  }
  if (plot.frame) frame_and_ticks(c, t, plot.grid);
  for (const Raster& r : plot.rasters) {
    const double x0 = t.px(r.x0), x1 = t.px(r.x1), y0 = t.py(r.y0), y1 = t.py(r.y1);
    c.image(std::min(x0, x1), std::min(y0, y1), std::abs(x1 - x0), std::abs(y1 - y0), r.href,
            r.pixelated);
  }

  for (const Series& s : plot.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    auto title_of = [&](std::size_t i) -> std::string {
      return i < s.point_titles.size() ? s.point_titles[i] : std::string();
    };
    if (s.y_low.size() == s.x.size() && s.y_high.size() == s.x.size()) {
      std::vector<std::pair<Point, Point>> bars;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !t.x_inside(s.x[i])) continue;
        const double x = t.px(s.x[i]);
        bars.push_back({{x, t.py_clamped(s.y_low[i])}, {x, t.py_clamped(s.y_high[i])}});
      }
      c.segments(bars, s.colour, 1.2);
    }
    if (s.line) {
      std::vector<Point> run;
      const std::string dash = dash_of(s.stroke, s.thickness);
      auto flush = [&] {
        c.polyline(run, s.colour, s.thickness, dash, s.name);
        run.clear();
      };
      for (std::size_t i = 0; i < n; ++i) {
        const bool ok = std::isfinite(s.x[i]) && t.x_inside(s.x[i]) &&
                        (std::isfinite(s.y[i]) || (plot.y.scale == Scale::kLog && s.y[i] == 0.0));
        if (!ok) {
          flush();
          continue;
        }
        run.push_back({t.px(s.x[i]), t.py_clamped(s.y[i])});
      }
      flush();
      if (s.marker == Marker::kNone) {
        for (std::size_t i = 0; i < n; ++i) {
          const std::string title = title_of(i);
          if (title.empty() || !std::isfinite(s.x[i]) || !t.x_inside(s.x[i])) continue;
          c.hover_spot({t.px(s.x[i]), t.py_clamped(s.y[i])}, std::max(4.0, s.thickness + 2), title);
        }
      }
    }
    if (s.marker != Marker::kNone) {
      // Plain filled circles without hover text: one path per colour (dense scatter).
      std::vector<std::pair<Colour, std::vector<Point>>> plain;
      const bool batch = s.marker == Marker::kCircle && s.marker_filled && s.outline.none;
      for (std::size_t i = 0; i < n; ++i) {
        if (!batch || !title_of(i).empty()) continue;
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !t.x_inside(s.x[i])) continue;
        const Colour fill = i < s.point_colours.size() ? s.point_colours[i] : s.colour;
        auto it = std::find_if(plain.begin(), plain.end(),
                               [&](const auto& g) { return g.first == fill; });
        if (it == plain.end()) it = plain.insert(plain.end(), {fill, {}});
        it->second.push_back({t.px(s.x[i]), t.py_clamped(s.y[i])});
      }
      for (const auto& [fill, points] : plain) c.circles(points, s.marker_radius, fill);
      for (std::size_t i = 0; i < n; ++i) {
        if (batch && title_of(i).empty()) continue;
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !t.x_inside(s.x[i])) continue;
        const Colour fill = i < s.point_colours.size() ? s.point_colours[i] : s.colour;
        marker(c, {t.px(s.x[i]), t.py_clamped(s.y[i])}, s.marker, s.marker_radius, s.marker_filled,
               fill, s.outline, s.outline_thickness, title_of(i));
      }
    }
  }
  for (const Label& l : plot.labels) {
    c.text({t.px(l.x), t.py(l.y)}, l.text, {l.size, l.colour, anchor_of(l.align)});
  }
  if (plot.frame) {
    c.rect(area.x, area.y, area.w, area.h, svg::kNone, kBlack, 1);
    c.text({area.x + area.w / 2, plot.height - 8}, plot.x.label,
           {kLabelSize, kText, Anchor::kMiddle});
    const Point at{4 + kLabelSize, area.y + area.h / 2};
    c.text(at, plot.y.label, {kLabelSize, kText, Anchor::kMiddle, false, -90});
  }
  legend_box(c, legend_entries(plot), area, plot.legend);
  return c;
}

Canvas draw(const BarChart& chart) {
  check_axis(chart.y, "y");
  Canvas c(chart.width, chart.height);
  const double top = heading(nullptr, chart.title, chart.notes, 0);
  const bool notes = std::any_of(chart.category_notes.begin(), chart.category_notes.end(),
                                 [](const std::string& s) { return !s.empty(); });
  const double left = 4 + kLabelSize + 10 + y_tick_label_width(chart.y) + 10;
  const double bottom = 10 + 2 * (kTickSize + 8) + (notes ? kTickSize + 8 : 0);
  const Area area{left, top, chart.width - left - 14, chart.height - top - bottom};
  if (area.w < 40 || area.h < 40) throw Error("chart: bar chart too small");
  Axis x;
  x.min = 0.0;
  x.max = std::max<double>(1.0, static_cast<double>(chart.categories.size()));
  const Transform t{area, x, chart.y};
  heading(&c, chart.title, chart.notes, chart.width / 2);
  frame_and_ticks(c, t, true, /*x_ticks=*/false);

  const int n_groups = std::max<int>(1, static_cast<int>(chart.groups.size()));
  const double slot = area.w / std::max<std::size_t>(chart.categories.size(), 1);
  const double bar_w = slot * 0.8 / n_groups;
  const double floor_y = area.y + area.h;
  for (std::size_t k = 0; k < chart.categories.size(); ++k) {
    const double x0 = area.x + slot * k + slot * 0.1;
    for (int g = 0; g < static_cast<int>(chart.groups.size()); ++g) {
      const BarGroup& group = chart.groups[g];
      if (k >= group.values.size() || !std::isfinite(group.values[k])) continue;
      const double v = group.values[k];
      const double y = t.py_clamped(v);
      const std::string text = chart.value_label ? chart.value_label(v) : std::string();
      c.rect(x0 + g * bar_w + 1, y, bar_w - 2, floor_y - y, group.colour, rgb(80, 80, 80), 1,
             group.name + ", " + chart.categories[k] + (text.empty() ? "" : ": " + text));
      if (text.empty()) continue;
      const double size = 10.0;
      if (svg::text_width(text, size) <= bar_w + 6) {
        c.text({x0 + (g + 0.5) * bar_w, y - 4}, text, {size, kText, Anchor::kMiddle});
      } else {
        // Too narrow for the text: write it upwards from the top of the bar.
        c.text({x0 + (g + 0.5) * bar_w + 3.5, y - 4}, text,
               {size, kText, Anchor::kStart, false, -90});
      }
    }
    const double xc = area.x + slot * (k + 0.5);
    c.text({xc, area.y + area.h + 8 + kTickSize}, chart.categories[k],
           {kTickSize + 1, kText, Anchor::kMiddle});
    if (k < chart.category_notes.size() && !chart.category_notes[k].empty()) {
      c.text({xc, area.y + area.h + 16 + 2 * kTickSize}, chart.category_notes[k],
             {kNoteSize, kNote, Anchor::kMiddle});
    }
  }
  c.rect(area.x, area.y, area.w, area.h, svg::kNone, kBlack, 1);
  c.text({4 + kLabelSize, area.y + area.h / 2}, chart.y.label,
         {kLabelSize, kText, Anchor::kMiddle, false, -90});
  std::vector<LegendEntry> entries;
  for (const BarGroup& g : chart.groups) {
    LegendEntry e;
    e.name = g.name;
    e.colour = g.colour;
    e.shade = true;
    entries.push_back(e);
  }
  legend_box(c, entries, area, chart.legend);
  return c;
}

Canvas draw_rows(const BarChart& chart, double width) {
  check_axis(chart.y, "y");
  constexpr double kBar = 12.0, kGap = 3.0, kCategory = 20.0, kValueRoom = 56.0;
  const std::size_t n_groups = chart.groups.size();
  const double top = heading(nullptr, chart.title, chart.notes, 0);
  const double axis_y = top + kTickSize + 10;  // the ticks' line, labels above it
  const double block = kCategory + n_groups * (kBar + kGap) + 8;
  const double height = axis_y + 4 + block * chart.categories.size() + 26;
  Canvas c(width, height);
  heading(&c, chart.title, chart.notes, width / 2);
  const Area area{8, axis_y, width - 8 - kValueRoom, height - axis_y - 26};
  if (area.w < 60) throw Error("chart: bar rows too narrow");
  Axis y;  // any: the transform reads x only
  const Transform t{area, chart.y, y};
  const std::vector<double> ticks = axis_ticks(chart.y);
  const std::vector<std::string> labels = axis_tick_labels(chart.y, ticks);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    if (!t.x_inside(ticks[i])) continue;
    const double x = t.px(ticks[i]);
    c.line({x, area.y}, {x, area.y + area.h}, kGrid, 1);
    c.line({x, area.y - 4}, {x, area.y}, kBlack, 1);
    if (i < labels.size()) c.text({x, area.y - 6}, labels[i], {kTickSize, kText, Anchor::kMiddle});
  }
  c.line({area.x, area.y}, {area.x + area.w, area.y}, kBlack, 1);
  double y0 = area.y + 4;
  for (std::size_t k = 0; k < chart.categories.size(); ++k, y0 += block) {
    std::string name = chart.categories[k];
    if (k < chart.category_notes.size() && !chart.category_notes[k].empty())
      name += " · " + chart.category_notes[k];
    c.text({area.x, y0 + kCategory - 6}, name, {kLegendSize, kText, Anchor::kStart, true});
    for (std::size_t g = 0; g < n_groups; ++g) {
      const BarGroup& group = chart.groups[g];
      const double yb = y0 + kCategory + g * (kBar + kGap);
      if (k >= group.values.size() || !std::isfinite(group.values[k])) continue;
      const double v = group.values[k];
      const double x1 = std::clamp(t.px(chart.y.scale == Scale::kLog && !(v > 0) ? chart.y.min : v),
                                   area.x, area.x + area.w);
      const std::string text = chart.value_label ? chart.value_label(v) : std::string();
      c.rect(area.x, yb, std::max(x1 - area.x, 1.0), kBar, group.colour, rgb(80, 80, 80), 1,
             group.name + ", " + chart.categories[k] + (text.empty() ? "" : ": " + text));
      if (!text.empty()) c.text({x1 + 4, yb + kBar - 2}, text, {kTickSize, kText});
    }
  }
  c.text({area.x + area.w / 2, height - 8}, chart.y.label, {kLabelSize, kText, Anchor::kMiddle});
  return c;
}

Colour diverging_colour(double t) {
  // Control points (R, G, B) at t = -1, -0.5, 0, 0.5, 1: a cool-to-warm map whose two
  // halves fall equally in lightness from white.
  static const double kStops[5][3] = {
      {33, 64, 154}, {120, 165, 218}, {247, 247, 247}, {232, 137, 110}, {165, 20, 35}};
  if (!std::isfinite(t)) return rgb(128, 128, 128);
  const double u = (std::clamp(t, -1.0, 1.0) + 1.0) * 2.0;  // [0, 4]
  const int i = std::min(3, static_cast<int>(std::floor(u)));
  const double f = u - i;
  double v[3];
  for (int k = 0; k < 3; ++k) v[k] = kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k]);
  return rgb(static_cast<int>(std::lround(v[0])), static_cast<int>(std::lround(v[1])),
             static_cast<int>(std::lround(v[2])));
}

double symlog_position(double value, double linear_width, double limit) {
  if (!std::isfinite(value)) return value > 0 ? 1.0 : (value < 0 ? -1.0 : 0.0);
  const double top = std::log1p(limit / linear_width);
  const double p = std::log1p(std::abs(value) / linear_width) / top;
  return std::copysign(std::min(p, 1.0), value);
}

Canvas draw_colour_bar(const ColourBar& bar) {
  Canvas c(bar.width, bar.height);
  const double y0 = 20, y1 = bar.height - 20;
  const double x0 = 12, x1 = 32;
  constexpr int kSteps = 96;
  for (int i = 0; i < kSteps; ++i) {
    const double t = 1.0 - 2.0 * (i + 0.5) / kSteps;
    const double ya = y0 + (y1 - y0) * i / kSteps;
    c.rect(x0, ya, x1 - x0, (y1 - y0) / kSteps + 0.6, bar.map(t));
  }
  c.rect(x0, y0, x1 - x0, y1 - y0, svg::kNone, kBlack, 1);
  double label_w = 0;
  for (std::size_t i = 0; i < bar.positions.size(); ++i) {
    const double y = y0 + (1.0 - bar.positions[i]) / 2.0 * (y1 - y0);
    c.line({x1, y}, {x1 + 4, y}, kBlack, 1);
    if (i < bar.tick_labels.size()) {
      c.text({x1 + 7, y + 4}, bar.tick_labels[i], {kTickSize, kText});
      label_w = std::max(label_w, svg::text_width(bar.tick_labels[i], kTickSize));
    }
  }
  const double label_x = std::min(bar.width - 6, x1 + 7 + label_w + 14);
  c.text({label_x, (y0 + y1) / 2}, bar.label, {kLabelSize, kText, Anchor::kMiddle, false, -90});
  return c;
}

Canvas legend_symbol(const LegendEntry& entry) {
  Canvas c(kSymbol + 4, 14);
  draw_symbol(c, entry, {2, 7}, kSymbol);
  return c;
}

Canvas legend_strip(const std::vector<LegendEntry>& entries, double width) {
  const double row = kLegendRow + 4;
  std::vector<std::pair<Point, const LegendEntry*>> placed;
  double x = 12, y = 8;
  int rows = 1;
  for (const LegendEntry& e : entries) {
    const double w = kSymbol + 10 + svg::text_width(e.name, kLegendSize) + 22;
    if (x + w > width - 8 && x > 12) {
      x = 12;
      y += row;
      ++rows;
    }
    placed.push_back({{x, y}, &e});
    x += w;
  }
  Canvas c(width, rows * row + 16);
  for (const auto& [at, e] : placed) {
    const double yc = at.y + row / 2.0;
    draw_symbol(c, *e, {at.x, yc}, kSymbol);
    c.text({at.x + kSymbol + 8, yc + 4}, e->name, {kLegendSize, kText});
  }
  return c;
}

Canvas title_strip(const std::string& text, double width, double size) {
  Canvas c(width, size + 16);
  c.text({width / 2, 8 + size}, text, {size, kText, Anchor::kMiddle, true});
  return c;
}

Canvas stack_vertical(const std::vector<Canvas>& parts) {
  double w = 0, h = 0;
  for (const Canvas& p : parts) w = std::max(w, p.width()), h += p.height();
  Canvas out(std::max(w, 1.0), std::max(h, 1.0));
  double y = 0;
  for (const Canvas& p : parts) {
    out.place(p, 0, y);
    y += p.height();
  }
  return out;
}

Canvas stack_horizontal(const std::vector<Canvas>& parts) {
  double w = 0, h = 0;
  for (const Canvas& p : parts) w += p.width(), h = std::max(h, p.height());
  Canvas out(std::max(w, 1.0), std::max(h, 1.0));
  double x = 0;
  for (const Canvas& p : parts) {
    out.place(p, x, 0);
    x += p.width();
  }
  return out;
}

Canvas tile(const std::vector<Canvas>& panels, int columns) {
  columns = std::max(columns, 1);
  std::vector<Canvas> rows;
  for (std::size_t i = 0; i < panels.size(); i += columns) {
    std::vector<Canvas> row(panels.begin() + i,
                            panels.begin() + std::min(panels.size(), i + columns));
    rows.push_back(stack_horizontal(row));
  }
  return stack_vertical(rows);
}

Canvas compose(const Figure& f) {
  Canvas grid = tile(f.panels, f.columns);
  if (f.colour_bar.width() > 0) grid = stack_horizontal({grid, f.colour_bar});
  std::vector<Canvas> parts;
  if (!f.title.empty()) parts.push_back(title_strip(f.title, grid.width(), 16));
  if (!f.subtitle.empty()) parts.push_back(title_strip(f.subtitle, grid.width(), 12));
  parts.push_back(grid);
  if (!f.legend.empty()) parts.push_back(legend_strip(f.legend, grid.width()));
  return stack_vertical(parts);
}

}  // namespace anisofit::charts
