#include "report/svg.h"

#include <cmath>
#include <cstdint>

#include "core/format.h"

namespace anisofit {

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string base64_encode(const std::vector<unsigned char>& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = bytes[i] << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

namespace svg {
namespace {

// Coordinates to a tenth of a unit: crisp enough at any zoom, short in the file.
std::string num(double v) {
  if (!std::isfinite(v)) return "0";
  const double r = std::round(v * 10.0) / 10.0;
  return format_fixed(r, r == std::round(r) ? 0 : 1);
}

std::string attr(std::string_view name, const std::string& value) {
  return " " + std::string(name) + "=\"" + value + "\"";
}

std::string title_element(std::string_view title) {
  if (title.empty()) return {};
  return "<title>" + html_escape(title) + "</title>";
}

// Closes an element: self-closing without a title, else with a <title> child.
std::string close(std::string_view tag, std::string_view title) {
  if (title.empty()) return "/>";
  return ">" + title_element(title) + "</" + std::string(tag) + ">";
}

std::string points_attr(const std::vector<Point>& points) {
  std::string s;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i) s += ' ';
    s += num(points[i].x) + "," + num(points[i].y);
  }
  return s;
}

}  // namespace

std::string Colour::css() const {
  if (none) return "none";
  static const char kHex[] = "0123456789abcdef";
  std::string s = "#";
  for (int v : {r, g, b}) {
    const int c = v < 0 ? 0 : (v > 255 ? 255 : v);
    s += kHex[c >> 4];
    s += kHex[c & 15];
  }
  return s;
}

double text_width(std::string_view text, double size) {
  // Average advance of a sans-serif face: narrow letters (i, l, punctuation) about 0.3 em,
  // capitals and wide letters about 0.7 em, the rest about 0.55 em. UTF-8 continuation bytes
  // add nothing.
  double em = 0.0;
  for (unsigned char c : text) {
    if ((c & 0xC0) == 0x80) continue;
    if (c >= 0x80) {
      em += 0.6;
    } else if (c == ' ' || c == 'i' || c == 'l' || c == 'j' || c == 't' || c == 'f' || c == '.' ||
               c == ',' || c == ':' || c == ';' || c == '(' || c == ')' || c == '|' || c == '\'' ||
               c == 'I' || c == '[' || c == ']' || c == '-' || c == 'r') {
      em += 0.32;
    } else if ((c >= 'A' && c <= 'Z') || c == 'm' || c == 'w' || c == '%') {
      em += 0.7;
    } else {
      em += 0.56;
    }
  }
  return em * size;
}

Canvas::Canvas(double width, double height) : width_(width), height_(height) {}

void Canvas::rect(double x, double y, double w, double h, Colour fill, Colour stroke,
                  double stroke_width, std::string_view title, double opacity) {
  if (w < 0) x += w, w = -w;
  if (h < 0) y += h, h = -h;
  body_ += "<rect" + attr("x", num(x)) + attr("y", num(y)) + attr("width", num(w)) +
           attr("height", num(h)) + attr("fill", fill.css());
  if (!stroke.none) body_ += attr("stroke", stroke.css()) + attr("stroke-width", num(stroke_width));
  if (opacity < 1.0) body_ += attr("fill-opacity", format_sig(opacity, 2));
  body_ += close("rect", title);
}

void Canvas::line(Point a, Point b, Colour stroke, double width, std::string_view dash) {
  body_ += "<line" + attr("x1", num(a.x)) + attr("y1", num(a.y)) + attr("x2", num(b.x)) +
           attr("y2", num(b.y)) + attr("stroke", stroke.css()) + attr("stroke-width", num(width));
  if (!dash.empty()) body_ += attr("stroke-dasharray", std::string(dash));
  body_ += "/>";
}

void Canvas::polyline(const std::vector<Point>& points, Colour stroke, double width,
                      std::string_view dash, std::string_view title) {
  if (points.size() < 2) return;
  body_ += "<polyline" + attr("points", points_attr(points)) + attr("fill", "none") +
           attr("stroke", stroke.css()) + attr("stroke-width", num(width)) +
           attr("stroke-linejoin", "round");
  if (!dash.empty()) body_ += attr("stroke-dasharray", std::string(dash));
  body_ += close("polyline", title);
}

void Canvas::polygon(const std::vector<Point>& points, Colour fill, Colour stroke,
                     double stroke_width, std::string_view title) {
  if (points.size() < 3) return;
  body_ += "<polygon" + attr("points", points_attr(points)) + attr("fill", fill.css());
  if (!stroke.none) body_ += attr("stroke", stroke.css()) + attr("stroke-width", num(stroke_width));
  body_ += close("polygon", title);
}

void Canvas::circle(Point centre, double radius, Colour fill, Colour stroke, double stroke_width,
                    std::string_view title) {
  body_ += "<circle" + attr("cx", num(centre.x)) + attr("cy", num(centre.y)) +
           attr("r", num(radius)) + attr("fill", fill.css());
  if (!stroke.none) body_ += attr("stroke", stroke.css()) + attr("stroke-width", num(stroke_width));
  body_ += close("circle", title);
}

void Canvas::circles(const std::vector<Point>& centres, double radius, Colour fill) {
  if (centres.empty()) return;
  // Each disc a zero-length segment with round caps as wide as the disc (SVG 1.1, 11.4:
  // round caps are drawn on zero-length subpaths): about 14 bytes a point.
  std::string path;
  for (const Point& p : centres) path += "M" + num(p.x) + " " + num(p.y) + "h0";
  body_ += "<path" + attr("d", path) + attr("fill", "none") + attr("stroke", fill.css()) +
           attr("stroke-width", num(2.0 * radius)) + attr("stroke-linecap", "round") + "/>";
}

void Canvas::segments(const std::vector<std::pair<Point, Point>>& ends, Colour stroke,
                      double width) {
  if (ends.empty()) return;
  std::string path;
  for (const auto& [a, b] : ends) {
    path += "M" + num(a.x) + " " + num(a.y) + "L" + num(b.x) + " " + num(b.y);
  }
  body_ += "<path" + attr("d", path) + attr("fill", "none") + attr("stroke", stroke.css()) +
           attr("stroke-width", num(width)) + "/>";
}

void Canvas::hover_spot(Point centre, double radius, std::string_view title) {
  body_ += "<circle" + attr("cx", num(centre.x)) + attr("cy", num(centre.y)) +
           attr("r", num(radius)) + attr("fill", "transparent") + close("circle", title);
}

void Canvas::text(Point at, std::string_view text, const TextStyle& style) {
  if (text.empty()) return;
  const char* anchor = style.anchor == Anchor::kMiddle ? "middle"
                       : style.anchor == Anchor::kEnd  ? "end"
                                                       : "start";
  body_ += "<text" + attr("x", num(at.x)) + attr("y", num(at.y)) +
           attr("font-size", num(style.size)) + attr("fill", style.colour.css());
  if (style.anchor != Anchor::kStart) body_ += attr("text-anchor", anchor);
  if (style.bold) body_ += attr("font-weight", "600");
  if (style.rotate != 0.0) {
    body_ +=
        attr("transform", "rotate(" + num(style.rotate) + " " + num(at.x) + " " + num(at.y) + ")");
  }
  body_ += ">" + html_escape(text) + "</text>";
}

void Canvas::image(double x, double y, double w, double h, std::string_view href, bool pixelated) {
  body_ += "<image" + attr("x", num(x)) + attr("y", num(y)) + attr("width", num(w)) +
           attr("height", num(h)) + attr("href", html_escape(href)) +
           attr("preserveAspectRatio", "none");
  if (pixelated) body_ += attr("style", "image-rendering:pixelated");
  body_ += "/>";
}

void Canvas::place(const Canvas& child, double x, double y) {
  body_ += "<g" + attr("transform", "translate(" + num(x) + " " + num(y) + ")") + ">" +
           child.body_ + "</g>";
}

std::string Canvas::document() const {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\"" +
         attr("width", num(width_)) + attr("height", num(height_)) +
         attr("viewBox", "0 0 " + num(width_) + " " + num(height_)) +
         attr("font-family", "Helvetica, Arial, sans-serif") + ">\n<rect" + attr("width", "100%") +
         attr("height", "100%") + attr("fill", "#ffffff") + "/>\n" + body_ + "\n</svg>\n";
}

std::string Canvas::element(std::string_view label, std::string_view css_class) const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\"" + attr("class", std::string(css_class)) +
         attr("viewBox", "0 0 " + num(width_) + " " + num(height_)) + attr("width", num(width_)) +
         attr("height", num(height_)) + attr("role", "img") +
         attr("aria-label", html_escape(label)) +
         attr("font-family", "Helvetica, Arial, sans-serif") + ">" + body_ + "</svg>";
}

}  // namespace svg
}  // namespace anisofit
