// A small SVG writer: the one way the report and the benchmarks draw charts.
//
// A Canvas is a rectangle of `width` x `height` user units (one unit is one CSS pixel at
// natural size) holding SVG elements in drawing order. Text is real text (UTF-8: θ, φ, ±,
// superscripts) in the page's sans-serif font, so it stays crisp at any zoom and can be
// searched and copied. Any element may carry a title, which browsers show on hover (no
// script). Canvases nest: place() puts one inside another at an offset, which is how
// panels are tiled into a figure.
//
// document() is a standalone .svg file; element() is the same drawing as an inline <svg>
// for an HTML page, scaling with its container (width 100%, height by aspect).
// Nothing here knows of charts or models: report/charts.h builds plots on it.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace anisofit {

// &, <, >, " and ' as character references: safe inside HTML and SVG text and attributes.
std::string html_escape(std::string_view text);
// RFC 4648 base64 with padding (data: URIs).
std::string base64_encode(const std::vector<unsigned char>& bytes);

namespace svg {

struct Colour {
  int r = 0, g = 0, b = 0;
  bool none = false;        // no paint
  std::string css() const;  // "#rrggbb" or "none"
  bool operator==(const Colour&) const = default;
};

inline Colour rgb(int r, int g, int b) { return Colour{r, g, b, false}; }
inline constexpr Colour kNone{0, 0, 0, true};

struct Point {
  double x = 0.0, y = 0.0;
};

enum class Anchor { kStart, kMiddle, kEnd };

struct TextStyle {
  double size = 12.0;  // font size, user units
  Colour colour = rgb(30, 30, 30);
  Anchor anchor = Anchor::kStart;
  bool bold = false;
  double rotate = 0.0;  // degrees, clockwise, about the anchor point
};

// Width of `text` in the report's sans-serif font at `size`, estimated from its characters
// (for layout only: a label box or a legend column is made this wide).
double text_width(std::string_view text, double size);

class Canvas {
 public:
  Canvas() = default;
  Canvas(double width, double height);

  double width() const { return width_; }
  double height() const { return height_; }

  void rect(double x, double y, double w, double h, Colour fill, Colour stroke = kNone,
            double stroke_width = 1.0, std::string_view title = {}, double opacity = 1.0);
  void line(Point a, Point b, Colour stroke, double width = 1.0, std::string_view dash = {});
  // An open polyline; `dash` is an SVG dash array ("8 5"), empty for solid.
  void polyline(const std::vector<Point>& points, Colour stroke, double width,
                std::string_view dash = {}, std::string_view title = {});
  void polygon(const std::vector<Point>& points, Colour fill, Colour stroke = kNone,
               double stroke_width = 1.0, std::string_view title = {});
  void circle(Point centre, double radius, Colour fill, Colour stroke = kNone,
              double stroke_width = 1.0, std::string_view title = {});
  // Filled discs of one radius and colour as one path (dense scatter: a few bytes a point).
  void circles(const std::vector<Point>& centres, double radius, Colour fill);
  // Straight segments of one colour and width as one path (error bars).
  void segments(const std::vector<std::pair<Point, Point>>& ends, Colour stroke, double width);
  // A transparent disc that shows `title` on hover (a value along a curve).
  void hover_spot(Point centre, double radius, std::string_view title);
  void text(Point at, std::string_view text, const TextStyle& style = {});
  // A raster image (a data: URI or a relative file name), scaled into the rectangle.
  void image(double x, double y, double w, double h, std::string_view href, bool pixelated);
  // `child` drawn with its origin at (x, y).
  void place(const Canvas& child, double x, double y);

  // A standalone SVG file (XML declaration, namespace, white background).
  std::string document() const;
  // An inline <svg> element for HTML with the given accessible label.
  std::string element(std::string_view label, std::string_view css_class = "chart") const;

 private:
  double width_ = 0.0, height_ = 0.0;
  std::string body_;
};

}  // namespace svg
}  // namespace anisofit
