#include "report/charts.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace anisofit::charts {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShift = 3;  // sub-pixel bits of cv::line and cv::circle coordinates
constexpr double kSub = 1 << kShift;
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(232, 232, 232);
const cv::Scalar kText(30, 30, 30);
const cv::Scalar kNote(90, 90, 90);

constexpr double kTickScale = 0.42;
constexpr double kLabelScale = 0.48;
constexpr double kTitleScale = 0.52;
constexpr double kNoteScale = 0.40;
constexpr double kLegendScale = 0.42;

bool is_colour(const cv::Scalar& c) { return c[0] >= 0.0; }

cv::Size text_size(const std::string& text, double scale, int* baseline = nullptr) {
  int b = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, 1, &b);
  if (baseline) *baseline = b;
  return s;
}

// Text whose baseline starts (kLeft), is centred (kCentre) or ends (kRight) at `at`.
void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale,
              const cv::Scalar& colour, Align align = Align::kLeft, int thickness = 1) {
  const cv::Size s = text_size(text, scale);
  if (align == Align::kCentre) at.x -= s.width / 2;
  if (align == Align::kRight) at.x -= s.width;
  cv::putText(img, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Text rotated a quarter turn counter-clockwise, its centre at `centre`.
void put_vertical_text(cv::Mat& img, const std::string& text, cv::Point centre, double scale,
                       const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size s = text_size(text, scale, &baseline);
  cv::Mat strip(s.height + baseline + 4, s.width + 4, CV_8UC3, kWhite);
  cv::putText(strip, text, cv::Point(2, s.height + 2), kFont, scale, colour, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect r(centre.x - turned.cols / 2, centre.y - turned.rows / 2, turned.cols, turned.rows);
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() == 0) return;
  cv::Mat dst = img(r);
  cv::Mat src = turned(cv::Rect(r.x - (centre.x - turned.cols / 2),
                                r.y - (centre.y - turned.rows / 2), r.width, r.height));
  cv::min(dst, src, dst);  // dark text over whatever is there
}

cv::Point sub_point(double x, double y) {
  return cv::Point(static_cast<int>(std::lround(x * kSub)),
                   static_cast<int>(std::lround(y * kSub)));
}

void line_segment(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int thickness) {
  cv::line(img, sub_point(a.x, a.y), sub_point(b.x, b.y), c, thickness, cv::LINE_AA, kShift);
}

// A polyline in pixel coordinates with a dash pattern carried across its vertices.
void polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour,
              int thickness, Stroke stroke) {
  if (pts.size() < 2) return;
  if (stroke == Stroke::kSolid) {
    for (std::size_t i = 1; i < pts.size(); ++i)
      line_segment(img, pts[i - 1], pts[i], colour, thickness);
    return;
  }
  const double on = stroke == Stroke::kDashed ? 9.0 : 2.0;
  const double off = stroke == Stroke::kDashed ? 5.0 : 4.0 + thickness;
  bool drawing = true;
  double left = on;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    cv::Point2d a = pts[i - 1];
    const cv::Point2d b = pts[i];
    double length = std::hypot(b.x - a.x, b.y - a.y);
    while (length > 0.0) {
      const double step = std::min(left, length);
      const cv::Point2d e = a + (b - a) * (step / length);
      if (drawing) line_segment(img, a, e, colour, thickness);
      a = e;
      length -= step;
      left -= step;
      if (left <= 1e-9) {
        drawing = !drawing;
        left = drawing ? on : off;
      }
    }
  }
}

void draw_marker(cv::Mat& img, cv::Point2d p, Marker marker, int radius, bool filled,
                 const cv::Scalar& fill, const cv::Scalar& outline, int outline_thickness) {
  const double r = radius;
  std::vector<cv::Point> poly;
  switch (marker) {
    case Marker::kNone:
      return;
    case Marker::kCircle:
      if (filled)
        cv::circle(img, sub_point(p.x, p.y), static_cast<int>(r * kSub), fill, cv::FILLED,
                   cv::LINE_AA, kShift);
      if (is_colour(outline) || !filled) {
        cv::circle(img, sub_point(p.x, p.y), static_cast<int>(r * kSub),
                   is_colour(outline) ? outline : fill, std::max(1, outline_thickness), cv::LINE_AA,
                   kShift);
      }
      return;
    case Marker::kSquare:
      poly = {sub_point(p.x - r, p.y - r), sub_point(p.x + r, p.y - r), sub_point(p.x + r, p.y + r),
              sub_point(p.x - r, p.y + r)};
      break;
    case Marker::kTriangle:
      poly = {sub_point(p.x, p.y - 1.2 * r), sub_point(p.x + 1.1 * r, p.y + 0.8 * r),
              sub_point(p.x - 1.1 * r, p.y + 0.8 * r)};
      break;
    case Marker::kDiamond:
      poly = {sub_point(p.x, p.y - 1.3 * r), sub_point(p.x + 1.3 * r, p.y),
              sub_point(p.x, p.y + 1.3 * r), sub_point(p.x - 1.3 * r, p.y)};
      break;
  }
  const cv::Point* pp = poly.data();
  const int n = static_cast<int>(poly.size());
  if (filled) cv::fillPoly(img, &pp, &n, 1, fill, cv::LINE_AA, kShift);
  if (is_colour(outline) || !filled) {
    cv::polylines(img, &pp, &n, 1, true, is_colour(outline) ? outline : fill,
                  std::max(1, outline_thickness), cv::LINE_AA, kShift);
  }
}

// Maps data coordinates to pixels of the whole panel.
struct Transform {
  cv::Rect area;
  Axis x, y;
  double fx(double v) const { return x.scale == Scale::kLog ? std::log10(v) : v; }
  double fy(double v) const { return y.scale == Scale::kLog ? std::log10(v) : v; }
  double px(double v) const {
    return area.x + (fx(v) - fx(x.min)) / (fx(x.max) - fx(x.min)) * area.width;
  }
  double py(double v) const {
    return area.y + area.height - (fy(v) - fy(y.min)) / (fy(y.max) - fy(y.min)) * area.height;
  }
  // y clamped into the axis (a log axis sends values <= 0 to its floor).
  double py_clamped(double v) const {
    if (y.scale == Scale::kLog && !(v > 0.0)) return area.y + area.height;
    return std::clamp(py(v), static_cast<double>(area.y),
                      static_cast<double>(area.y + area.height));
  }
  double px_clamped(double v) const {
    if (x.scale == Scale::kLog && !(v > 0.0)) return area.x;
    return std::clamp(px(v), static_cast<double>(area.x), static_cast<double>(area.x + area.width));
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

// Legend box (entries stacked) drawn inside `area` at a corner.
void draw_legend_box(cv::Mat& img, const std::vector<LegendEntry>& entries, const cv::Rect& area,
                     LegendPlace place);

int legend_row_height() { return text_size("Ag", kLegendScale).height + 9; }

void draw_legend_symbol(cv::Mat& img, const LegendEntry& e, cv::Point2d left_mid, double length) {
  if (e.shade) {
    cv::rectangle(img,
                  cv::Rect(static_cast<int>(left_mid.x), static_cast<int>(left_mid.y - 6),
                           static_cast<int>(length), 12),
                  e.colour, cv::FILLED);
    cv::rectangle(img,
                  cv::Rect(static_cast<int>(left_mid.x), static_cast<int>(left_mid.y - 6),
                           static_cast<int>(length), 12),
                  cv::Scalar(170, 170, 170), 1);
    return;
  }
  if (e.line) {
    polyline(img, {left_mid, left_mid + cv::Point2d(length, 0)}, e.colour, e.thickness, e.stroke);
  }
  if (e.marker != Marker::kNone) {
    draw_marker(img, left_mid + cv::Point2d(length / 2, 0), e.marker, 4, e.marker_filled, e.colour,
                e.outline, e.outline.val[0] >= 0 ? 2 : 1);
  }
}

void draw_legend_box(cv::Mat& img, const std::vector<LegendEntry>& entries, const cv::Rect& area,
                     LegendPlace place) {
  if (entries.empty() || place == LegendPlace::kNone) return;
  const double symbol = 28.0;
  int text_w = 0;
  for (const LegendEntry& e : entries)
    text_w = std::max(text_w, text_size(e.name, kLegendScale).width);
  const int row = legend_row_height();
  const int w = static_cast<int>(symbol) + 18 + text_w;
  const int h = row * static_cast<int>(entries.size()) + 6;
  const bool right = place == LegendPlace::kTopRight || place == LegendPlace::kBottomRight;
  const bool top = place == LegendPlace::kTopRight || place == LegendPlace::kTopLeft;
  const int x0 = right ? area.x + area.width - w - 6 : area.x + 6;
  const int y0 = top ? area.y + 6 : area.y + area.height - h - 6;
  cv::Rect box(x0, y0, w, h);
  box &= cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat roi = img(box);
  cv::Mat white(roi.size(), roi.type(), kWhite);
  cv::addWeighted(roi, 0.15, white, 0.85, 0.0, roi);
  cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yc = y0 + 3 + row * (i + 0.5);
    draw_legend_symbol(img, entries[i], cv::Point2d(x0 + 6, yc), symbol);
    put_text(img, entries[i].name,
             cv::Point(x0 + 12 + static_cast<int>(symbol),
                       static_cast<int>(yc + text_size("A", kLegendScale).height / 2)),
             kLegendScale, kText);
  }
}

// Title and note lines; returns the height they take.
int draw_heading(cv::Mat& img, const std::string& title, const std::vector<std::string>& notes,
                 int x_centre) {
  int y = 6;
  if (!title.empty()) {
    const int h = text_size(title, kTitleScale).height;
    y += h + 4;
    put_text(img, title, cv::Point(x_centre, y), kTitleScale, kText, Align::kCentre);
    y += 4;
  }
  for (const std::string& n : notes) {
    const int h = text_size(n, kNoteScale).height;
    y += h + 5;
    put_text(img, n, cv::Point(x_centre, y), kNoteScale, kNote, Align::kCentre);
  }
  return y + 6;
}

int heading_height(const std::string& title, const std::vector<std::string>& notes) {
  int y = 6;
  if (!title.empty()) y += text_size(title, kTitleScale).height + 8;
  for (const std::string& n : notes) y += text_size(n, kNoteScale).height + 5;
  return y + 6;
}

void draw_frame_and_ticks(cv::Mat& img, const Transform& t, bool grid, bool x_ticks = true) {
  const cv::Rect& a = t.area;
  const std::vector<double> xt = axis_ticks(t.x), yt = axis_ticks(t.y);
  const std::vector<std::string> xl = axis_tick_labels(t.x, xt), yl = axis_tick_labels(t.y, yt);
  const int tick_h = text_size("0", kTickScale).height;
  if (x_ticks) {
    for (std::size_t i = 0; i < xt.size(); ++i) {
      if (!t.x_inside(xt[i])) continue;
      const double x = t.px(xt[i]);
      if (grid) line_segment(img, {x, double(a.y)}, {x, double(a.y + a.height)}, kGrid, 1);
      line_segment(img, {x, double(a.y + a.height)}, {x, double(a.y + a.height + 5)}, kBlack, 1);
      if (i < xl.size()) {
        put_text(img, xl[i], cv::Point(static_cast<int>(x), a.y + a.height + 9 + tick_h),
                 kTickScale, kText, Align::kCentre);
      }
    }
  }
  for (std::size_t i = 0; i < yt.size(); ++i) {
    const double lo = std::min(t.y.min, t.y.max), hi = std::max(t.y.min, t.y.max);
    if (yt[i] < lo - 1e-9 * (hi - lo) || yt[i] > hi + 1e-9 * (hi - lo)) continue;
    const double y = t.py(yt[i]);
    if (grid) line_segment(img, {double(a.x), y}, {double(a.x + a.width), y}, kGrid, 1);
    line_segment(img, {double(a.x - 5), y}, {double(a.x), y}, kBlack, 1);
    if (i < yl.size()) {
      put_text(img, yl[i], cv::Point(a.x - 8, static_cast<int>(y + tick_h / 2)), kTickScale, kText,
               Align::kRight);
    }
  }
}

void draw_axis_labels(cv::Mat& img, const Transform& t, int panel_height) {
  const cv::Rect& a = t.area;
  const int label_h = text_size("Ag", kLabelScale).height;
  put_text(img, t.x.label, cv::Point(a.x + a.width / 2, panel_height - 8), kLabelScale, kText,
           Align::kCentre);
  put_vertical_text(img, t.y.label, cv::Point(4 + label_h / 2 + 2, a.y + a.height / 2), kLabelScale,
                    kText);
}

int y_tick_label_width(const Axis& y) {
  const std::vector<double> ticks = axis_ticks(y);
  const std::vector<std::string> labels = axis_tick_labels(y, ticks);
  int w = 0;
  for (const std::string& l : labels) w = std::max(w, text_size(l, kTickScale).width);
  return w;
}

}  // namespace

cv::Scalar rgb(int r, int g, int b) { return cv::Scalar(b, g, r); }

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
  char buf[64];
  if (scale == Scale::kLog) {
    const double k = std::log10(value);
    if (k < -2.5 || k > 3.5) {
      const int e = static_cast<int>(std::floor(k + 1e-9));
      const double m = value / std::pow(10.0, e);
      if (std::abs(m - 1.0) < 1e-6) {
        std::snprintf(buf, sizeof buf, "1e%d", e);
      } else {
        std::snprintf(buf, sizeof buf, "%.0fe%d", m, e);
      }
    } else {
      std::snprintf(buf, sizeof buf, "%g", value);
    }
    return buf;
  }
  int decimals = 0;
  if (step > 0.0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (step > 0.0 && std::abs(step * std::pow(10.0, decimals) -
                             std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;  // steps of 2.5 units of the last place
  }
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 8), value);
  if (std::string(buf) == "-0") return "0";
  return buf;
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

cv::Mat draw(const Plot& plot) {
  check_axis(plot.x, "x");
  check_axis(plot.y, "y");
  cv::Mat img(plot.height, plot.width, CV_8UC3, kWhite);
  const int top = heading_height(plot.title, plot.notes);
  const int label_h = text_size("Ag", kLabelScale).height;
  const int left = plot.frame ? 4 + label_h + 10 + y_tick_label_width(plot.y) + 10 : 10;
  const int bottom = plot.frame ? 8 + label_h + 10 + text_size("0", kTickScale).height + 12 : 10;
  const int right = 14;
  cv::Rect area(left, top, plot.width - left - right, plot.height - top - bottom);
  if (area.width < 20 || area.height < 20) throw Error("chart: panel too small for its labels");
  if (plot.equal_aspect) {
    const double sx = (plot.x.max - plot.x.min), sy = (plot.y.max - plot.y.min);
    const double unit = std::min(area.width / sx, area.height / sy);
    const int w = static_cast<int>(unit * sx), h = static_cast<int>(unit * sy);
    area = cv::Rect(area.x + (area.width - w) / 2, area.y + (area.height - h) / 2, w, h);
  }
  const Transform t{area, plot.x, plot.y};
  draw_heading(img, plot.title, plot.notes, plot.width / 2);

  // Shades, clipped to the plot area.
  cv::Mat inner = img(area);
  for (const Shade& s : plot.shades) {
    if (!s.polygon.empty()) {
      std::vector<cv::Point> poly;
      for (const cv::Point2d& p : s.polygon) {
        poly.push_back(sub_point(t.px(p.x) - area.x, t.py(p.y) - area.y));
      }
      const cv::Point* pp = poly.data();
      const int n = static_cast<int>(poly.size());
      cv::fillPoly(inner, &pp, &n, 1, s.colour, cv::LINE_AA, kShift);
      continue;
    }
    const double x0 = std::isfinite(s.x0) ? t.px_clamped(s.x0) : area.x;
    const double x1 = std::isfinite(s.x1) ? t.px_clamped(s.x1) : area.x + area.width;
    const double y0 = std::isfinite(s.y0) ? t.py_clamped(s.y0) : area.y + area.height;
    const double y1 = std::isfinite(s.y1) ? t.py_clamped(s.y1) : area.y;
    cv::Rect r(cv::Point(static_cast<int>(std::lround(std::min(x0, x1))),
                         static_cast<int>(std::lround(std::min(y0, y1)))),
               cv::Point(static_cast<int>(std::lround(std::max(x0, x1))),
                         static_cast<int>(std::lround(std::max(y0, y1)))));
    r &= area;
    if (r.area() > 0) cv::rectangle(img, r, s.colour, cv::FILLED);
  }
  if (plot.frame) draw_frame_and_ticks(img, t, plot.grid);

  // Series, clipped to the plot area (a margin of a few pixels lets markers on the edge show).
  const int pad = 6;
  cv::Rect clip(area.x - pad, area.y - pad, area.width + 2 * pad, area.height + 2 * pad);
  clip &= cv::Rect(0, 0, img.cols, img.rows);
  cv::Mat canvas = img(clip);
  for (const Series& s : plot.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.line) {
      std::vector<cv::Point2d> run;
      auto flush = [&] {
        polyline(canvas, run, s.colour, s.thickness, s.stroke);
        run.clear();
      };
      for (std::size_t i = 0; i < n; ++i) {
        const bool ok = std::isfinite(s.x[i]) && t.x_inside(s.x[i]) &&
                        (std::isfinite(s.y[i]) || (plot.y.scale == Scale::kLog && s.y[i] == 0.0));
        if (!ok) {
          flush();
          continue;
        }
        run.emplace_back(t.px(s.x[i]) - clip.x, t.py_clamped(s.y[i]) - clip.y);
      }
      flush();
    }
    if (s.marker != Marker::kNone) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !t.x_inside(s.x[i])) continue;
        const cv::Scalar fill = i < s.point_colours.size() ? s.point_colours[i] : s.colour;
        draw_marker(canvas, {t.px(s.x[i]) - clip.x, t.py_clamped(s.y[i]) - clip.y}, s.marker,
                    s.marker_radius, s.marker_filled, fill, s.outline, s.outline_thickness);
      }
    }
  }
  for (const Label& l : plot.labels) {
    put_text(img, l.text, cv::Point(static_cast<int>(t.px(l.x)), static_cast<int>(t.py(l.y))),
             l.scale, l.colour, l.align);
  }
  if (plot.frame) {
    cv::rectangle(img, area, kBlack, 1);
    draw_axis_labels(img, t, plot.height);
  }
  draw_legend_box(img, legend_entries(plot), area, plot.legend);
  return img;
}

cv::Mat draw(const BarChart& chart) {
  check_axis(chart.y, "y");
  cv::Mat img(chart.height, chart.width, CV_8UC3, kWhite);
  const int top = heading_height(chart.title, chart.notes);
  const int label_h = text_size("Ag", kLabelScale).height;
  const int tick_h = text_size("0", kTickScale).height;
  const bool notes = std::any_of(chart.category_notes.begin(), chart.category_notes.end(),
                                 [](const std::string& s) { return !s.empty(); });
  const int left = 4 + label_h + 10 + y_tick_label_width(chart.y) + 10;
  const int bottom = 10 + 2 * (tick_h + 8) + (notes ? tick_h + 8 : 0);
  cv::Rect area(left, top, chart.width - left - 14, chart.height - top - bottom);
  if (area.width < 40 || area.height < 40) throw Error("chart: bar chart too small");
  Axis x;
  x.min = 0.0;
  x.max = std::max<double>(1.0, static_cast<double>(chart.categories.size()));
  const Transform t{area, x, chart.y};
  draw_heading(img, chart.title, chart.notes, chart.width / 2);
  draw_frame_and_ticks(img, t, true, /*x_ticks=*/false);

  const int n_groups = std::max<int>(1, static_cast<int>(chart.groups.size()));
  const double slot =
      static_cast<double>(area.width) / std::max<std::size_t>(chart.categories.size(), 1);
  const double bar_w = slot * 0.8 / n_groups;
  const double floor_y = area.y + area.height;
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    const double x0 = area.x + slot * c + slot * 0.1;
    for (int g = 0; g < static_cast<int>(chart.groups.size()); ++g) {
      const BarGroup& group = chart.groups[g];
      if (c >= group.values.size() || !std::isfinite(group.values[c])) continue;
      const double v = group.values[c];
      const double y = t.py_clamped(v);
      const cv::Rect bar(cv::Point(static_cast<int>(std::lround(x0 + g * bar_w + 1)),
                                   static_cast<int>(std::lround(y))),
                         cv::Point(static_cast<int>(std::lround(x0 + (g + 1) * bar_w - 1)),
                                   static_cast<int>(floor_y)));
      cv::rectangle(img, bar, group.colour, cv::FILLED);
      cv::rectangle(img, bar, cv::Scalar(80, 80, 80), 1);
      if (chart.value_label) {
        const std::string text = chart.value_label(v);
        const double scale = 0.34;
        if (text_size(text, scale).width <= bar_w + 6) {
          put_text(img, text,
                   cv::Point(static_cast<int>(x0 + (g + 0.5) * bar_w), static_cast<int>(y) - 4),
                   scale, kText, Align::kCentre);
        } else {
          // Too narrow for the text: write it upwards beside the top of the bar.
          const cv::Size s = text_size(text, scale);
          put_vertical_text(img, text,
                            cv::Point(static_cast<int>(x0 + (g + 0.5) * bar_w),
                                      static_cast<int>(std::max<double>(y - s.width / 2.0 - 4,
                                                                        area.y + s.width / 2.0))),
                            scale, kText);
        }
      }
    }
    const int xc = static_cast<int>(area.x + slot * (c + 0.5));
    put_text(img, chart.categories[c], cv::Point(xc, area.y + area.height + 8 + tick_h),
             kTickScale + 0.04, kText, Align::kCentre);
    if (c < chart.category_notes.size() && !chart.category_notes[c].empty()) {
      put_text(img, chart.category_notes[c], cv::Point(xc, area.y + area.height + 16 + 2 * tick_h),
               kNoteScale, kNote, Align::kCentre);
    }
  }
  cv::rectangle(img, area, kBlack, 1);
  put_vertical_text(img, chart.y.label, cv::Point(4 + label_h / 2 + 2, area.y + area.height / 2),
                    kLabelScale, kText);
  std::vector<LegendEntry> entries;
  for (const BarGroup& g : chart.groups) {
    LegendEntry e;
    e.name = g.name;
    e.colour = g.colour;
    e.shade = true;
    entries.push_back(e);
  }
  draw_legend_box(img, entries, area, chart.legend);
  return img;
}

cv::Scalar diverging_colour(double t) {
  // Control points (R, G, B) at t = -1, -0.5, 0, 0.5, 1: a cool-to-warm map whose two
  // halves fall equally in lightness from white.
  static const double kStops[5][3] = {
      {33, 64, 154}, {120, 165, 218}, {247, 247, 247}, {232, 137, 110}, {165, 20, 35}};
  if (!std::isfinite(t)) return rgb(128, 128, 128);
  const double u = (std::clamp(t, -1.0, 1.0) + 1.0) * 2.0;  // [0, 4]
  const int i = std::min(3, static_cast<int>(std::floor(u)));
  const double f = u - i;
  double c[3];
  for (int k = 0; k < 3; ++k) c[k] = kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k]);
  return rgb(static_cast<int>(std::lround(c[0])), static_cast<int>(std::lround(c[1])),
             static_cast<int>(std::lround(c[2])));
}

double symlog_position(double value, double linear_width, double limit) {
  if (!std::isfinite(value)) return value > 0 ? 1.0 : (value < 0 ? -1.0 : 0.0);
  const double top = std::log1p(limit / linear_width);
  const double p = std::log1p(std::abs(value) / linear_width) / top;
  return std::copysign(std::min(p, 1.0), value);
}

cv::Mat draw_colour_bar(const ColourBar& bar) {
  cv::Mat img(bar.height, bar.width, CV_8UC3, kWhite);
  const int y0 = 20, y1 = bar.height - 20;
  const int x0 = 12, x1 = 32;
  for (int y = y0; y <= y1; ++y) {
    const double t = 1.0 - 2.0 * (y - y0) / std::max(1, y1 - y0);
    cv::line(img, cv::Point(x0, y), cv::Point(x1, y), bar.map(t), 1);
  }
  cv::rectangle(img, cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1), kBlack, 1);
  const int tick_h = text_size("0", kTickScale).height;
  int label_w = 0;
  for (std::size_t i = 0; i < bar.positions.size(); ++i) {
    const int y = static_cast<int>(std::lround(y0 + (1.0 - bar.positions[i]) / 2.0 * (y1 - y0)));
    cv::line(img, cv::Point(x1, y), cv::Point(x1 + 4, y), kBlack, 1);
    if (i < bar.tick_labels.size()) {
      put_text(img, bar.tick_labels[i], cv::Point(x1 + 7, y + tick_h / 2), kTickScale, kText);
      label_w = std::max(label_w, text_size(bar.tick_labels[i], kTickScale).width);
    }
  }
  const int label_x = std::min(bar.width - 10, x1 + 7 + label_w + 14);
  put_vertical_text(img, bar.label, cv::Point(label_x, (y0 + y1) / 2), kLabelScale, kText);
  return img;
}

cv::Mat legend_strip(const std::vector<LegendEntry>& entries, int width) {
  const double symbol = 30.0;
  const int row = legend_row_height() + 4;
  // Lay entries out left to right, wrapping.
  std::vector<std::pair<cv::Point, const LegendEntry*>> placed;
  int x = 12, y = 8, rows = 1;
  for (const LegendEntry& e : entries) {
    const int w = static_cast<int>(symbol) + 10 + text_size(e.name, kLegendScale).width + 22;
    if (x + w > width - 8 && x > 12) {
      x = 12;
      y += row;
      ++rows;
    }
    placed.emplace_back(cv::Point(x, y), &e);
    x += w;
  }
  cv::Mat img(rows * row + 16, width, CV_8UC3, kWhite);
  const int h = text_size("A", kLegendScale).height;
  for (const auto& [at, e] : placed) {
    const double yc = at.y + row / 2.0;
    draw_legend_symbol(img, *e, cv::Point2d(at.x, yc), symbol);
    put_text(img, e->name,
             cv::Point(at.x + static_cast<int>(symbol) + 8, static_cast<int>(yc + h / 2)),
             kLegendScale, kText);
  }
  return img;
}

cv::Mat title_strip(const std::string& text, int width, double scale) {
  int baseline = 0;
  const cv::Size s = text_size(text, scale, &baseline);
  cv::Mat img(s.height + baseline + 18, width, CV_8UC3, kWhite);
  put_text(img, text, cv::Point(width / 2, 10 + s.height), scale, kText, Align::kCentre, 1);
  return img;
}

cv::Mat stack_vertical(const std::vector<cv::Mat>& images) {
  int w = 0, h = 0;
  for (const cv::Mat& m : images) w = std::max(w, m.cols), h += m.rows;
  cv::Mat out(std::max(h, 1), std::max(w, 1), CV_8UC3, kWhite);
  int y = 0;
  for (const cv::Mat& m : images) {
    if (m.empty()) continue;
    m.copyTo(out(cv::Rect(0, y, m.cols, m.rows)));
    y += m.rows;
  }
  return out;
}

cv::Mat stack_horizontal(const std::vector<cv::Mat>& images) {
  int w = 0, h = 0;
  for (const cv::Mat& m : images) w += m.cols, h = std::max(h, m.rows);
  cv::Mat out(std::max(h, 1), std::max(w, 1), CV_8UC3, kWhite);
  int x = 0;
  for (const cv::Mat& m : images) {
    if (m.empty()) continue;
    m.copyTo(out(cv::Rect(x, 0, m.cols, m.rows)));
    x += m.cols;
  }
  return out;
}

cv::Mat tile(const std::vector<cv::Mat>& panels, int columns) {
  columns = std::max(columns, 1);
  std::vector<cv::Mat> rows;
  for (std::size_t i = 0; i < panels.size(); i += columns) {
    std::vector<cv::Mat> row(panels.begin() + i,
                             panels.begin() + std::min(panels.size(), i + columns));
    rows.push_back(stack_horizontal(row));
  }
  return stack_vertical(rows);
}

}  // namespace anisofit::charts
