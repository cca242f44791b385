#include "report/report.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <system_error>

#include "brdf/params.h"
#include "brdf/units.h"
#include "core/error.h"
#include "fit/problem.h"
#include "io/atomic_file.h"
#include "io/csv.h"
#include "io/fit_json.h"
#include "io/staged_dir.h"
#include "render/highlight.h"
#include "render/image_io.h"
#include "render/render.h"
#include "report/charts.h"
#include "samples/regions.h"

namespace anisofit {
namespace {

namespace fs = std::filesystem;
namespace ch = charts;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------
// Numbers and words

std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A fraction as a percentage with two significant digits (at least the units).
std::string percent(double fraction) {
  if (!std::isfinite(fraction)) return "n/a";
  const double v = 100.0 * fraction;
  char buf[64];
  if (std::abs(v) >= 9.95) {
    std::snprintf(buf, sizeof buf, "%.0f%%", v);
  } else if (std::abs(v) >= 0.995) {
    std::snprintf(buf, sizeof buf, "%.1f%%", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.2g%%", v);
  }
  return buf;
}

nlohmann::json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Signed azimuth of the view about the light, phi_o - phi_i wrapped to (-180, 180].
double signed_azimuth(double phi_i, double phi_o) {
  double d = std::fmod(phi_o - phi_i, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

const NamedValue* find_named(const std::vector<NamedValue>& list, const std::string& name) {
  for (const NamedValue& v : list) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

// "0.05 +- 0.0003" for each channel, joined by ", ".
std::string value_with_error(const NamedValue& v, const NamedValue* e, const char* f = "%.4g",
                             const char* pm = " +- ") {
  std::string out;
  for (std::size_t c = 0; c < v.values.size(); ++c) {
    if (c) out += ", ";
    out += std::isnan(v.values[c]) ? "not identifiable" : fmt(v.values[c], f);
    if (e != nullptr && c < e->values.size()) out += pm + fmt(e->values[c], "%.2g");
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// The comparison as the report sees it

bool has_lobe(const Candidate& c) { return member_has_lobe(c.options.model); }

// The fitted model, ready to evaluate (lambert: no lobe, ks = 0).
ModelParams evaluable(const Candidate& c) {
  ModelParams p = c.fit.params;
  if (!has_lobe(c)) p.ks = {0.0, 0.0, 0.0};
  return p;
}

struct Style {
  cv::Scalar colour;
  ch::Stroke stroke;
  int thickness;
};

// Solid lines are 3 pixels wide, dashed ones 2 and drawn after them, so that a dashed curve
// lying on a solid one (psi free finding psi = 0) leaves both visible.
Style candidate_style(const Candidate& c, bool selected) {
  Style s{ch::rgb(120, 120, 120), ch::Stroke::kSolid, 3};
  switch (c.options.model) {
    case FamilyMember::kLambert:
      s.colour = ch::rgb(110, 110, 110);
      s.stroke = ch::Stroke::kDotted;
      break;
    case FamilyMember::kTakagiIso:
      s.colour = ch::rgb(0, 150, 140);
      break;
    case FamilyMember::kTakagi:
      s.colour = c.options.free_psi ? ch::rgb(110, 60, 190) : ch::rgb(25, 85, 200);
      s.stroke = c.options.free_psi ? ch::Stroke::kDashed : ch::Stroke::kSolid;
      break;
    case FamilyMember::kOhira:
      s.colour = c.options.free_psi ? ch::rgb(200, 40, 40) : ch::rgb(235, 125, 0);
      s.stroke = c.options.free_psi ? ch::Stroke::kDashed : ch::Stroke::kSolid;
      break;
  }
  if (s.stroke != ch::Stroke::kSolid) s.thickness = 2;
  if (selected && s.stroke == ch::Stroke::kSolid) s.thickness = 4;
  return s;
}

const cv::Scalar kMeasured = ch::rgb(20, 20, 20);
const cv::Scalar kGrazingShade = ch::rgb(255, 226, 190);
const std::array<cv::Scalar, kNumRegions> kRegionColour = {
    ch::rgb(225, 70, 20), ch::rgb(30, 100, 210), ch::rgb(20, 150, 70), ch::rgb(165, 165, 165)};

struct Context {
  const ReportInput& in;
  const Dataset& data;
  const Selection& sel;
  std::vector<Region> region;  // of each sample
  std::array<std::size_t, kNumRegions> region_count{};
  int rival = -1;
  double residual_floor = 0.0;  // intensity units, mean over channels

  std::string display(int i) const {
    if (i == sel.selected) return sel.candidates[i].label + " [selected]";
    if (i == rival) return sel.candidates[i].label + " [main rival]";
    return sel.candidates[i].label;
  }
  double measured_mean(std::size_t i) const {
    double s = 0.0;
    for (int c = 0; c < data.channels; ++c) s += data.intensity(i, c);
    return s / data.channels;
  }
};

// Candidates with a lobe, for renders: the selected one first, then its main rival, then the
// others by BIC.
std::vector<int> render_order(const Selection& sel, int rival) {
  std::vector<int> order;
  if (has_lobe(sel.candidates[sel.selected])) order.push_back(sel.selected);
  if (rival >= 0 && rival != sel.selected && has_lobe(sel.candidates[rival]))
    order.push_back(rival);
  std::vector<int> rest;
  for (int i = 0; i < static_cast<int>(sel.candidates.size()); ++i) {
    if (has_lobe(sel.candidates[i]) && std::find(order.begin(), order.end(), i) == order.end()) {
      rest.push_back(i);
    }
  }
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
    return sel.candidates[a].fit.bic < sel.candidates[b].fit.bic;
  });
  order.insert(order.end(), rest.begin(), rest.end());
  return order;
}

// ---------------------------------------------------------------------------------------
// Charts

ch::LegendEntry candidate_legend(const Context& ctx, int i) {
  const Style s = candidate_style(ctx.sel.candidates[i], i == ctx.sel.selected);
  ch::LegendEntry e;
  e.name = ctx.display(i);
  e.colour = s.colour;
  e.stroke = s.stroke;
  e.thickness = s.thickness;
  return e;
}

ch::LegendEntry grazing_shade_legend(const std::string& name) {
  ch::LegendEntry e;
  e.name = name;
  e.colour = kGrazingShade;
  e.shade = true;
  return e;
}

cv::Mat coverage_figure(const Context& ctx) {
  const Dataset& d = ctx.data;
  // (theta_i, theta_o), coloured by region.
  ch::Plot a;
  a.width = 540, a.height = 540;
  a.title = "incidence and view polar angles";
  a.notes = {"one dot per sample (repeated geometries overlap)"};
  a.x = {"theta_i (deg)", 0.0, 90.0, ch::Scale::kLinear, {0, 15, 30, 45, 60, 75, 90}, {}};
  a.y = {"theta_o (deg)", 0.0, 90.0, ch::Scale::kLinear, {0, 15, 30, 45, 60, 75, 90}, {}};
  a.equal_aspect = true;
  a.legend = ch::LegendPlace::kNone;
  ch::Shade box;
  box.x0 = kGrazingThetaDeg, box.y0 = kGrazingThetaDeg;
  box.colour = kGrazingShade;
  a.shades.push_back(box);

  // View directions about the light's azimuth: radius theta_o, angle phi_o - phi_i, the
  // mirror side (phi_o = phi_i + 180) to the right.
  ch::Plot b;
  b.width = 540, b.height = 540;
  b.title = "view directions about the light's azimuth";
  b.notes = {"radius theta_o (deg), angle phi_o - phi_i; mirror side to the right"};
  b.x = {"", -100.0, 100.0, ch::Scale::kLinear, {}, {}};
  b.y = {"", -100.0, 100.0, ch::Scale::kLinear, {}, {}};
  b.frame = false;
  b.equal_aspect = true;
  b.legend = ch::LegendPlace::kNone;
  auto polar = [](double theta, double dphi_deg) {
    const double r = dphi_deg * kDegToRad;
    return cv::Point2d(-theta * std::cos(r), theta * std::sin(r));
  };
  ch::Shade sector;
  for (double p = -kGrazingDeltaPhiDeg; p <= kGrazingDeltaPhiDeg + 1e-9; p += 2.0) {
    sector.polygon.push_back(polar(90.0, p));
  }
  for (double p = kGrazingDeltaPhiDeg; p >= -kGrazingDeltaPhiDeg - 1e-9; p -= 2.0) {
    sector.polygon.push_back(polar(kGrazingThetaDeg, p));
  }
  sector.colour = kGrazingShade;
  b.shades.push_back(sector);
  for (double ring : {30.0, 60.0, 90.0}) {
    ch::Series s;
    for (int k = 0; k <= 180; ++k) {
      const cv::Point2d p = polar(ring, k * 2.0);
      s.x.push_back(p.x), s.y.push_back(p.y);
    }
    s.colour = ch::rgb(200, 200, 200);
    s.thickness = 1;
    b.series.push_back(s);
    b.labels.push_back({polar(ring, 97.0).x, polar(ring, 97.0).y,
                        fmt(ring, "%.0f") + (ring == 90.0 ? " deg" : ""), ch::rgb(120, 120, 120),
                        0.38, ch::Align::kLeft});
  }
  for (int k = 0; k < 12; ++k) {
    ch::Series s;
    const cv::Point2d p = polar(90.0, k * 30.0);
    s.x = {0.0, p.x}, s.y = {0.0, p.y};
    s.colour = ch::rgb(215, 215, 215);
    s.thickness = 1;
    b.series.push_back(s);
  }
  b.labels.push_back({-99.0, -90.0, "light side", ch::rgb(90, 90, 90), 0.4, ch::Align::kLeft});
  b.labels.push_back(
      {-99.0, -97.0, "(phi_o = phi_i)", ch::rgb(90, 90, 90), 0.36, ch::Align::kLeft});
  b.labels.push_back({99.0, -90.0, "mirror side", ch::rgb(90, 90, 90), 0.4, ch::Align::kRight});
  b.labels.push_back(
      {99.0, -97.0, "(phi_o = phi_i + 180)", ch::rgb(90, 90, 90), 0.36, ch::Align::kRight});

  // Regions drawn from the most common to the rarest, so rare ones stay visible.
  const std::array<Region, kNumRegions> order = {Region::kOther, Region::kRetro, Region::kSpecular,
                                                 Region::kGrazingSameSide};
  std::vector<ch::LegendEntry> legend;
  legend.push_back(grazing_shade_legend(
      "grazing_same_side: theta_i, theta_o >= 70 deg, |phi_o - phi_i| <= 60 deg"));
  for (Region r : order) {
    ch::Series sa, sb;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (ctx.region[i] != r) continue;
      sa.x.push_back(d.theta_i[i]), sa.y.push_back(d.theta_o[i]);
      const cv::Point2d p = polar(d.theta_o[i], signed_azimuth(d.phi_i[i], d.phi_o[i]));
      sb.x.push_back(p.x), sb.y.push_back(p.y);
    }
    for (ch::Series* s : {&sa, &sb}) {
      s->line = false;
      s->marker = ch::Marker::kCircle;
      s->marker_radius = r == Region::kGrazingSameSide ? 3 : 2;
      s->colour = kRegionColour[static_cast<int>(r)];
    }
    a.series.push_back(sa);
    b.series.push_back(sb);
  }
  for (Region r : kRegions) {
    ch::LegendEntry e;
    e.name = std::string(region_name(r)) + " (" +
             std::to_string(ctx.region_count[static_cast<int>(r)]) + ")";
    e.colour = kRegionColour[static_cast<int>(r)];
    e.line = false;
    e.marker = ch::Marker::kCircle;
    legend.push_back(e);
  }
  const cv::Mat panels = ch::stack_horizontal({ch::draw(a), ch::draw(b)});
  return ch::stack_vertical({ch::title_strip("Measurement design: " + std::to_string(d.size()) +
                                                 " samples by angular region",
                                             panels.cols),
                             panels, ch::legend_strip(legend, panels.cols)});
}

// The polar angle of light of a slice: the most common measured theta_i within 7.5 deg of
// the target (light azimuth within 7.5 deg), if at least 8 samples share it; else the target.
double slice_theta_i(const Dataset& d, double target, double phi_i) {
  std::map<long long, std::size_t> count;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (std::abs(d.theta_i[i] - target) > 7.5) continue;
    if (d.theta_i[i] > 0.5 && azimuth_difference_deg(d.phi_i[i], phi_i) > 7.5) continue;
    ++count[std::llround(d.theta_i[i] * 1000.0)];
  }
  double best = target;
  std::size_t best_n = 7;
  for (const auto& [key, n] : count) {
    const double theta = key / 1000.0;
    if (n > best_n || (n == best_n && std::abs(theta - target) < std::abs(best - target))) {
      best = theta, best_n = n;
    }
  }
  return best;
}

constexpr double kSliceThetaTolerance = 2.5;  // deg, |theta_i - slice theta_i| of the dots
constexpr double kSlicePlaneTolerance = 7.5;  // deg, light azimuth and view azimuth

double model_brdf_mean(const ModelParams& p, double ti, double pi, double to, double po) {
  const Vec3<double> l = direction_from_degrees(ti, pi), v = direction_from_degrees(to, po);
  const std::array<double, kMaxChannels> I = intensity(p, l, v);
  double s = 0.0;
  for (int c = 0; c < p.channels; ++c) s += I[c];
  return brdf_from_intensity(s / p.channels, l.z());
}

cv::Mat slice_panel(const Context& ctx, double target, double phi_i, bool in_plane) {
  const Dataset& d = ctx.data;
  const double theta_i = slice_theta_i(d, target, phi_i);
  ch::Plot plot;
  plot.width = 500, plot.height = 390;
  plot.title = std::string(in_plane ? "in plane" : "cross plane") +
               ", theta_i = " + fmt(theta_i, "%.3g") + " deg";
  plot.legend = ch::LegendPlace::kNone;
  plot.x = {in_plane ? "theta_o (deg): + mirror side, - light side"
                     : "theta_o (deg): + at phi_i + 90, - at phi_i - 90",
            -90.0,
            90.0,
            ch::Scale::kLinear,
            {-90, -60, -30, 0, 30, 60, 90},
            {}};

  // Curves of every candidate, densely along the slice.
  std::vector<double> all_values;
  std::vector<ch::Series> curves;
  for (int k = 0; k < static_cast<int>(ctx.sel.candidates.size()); ++k) {
    const Candidate& c = ctx.sel.candidates[k];
    const ModelParams p = evaluable(c);
    const Style style = candidate_style(c, k == ctx.sel.selected);
    ch::Series s;
    s.colour = style.colour, s.stroke = style.stroke, s.thickness = style.thickness;
    for (int j = 0; j <= 358; ++j) {
      const double x = -89.5 + 0.5 * j;
      const double po = phi_i + (in_plane ? (x >= 0 ? 180.0 : 0.0) : (x >= 0 ? 90.0 : -90.0));
      const double f = model_brdf_mean(p, theta_i, phi_i, std::abs(x), po);
      s.x.push_back(x), s.y.push_back(f);
      if (f > 0.0 && std::isfinite(f)) all_values.push_back(f);
    }
    curves.push_back(std::move(s));
  }
  // Solid curves first (the selected one last among them), then dashed and dotted ones.
  std::vector<int> order(curves.size());
  std::iota(order.begin(), order.end(), 0);
  auto rank = [&](int k) {
    if (curves[k].stroke != ch::Stroke::kSolid) return 2;
    return k == ctx.sel.selected ? 1 : 0;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rank(a) < rank(b); });
  std::vector<ch::Series> sorted;
  for (int k : order) sorted.push_back(std::move(curves[k]));
  curves = std::move(sorted);

  // Measured samples near the slice.
  ch::Series dots;
  dots.line = false;
  dots.marker = ch::Marker::kCircle;
  dots.marker_radius = 3;
  dots.colour = kMeasured;
  std::vector<double> dot_values;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (std::abs(d.theta_i[i] - theta_i) > kSliceThetaTolerance) continue;
    if (d.theta_i[i] > 0.5 && azimuth_difference_deg(d.phi_i[i], phi_i) > kSlicePlaneTolerance)
      continue;
    const double rel = signed_azimuth(d.phi_i[i], d.phi_o[i]);
    double x = std::numeric_limits<double>::quiet_NaN();
    if (d.theta_o[i] <= 1.0) {
      x = d.theta_o[i];
    } else if (in_plane) {
      if (std::abs(rel) >= 180.0 - kSlicePlaneTolerance) x = d.theta_o[i];
      if (std::abs(rel) <= kSlicePlaneTolerance) x = -d.theta_o[i];
    } else {
      if (std::abs(rel - 90.0) <= kSlicePlaneTolerance) x = d.theta_o[i];
      if (std::abs(rel + 90.0) <= kSlicePlaneTolerance) x = -d.theta_o[i];
    }
    if (std::isnan(x)) continue;
    double f = 0.0;
    for (int c = 0; c < d.channels; ++c) f += d.brdf[c][i];
    f /= d.channels;
    dots.x.push_back(x), dots.y.push_back(f);
    if (f > 0.0) dot_values.push_back(f);
  }
  all_values.insert(all_values.end(), dot_values.begin(), dot_values.end());

  // Log scale when the values span more than a factor 30 (10th percentile to maximum).
  double top = 1.0, low = 1e-4;
  bool log_scale = false;
  if (!all_values.empty()) {
    std::vector<double> v = all_values;
    std::sort(v.begin(), v.end());
    top = v.back();
    const double p10 = v[v.size() / 10];
    log_scale = top > 30.0 * p10;
    const double smallest =
        dot_values.empty() ? p10 : *std::min_element(dot_values.begin(), dot_values.end());
    low = std::max(top * 1e-4, std::min(p10, smallest) / 1.5);
  }
  const std::string y_label = "BRDF (1/sr)";
  if (log_scale) {
    plot.y = {y_label, low, top * 1.8, ch::Scale::kLog, {}, {}};
  } else {
    double lo = 0.0;
    for (const ch::Series& s : curves) {
      for (double y : s.y) lo = std::min(lo, y);
    }
    for (double y : dots.y) lo = std::min(lo, y);
    plot.y = {y_label, lo, std::max(top * 1.1, lo + 1e-12), ch::Scale::kLinear, {}, {}};
  }
  if (in_plane && theta_i >= kGrazingThetaDeg) {
    ch::Shade band;
    band.x0 = -90.0, band.x1 = -kGrazingThetaDeg;
    band.colour = kGrazingShade;
    plot.shades.push_back(band);
    plot.labels.push_back({-89.0,
                           plot.y.scale == ch::Scale::kLog ? plot.y.max / 1.25 : plot.y.max * 0.95,
                           "grazing", ch::rgb(170, 80, 0), 0.38, ch::Align::kLeft});
  }
  if (in_plane) {
    ch::Series mirror;
    mirror.x = {theta_i, theta_i};
    mirror.y = {plot.y.min, plot.y.max};
    mirror.colour = ch::rgb(150, 150, 150);
    mirror.thickness = 1;
    mirror.stroke = ch::Stroke::kDotted;
    plot.series.push_back(mirror);
  }
  for (ch::Series& s : curves) plot.series.push_back(std::move(s));
  plot.series.push_back(dots);
  plot.notes.push_back(dots.x.empty()
                           ? "no measured sample near this slice"
                           : std::to_string(dots.x.size()) + " measured samples near the slice");
  return ch::draw(plot);
}

cv::Mat slice_figure(const Context& ctx, double phi_i) {
  std::vector<cv::Mat> panels;
  for (bool in_plane : {true, false}) {
    for (double target : {30.0, 60.0, 80.0})
      panels.push_back(slice_panel(ctx, target, phi_i, in_plane));
  }
  const cv::Mat grid = ch::tile(panels, 3);
  std::vector<ch::LegendEntry> legend;
  for (int k = 0; k < static_cast<int>(ctx.sel.candidates.size()); ++k)
    legend.push_back(candidate_legend(ctx, k));
  ch::LegendEntry dots;
  dots.name = "measured";
  dots.colour = kMeasured;
  dots.line = false;
  dots.marker = ch::Marker::kCircle;
  legend.push_back(dots);
  legend.push_back(grazing_shade_legend("grazing_same_side (theta_o >= 70 deg, light side)"));
  const std::string title = "BRDF along slices, light at phi_i = " + fmt(phi_i, "%g") + " deg (" +
                            (phi_i == 0.0 ? "along" : "across") + " the scratches)" +
                            (ctx.data.channels == 3 ? ", mean of R, G, B" : "");
  const std::string subtitle =
      "curves: fitted models; dots: measured samples within " + fmt(kSliceThetaTolerance, "%g") +
      " deg of the slice's theta_i, light and view azimuths within " +
      fmt(kSlicePlaneTolerance, "%g") + " deg of the slice; dotted line: mirror direction";
  return ch::stack_vertical({ch::title_strip(title, grid.cols, 0.55),
                             ch::title_strip(subtitle, grid.cols, 0.42), grid,
                             ch::legend_strip(legend, grid.cols)});
}

constexpr double kResidualLinear = 0.01;  // symmetric-log colour scale: linear within 1 %
constexpr double kResidualLimit = 1.0;    // saturated at 100 %

double residual_position(double r) {
  return ch::symlog_position(r, kResidualLinear, kResidualLimit);
}

cv::Mat residual_figure(const Context& ctx) {
  const Dataset& d = ctx.data;
  std::vector<cv::Mat> panels;
  // At most about 20000 samples drawn per panel (a regular stride beyond).
  const std::size_t stride = std::max<std::size_t>(1, d.size() / 20000);
  // The selected model and its main rival first, side by side.
  std::vector<int> order = {ctx.sel.selected};
  if (ctx.rival >= 0) order.push_back(ctx.rival);
  for (int k = 0; k < static_cast<int>(ctx.sel.candidates.size()); ++k) {
    if (std::find(order.begin(), order.end(), k) == order.end()) order.push_back(k);
  }
  for (int k : order) {
    const Candidate& c = ctx.sel.candidates[k];
    ch::Plot plot;
    plot.width = 430, plot.height = 470;
    plot.title = ctx.display(k);
    const RegionError& g = c.fit.by_region[static_cast<int>(Region::kGrazingSameSide)];
    plot.notes = {"RMSE " + fmt(c.fit.rmse, "%.3g") + "; grazing_same_side rel. error " +
                  (g.count ? percent(g.relative_error) : std::string("(no samples)"))};
    plot.x = {"h_x (along the scratches)", -1.05, 1.05, ch::Scale::kLinear,
              {-1, -0.5, 0, 0.5, 1},       {}};
    plot.y = {"h_y (across the scratches)", -1.05, 1.05, ch::Scale::kLinear,
              {-1, -0.5, 0, 0.5, 1},        {}};
    plot.equal_aspect = true;
    plot.grid = false;
    plot.legend = ch::LegendPlace::kNone;
    for (double theta_h : {30.0, 60.0, 90.0}) {
      ch::Series ring;
      const double r = std::sin(theta_h * kDegToRad);
      for (int j = 0; j <= 120; ++j) {
        ring.x.push_back(r * std::cos(j * 3.0 * kDegToRad));
        ring.y.push_back(r * std::sin(j * 3.0 * kDegToRad));
      }
      ring.colour = ch::rgb(205, 205, 205);
      ring.thickness = 1;
      plot.series.push_back(ring);
      plot.labels.push_back({r * std::cos(225 * kDegToRad) - 0.02,
                             r * std::sin(225 * kDegToRad) - 0.02, fmt(theta_h, "%.0f"),
                             ch::rgb(140, 140, 140), 0.36, ch::Align::kRight});
    }
    struct Point {
      double x, y, r;
      bool grazing;
    };
    const auto predicted = predict(d, c.options.model, evaluable(c));
    std::vector<Point> pts;
    for (std::size_t i = 0; i < d.size(); i += stride) {
      if (!(d.cos_theta_i(i) > 1e-12)) continue;
      double m = 0.0;
      for (int channel = 0; channel < d.channels; ++channel) m += predicted[channel][i];
      m /= d.channels;
      const double y = ctx.measured_mean(i);
      const double r = (m - y) / std::max(y, ctx.residual_floor);
      pts.push_back({d.hx[i], d.hy[i], r, ctx.region[i] == Region::kGrazingSameSide});
    }
    // Small residuals first, so that large ones stay visible; grazing samples last.
    std::stable_sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
      if (a.grazing != b.grazing) return !a.grazing;
      return std::abs(a.r) < std::abs(b.r);
    });
    ch::Series plain, grazing;
    for (const Point& p : pts) {
      ch::Series& s = p.grazing ? grazing : plain;
      s.x.push_back(p.x), s.y.push_back(p.y);
      s.point_colours.push_back(ch::diverging_colour(residual_position(p.r)));
    }
    plain.line = grazing.line = false;
    plain.marker = ch::Marker::kCircle;
    plain.marker_radius = 3;
    grazing.marker = ch::Marker::kSquare;
    grazing.marker_radius = 4;
    grazing.outline = ch::rgb(0, 0, 0);
    grazing.outline_thickness = 1;
    plot.series.push_back(plain);
    plot.series.push_back(grazing);
    panels.push_back(ch::draw(plot));
  }
  const int columns = panels.size() <= 4 ? 2 : 3;
  cv::Mat grid = ch::tile(panels, columns);
  ch::ColourBar bar;
  bar.height = std::min(grid.rows, 520);
  bar.width = 120;
  bar.label = "(model - data) / max(data, floor)";
  for (double v : {-1.0, -0.1, -0.01, 0.0, 0.01, 0.1, 1.0}) {
    bar.positions.push_back(residual_position(v));
    bar.tick_labels.push_back(v == 0.0 ? "0" : (v > 0 ? "+" : "") + percent(v));
  }
  grid = ch::stack_horizontal({grid, ch::draw_colour_bar(bar)});
  std::vector<ch::LegendEntry> legend;
  ch::LegendEntry plain;
  plain.name = "sample (colour = residual)";
  plain.colour = ch::diverging_colour(0.3);
  plain.line = false;
  plain.marker = ch::Marker::kCircle;
  plain.outline = ch::rgb(150, 150, 150);
  legend.push_back(plain);
  ch::LegendEntry graz = plain;
  graz.name = "grazing_same_side sample (outlined square)";
  graz.marker = ch::Marker::kSquare;
  graz.outline = ch::rgb(0, 0, 0);
  legend.push_back(graz);
  ch::LegendEntry rings;
  rings.name = "theta_h = 30, 60, 90 deg";
  rings.colour = ch::rgb(205, 205, 205);
  rings.thickness = 1;
  legend.push_back(rings);
  const std::string title = "Signed relative residual over the half vector (floor " +
                            fmt(ctx.residual_floor, "%.2g") + " in intensity units" +
                            (d.channels == 3 ? ", mean of R, G, B)" : ")") +
                            "; blue: model too low, red: too high";
  return ch::stack_vertical(
      {ch::title_strip(title, grid.cols, 0.55), grid, ch::legend_strip(legend, grid.cols)});
}

cv::Mat region_figure(const Context& ctx) {
  ch::BarChart chart;
  chart.width = std::max(900, 160 * static_cast<int>(ctx.sel.candidates.size()) + 260);
  chart.height = 430;
  chart.title = "Relative error by angular region";
  chart.notes = {"||model - data|| / ||data|| over the region's samples (all channels); log scale"};
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (Region r : kRegions) {
    const std::size_t n = ctx.region_count[static_cast<int>(r)];
    chart.categories.push_back(std::string(region_name(r)));
    chart.category_notes.push_back(n ? std::to_string(n) + " samples" : "no samples");
  }
  for (int k = 0; k < static_cast<int>(ctx.sel.candidates.size()); ++k) {
    const Candidate& c = ctx.sel.candidates[k];
    ch::BarGroup g;
    g.name = ctx.display(k);
    g.colour = candidate_style(c, false).colour;
    for (Region r : kRegions) {
      const RegionError& e = c.fit.by_region[static_cast<int>(r)];
      const double v =
          e.count ? 100.0 * e.relative_error : std::numeric_limits<double>::quiet_NaN();
      g.values.push_back(v);
      if (std::isfinite(v) && v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    chart.groups.push_back(g);
  }
  if (!(hi > 0.0)) lo = 0.01, hi = 1.0;
  lo = std::max(lo / 2.0, hi * 1e-6);
  chart.y = {"relative error (%)", lo, hi * 4.0, ch::Scale::kLog, {}, {}};
  chart.value_label = [](double v) { return percent(v / 100.0); };
  chart.legend = ch::LegendPlace::kNone;
  std::vector<ch::LegendEntry> legend;
  for (const ch::BarGroup& g : chart.groups) {
    ch::LegendEntry e;
    e.name = g.name;
    e.colour = g.colour;
    e.shade = true;
    legend.push_back(e);
  }
  return ch::stack_vertical({ch::draw(chart), ch::legend_strip(legend, chart.width)});
}

// ---------------------------------------------------------------------------------------
// Renders

struct RenderSet {
  std::vector<int> cells;  // candidate indices
  RgbImage cylinder, sphere;
  cv::Mat cylinder_png, sphere_png;
  std::vector<CylinderHighlights> highlights;
  // The lobe is the same all over the top face (an isotropic lobe: a = b makes it depend on
  // the normal's angle to H alone), so the "highlights" measured there mean nothing.
  std::vector<bool> top_uniform;
  Vec3<double> light, view;
  double exposure = 1.0;         // cylinder PNG
  double sphere_exposure = 1.0;  // sphere PNG
};

double white_point_exposure(std::vector<float>* lit) {
  if (lit->empty()) return 1.0;
  const std::size_t at = std::min(lit->size() - 1, static_cast<std::size_t>(0.998 * lit->size()));
  std::nth_element(lit->begin(), lit->begin() + at, lit->end());
  return (*lit)[at] > 0.0f ? 1.0 / (*lit)[at] : 1.0;
}

// The paper's figure-10 set-up: a distant light and eye with hx, hy, hz > 0, so that claim 1
// applies; the top face and the side at theta = alpha are both lit and seen.
constexpr double kLightTheta = 60.0, kLightPhi = 0.0, kViewTheta = 50.0, kViewPhi = 90.0;

RenderSet make_renders(const Context& ctx, const ReportOptions& options,
                       const ProgressFn& progress) {
  RenderSet set;
  set.cells = render_order(ctx.sel, ctx.rival);
  if (set.cells.empty()) return set;
  set.light = world_direction(kLightTheta, kLightPhi);
  set.view = world_direction(kViewTheta, kViewPhi);
  RenderOptions ro;
  ro.width = ro.height = options.render_size;
  ro.samples = options.render_samples;
  ro.background = {0.03f, 0.03f, 0.03f};  // dark grey, so unlit faces stand out from it
  std::vector<RgbImage> cyl, sph;
  // Background pixels of each scene, side by side as in the images: the PNGs paint them one
  // fixed dark grey whatever the exposure (which would otherwise scale the grey with it).
  std::vector<cv::Mat> cyl_background, sph_background;
  std::vector<std::vector<RimMark>> marks;
  std::vector<float> lit_cylinder, lit_sphere;
  Scene cylinder_scene;
  Scene sphere_scene;
  sphere_scene.kind = SceneKind::kSphere;
  for (int k : set.cells) {
    const Candidate& c = ctx.sel.candidates[k];
    if (progress) progress("rendering the brushed cylinder and sphere under " + c.label + "...");
    const Render rc = render(c.fit.params, cylinder_scene, set.light, set.view, ro);
    const Render rs = render(c.fit.params, sphere_scene, set.light, set.view, ro);
    const CylinderHighlights h = measure_cylinder_highlights(rc);
    marks.push_back(alpha_marks(rc, h));
    set.highlights.push_back(h);
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (std::size_t p = 0; p < rc.lobe.size(); ++p) {
      if (rc.face[p] != Face::kTop || !(rc.lobe[p] > 0.0)) continue;
      lo = std::min(lo, rc.lobe[p]), hi = std::max(hi, rc.lobe[p]);
    }
    set.top_uniform.push_back(hi > 0.0 && hi - lo <= 1e-9 * hi);
    for (const Render* r : {&rc, &rs}) {
      std::vector<float>& lit = r == &rc ? lit_cylinder : lit_sphere;
      for (int y = 0; y < r->height(); ++y) {
        for (int x = 0; x < r->width(); ++x) {
          if (r->face[r->index(x, y)] == Face::kBackground) continue;
          const float* p = r->image.at(x, y);
          lit.push_back((p[0] + p[1] + p[2]) / 3.0f);
        }
      }
    }
    cyl.push_back(rc.image);
    sph.push_back(rs.image);
    for (const Render* r : {&rc, &rs}) {
      cv::Mat mask(r->height(), r->width(), CV_8U, cv::Scalar(0));
      for (int y = 0; y < r->height(); ++y) {
        for (int x = 0; x < r->width(); ++x) {
          if (r->face[r->index(x, y)] == Face::kBackground) mask.at<unsigned char>(y, x) = 255;
        }
      }
      (r == &rc ? cyl_background : sph_background).push_back(mask);
    }
  }
  set.cylinder = hstack(cyl);
  set.sphere = hstack(sph);
  // One exposure per scene for every cell, so that brightness compares across models: the
  // 99.8th percentile of the scene's lit pixels maps to white.
  set.exposure = white_point_exposure(&lit_cylinder);
  set.sphere_exposure = white_point_exposure(&lit_sphere);
  std::vector<std::string> captions;
  for (int k : set.cells) captions.push_back(ctx.display(k));
  const cv::Scalar grey(48, 48, 48);
  cv::Mat background;
  cv::Mat png = tone_map(set.cylinder, ToneMap{set.exposure, ToneCurve::kClamp});
  cv::hconcat(cyl_background, background);
  png.setTo(grey, background);
  for (std::size_t i = 0; i < marks.size(); ++i) {
    draw_marks(png, static_cast<int>(i) * ro.width, marks[i]);
  }
  set.cylinder_png = add_captions(png, ro.width, captions);
  cv::Mat sphere_png = tone_map(set.sphere, ToneMap{set.sphere_exposure, ToneCurve::kClamp});
  cv::hconcat(sph_background, background);
  sphere_png.setTo(grey, background);
  set.sphere_png = add_captions(sphere_png, ro.width, captions);
  return set;
}

// ---------------------------------------------------------------------------------------
// report.json

nlohmann::json candidate_json(const Candidate& c) {
  nlohmann::json j = fit_result_json(c.fit);
  j["label"] = c.label;
  j["heldout_rmse"] = number(c.heldout_rmse);
  j["heldout_stderr"] = number(c.heldout_stderr);
  j["delta_bic"] = number(c.delta_bic);
  return j;
}

nlohmann::json range_json(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

nlohmann::json dataset_json(const Context& ctx) {
  const Dataset& d = ctx.data;
  nlohmann::json regions = nlohmann::json::object();
  for (Region r : kRegions)
    regions[std::string(region_name(r))] = ctx.region_count[static_cast<int>(r)];
  return {{"file", ctx.in.data_path},
          {"n_samples", d.size()},
          {"channels", d.channels},
          {"has_sigma", d.has_sigma},
          {"counts_by_region", regions},
          {"theta_i_deg", range_json(d.theta_i)},
          {"theta_o_deg", range_json(d.theta_o)},
          {"phi_i_deg", range_json(d.phi_i)},
          {"phi_o_deg", range_json(d.phi_o)},
          {"warnings", ctx.in.csv_warnings}};
}

nlohmann::json direction_json(const Vec3<double>& w, double theta, double phi) {
  return {{"theta_deg", theta}, {"phi_deg", phi}, {"world", {w.x(), w.y(), w.z()}}};
}

// ---------------------------------------------------------------------------------------
// report.html

std::string esc(std::string_view s) { return html_escape(s); }

std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read back '" + path + "'");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in),
                                    std::istreambuf_iterator<char>());
}

std::string data_uri_png(const std::string& path) {
  return "data:image/png;base64," + base64_encode(read_bytes(path));
}

// Parameter value +- standard error in HTML ("held" for gauge-fixed parameters).
std::string html_param(const FitResult& r, const NamedValue& v) {
  const NamedValue* e = find_named(r.stderrs, v.name);
  std::string out = esc(value_with_error(v, e, "%.4g", " \u00b1 "));
  if (e == nullptr) out += " <span class=\"held\">(held)</span>";
  return out;
}

std::string face_cell(const FaceHighlight& f, bool alpha_defined) {
  if (!f.found) return "not found";
  std::string s = fmt(f.theta_deg, "%.1f") + "&deg;";
  if (alpha_defined) {
    s += " (claim " + fmt(f.expected_deg, "%.1f") + "&deg;, error " + fmt(f.error_deg, "%+.1f") +
         "&deg;; pixel " + fmt(f.pixel_angle_deg, "%.1f") + "&deg;)";
  }
  return s;
}

const char* kCss = R"CSS(
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 24px auto;
       max-width: 1500px; padding: 0 20px; color: #1d1d1f; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: 4px; margin-top: 2em; }
code, pre { font-family: Menlo, Consolas, monospace; font-size: 0.92em; }
pre { background: #f6f6f6; padding: 8px 12px; overflow-x: auto; white-space: pre-wrap; }
table { border-collapse: collapse; margin: 10px 0 16px 0; font-size: 0.92em; }
th, td { border: 1px solid #d0d0d0; padding: 4px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.selected td { background: #fff7d6; font-weight: 600; }
.chosen { background: #fff7d6; border-left: 6px solid #e0a800; padding: 10px 18px; margin: 16px 0; }
.chosen h2 { border: none; margin: 0.2em 0; }
.reason { font-size: 1.08em; }
.meta { color: #555; }
.held { color: #777; font-size: 0.9em; }
.warn { color: #a33; }
figure { margin: 16px 0 24px 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #444; max-width: 1100px; margin-top: 4px; }
nav a { margin-right: 14px; }
)CSS";

struct ImageFile {
  std::string file;
  std::string what;
};

std::string figure(const std::string& dir, const ImageFile& img, const std::string& caption_html) {
  return "<figure><img alt=\"" + esc(img.what) + "\" src=\"" + data_uri_png(dir + "/" + img.file) +
         "\"><figcaption>" + caption_html + " <span class=\"meta\">(" + esc(img.file) +
         ")</span></figcaption></figure>\n";
}

std::string make_html(const Context& ctx, const std::string& stage, const ReportOptions& options,
                      const std::vector<std::string>& summary, const RenderSet& renders,
                      const std::vector<ImageFile>& images,
                      const std::vector<std::string>& exr_files) {
  const Selection& sel = ctx.sel;
  const Dataset& d = ctx.data;
  const Candidate& chosen = sel.candidates[sel.selected];
  auto image = [&](const std::string& file) -> const ImageFile& {
    for (const ImageFile& i : images) {
      if (i.file == file) return i;
    }
    throw Error("internal: no image " + file);
  };
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>anisofit model comparison: " << esc(ctx.in.data_path) << "</title>\n<style>" << kCss
    << "</style>\n</head>\n<body>\n";
  h << "<h1>Model comparison: <code>" << esc(ctx.in.data_path) << "</code></h1>\n";
  h << "<p class=\"meta\">" << d.size() << " samples, " << d.channels
    << (d.channels == 1 ? " channel" : " channels (R, G, B)") << ", "
    << (d.has_sigma ? "with sigma" : "without sigma") << "; " << sel.candidates.size()
    << " candidate models, "
    << (ctx.in.compare.folds >= 2 ? std::to_string(ctx.in.compare.folds) + "-fold held-out error"
                                  : std::string("no held-out error"))
    << ", residual " << esc(residual_space_name(ctx.in.compare.residual)) << "; fitted in "
    << fmt(sel.seconds, "%.1f") << " s";
  if (!options.generator.empty()) h << "; " << esc(options.generator);
  h << ".</p>\n";
  if (!options.command_line.empty()) {
    h << "<p class=\"meta\">Made by <code>" << esc(options.command_line) << "</code></p>\n";
  }
  h << "<nav><a href=\"#selected\">Selected model</a><a href=\"#data\">Dataset</a>"
    << "<a href=\"#models\">Models</a><a href=\"#part\">Where the models part</a>"
    << "<a href=\"#slices\">Slices</a><a href=\"#renders\">Renders</a>"
    << "<a href=\"#noise\">Noise model</a><a href=\"#files\">Files</a></nav>\n";

  // The choice, in a box.
  h << "<div class=\"chosen\" id=\"selected\"><h2>Selected: " << esc(chosen.label) << "</h2>\n"
    << "<p class=\"reason\">" << esc(sel.reason) << "</p>\n<ul>\n";
  for (std::size_t i = 1; i < summary.size(); ++i) {
    std::string line = summary[i];
    for (std::size_t at = line.find(" +- "); at != std::string::npos; at = line.find(" +- ", at)) {
      line.replace(at, 4, " \u00b1 ");
    }
    h << "<li>" << esc(line) << "</li>\n";
  }
  h << "</ul>\n<p class=\"meta\">Rule: the lowest BIC wins, except that a simpler candidate within "
    << fmt(kBicIndifference, "%g")
    << " of it is preferred (a BIC difference that small is not positive evidence for the extra "
       "parameters). Held-out errors are shown beside BIC; the reason says when they "
       "disagree.</p>\n"
    << "</div>\n";

  // Dataset.
  h << "<h2 id=\"data\">The dataset</h2>\n<table>\n"
    << "<tr><th>file</th><td><code>" << esc(ctx.in.data_path) << "</code></td></tr>\n"
    << "<tr><th>samples</th><td class=\"num\">" << d.size() << "</td></tr>\n"
    << "<tr><th>channels</th><td>" << d.channels << "</td></tr>\n"
    << "<tr><th>sigma in the file</th><td>" << (d.has_sigma ? "yes" : "no") << "</td></tr>\n";
  auto range_row = [&](const char* name, const std::vector<double>& v) {
    if (v.empty()) return;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    h << "<tr><th>" << name << "</th><td>" << fmt(*lo, "%.4g") << "&deg; to " << fmt(*hi, "%.4g")
      << "&deg;</td></tr>\n";
  };
  range_row("&theta;<sub>i</sub>", d.theta_i);
  range_row("&theta;<sub>o</sub>", d.theta_o);
  range_row("&phi;<sub>i</sub>", d.phi_i);
  range_row("&phi;<sub>o</sub>", d.phi_o);
  for (Region r : kRegions) {
    h << "<tr><th>" << region_name(r) << "</th><td class=\"num\">"
      << ctx.region_count[static_cast<int>(r)] << "</td></tr>\n";
  }
  h << "</table>\n";
  h << "<p>Regions: <b>grazing_same_side</b> &theta;<sub>i</sub>, &theta;<sub>o</sub> &ge; 70&deg; "
       "and "
       "|&phi;<sub>o</sub> &minus; &phi;<sub>i</sub>| &le; 60&deg; (light and eye low on the same "
       "side, "
       "where model O is exactly 0 and model T is not); <b>specular</b> eye within 10&deg; of the "
       "mirror direction; <b>retro</b> eye within 10&deg; of the light; <b>other</b> the rest. "
       "&phi; = 0 is the nominal scratch direction.</p>\n";
  for (const std::string& w : ctx.in.csv_warnings) h << "<p class=\"warn\">" << esc(w) << "</p>\n";
  h << figure(
      stage, image("coverage.png"),
      "Where the samples are. Left: incidence against view polar angle. Right: view "
      "directions about the light&rsquo;s azimuth (radius &theta;<sub>o</sub>, angle "
      "&phi;<sub>o</sub> &minus; &phi;<sub>i</sub>). Shaded: the grazing_same_side region "
      "(on the left it is only the polar part of the condition; the colour of a dot gives its "
      "region).");

  // Models.
  h << "<h2 id=\"models\">The models</h2>\n";
  h << "<p>Every member of the family was fitted to the same data and weights. Standard errors: "
    << esc(chosen.fit.covariance_kind)
    << ". Gauge of each fit in the parameter table "
       "(one of c, ks is held; the gauge-invariant quantities do not depend on it).</p>\n";
  h << "<table>\n<tr><th>model</th><th>free</th><th>RMSE</th><th>held-out RMSE</th><th>AIC</th>"
       "<th>BIC</th><th>&Delta;BIC</th><th>converged</th><th>seconds</th></tr>\n";
  for (int k = 0; k < static_cast<int>(sel.candidates.size()); ++k) {
    const Candidate& c = sel.candidates[k];
    h << "<tr" << (k == sel.selected ? " class=\"selected\"" : "") << "><td>" << esc(c.label)
      << (k == sel.selected ? " (selected)" : "") << "</td><td class=\"num\">" << c.fit.n_free
      << "</td><td class=\"num\">" << fmt(c.fit.rmse) << "</td><td class=\"num\">"
      << (std::isfinite(c.heldout_rmse)
              ? fmt(c.heldout_rmse) + " &plusmn; " + fmt(c.heldout_stderr, "%.2g")
              : "n/a")
      << "</td><td class=\"num\">" << fmt(c.fit.aic, "%.1f") << "</td><td class=\"num\">"
      << fmt(c.fit.bic, "%.1f") << "</td><td class=\"num\">" << fmt(c.delta_bic, "%.1f")
      << "</td><td>" << (c.fit.converged ? "yes" : "<span class=\"warn\">no</span>")
      << "</td><td class=\"num\">" << fmt(c.fit.seconds, "%.2f") << "</td></tr>\n";
  }
  h << "</table>\n<p class=\"meta\">RMSE in intensity units (I = f cos &theta;<sub>i</sub>), "
       "unweighted, over all channels. Held-out RMSE: refits on k&minus;1 folds predicting the "
       "remaining one, &plusmn; the standard error over folds.</p>\n";

  h << "<h3>Parameters &plusmn; standard errors</h3>\n<table>\n<tr><th>model</th><th>gauge</th>"
       "<th>parameters</th><th>gauge-invariant</th></tr>\n";
  for (int k = 0; k < static_cast<int>(sel.candidates.size()); ++k) {
    const Candidate& c = sel.candidates[k];
    h << "<tr" << (k == sel.selected ? " class=\"selected\"" : "") << "><td>" << esc(c.label)
      << "</td><td>" << esc(c.fit.gauge) << "</td><td>";
    for (const NamedValue& v : c.fit.values) {
      h << esc(v.name) << (v.name == "psi" ? " (deg)" : "") << " = " << html_param(c.fit, v)
        << "<br>";
    }
    h << "</td><td>";
    for (std::size_t i = 0; i < c.fit.invariants.size(); ++i) {
      const NamedValue& v = c.fit.invariants[i];
      const NamedValue* e =
          i < c.fit.invariant_stderrs.size() ? &c.fit.invariant_stderrs[i] : nullptr;
      h << esc(v.name) << " = " << esc(value_with_error(v, e, "%.4g", " \u00b1 ")) << "<br>";
    }
    if (c.fit.invariants.empty()) h << "&mdash;";
    h << "</td></tr>\n";
  }
  h << "</table>\n";

  h << "<h3>Error by region</h3>\n<table>\n<tr><th>model</th>";
  for (Region r : kRegions) {
    h << "<th>" << region_name(r) << " (" << ctx.region_count[static_cast<int>(r)] << ")</th>";
  }
  h << "</tr>\n";
  for (int k = 0; k < static_cast<int>(sel.candidates.size()); ++k) {
    const Candidate& c = sel.candidates[k];
    h << "<tr" << (k == sel.selected ? " class=\"selected\"" : "") << "><td>" << esc(c.label)
      << "</td>";
    for (Region r : kRegions) {
      const RegionError& e = c.fit.by_region[static_cast<int>(r)];
      if (e.count == 0) {
        h << "<td>&mdash;</td>";
      } else {
        h << "<td class=\"num\">RMSE " << fmt(e.rmse, "%.3g") << "; rel. "
          << percent(e.relative_error) << "</td>";
      }
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p class=\"meta\">Relative error: ||model &minus; data|| / ||data|| over the "
       "region&rsquo;s samples.</p>\n";

  bool any_warning = false;
  for (const Candidate& c : sel.candidates) any_warning = any_warning || !c.fit.warnings.empty();
  h << "<h3>Warnings</h3>\n";
  if (!any_warning) {
    h << "<p>No fit reported a warning.</p>\n";
  } else {
    h << "<ul>\n";
    for (const Candidate& c : sel.candidates) {
      for (const Warning& w : c.fit.warnings) {
        h << "<li><b>" << esc(c.label) << "</b>: " << esc(warning_message(w)) << "</li>\n";
      }
    }
    h << "</ul>\n";
  }

  // Where the models part.
  h << "<h2 id=\"part\">Where the models part</h2>\n";
  h << figure(
      stage, image("region_errors.png"),
      "Relative error of each candidate in each angular region (log scale). Model O&rsquo;s "
      "lobe is exactly 0 in grazing_same_side: there it has only its diffuse term to offer.");
  h << figure(stage, image("residuals.png"),
              "Signed relative residual (model &minus; data) / max(data, floor) of every sample, "
              "placed at the projection (h<sub>x</sub>, h<sub>y</sub>) of its half vector in the "
              "surface frame (x along the scratches; the rings are &theta;<sub>h</sub> = 30&deg;, "
              "60&deg;, 90&deg;). Symmetric-log colours: linear within &plusmn;1%, saturated at "
              "&plusmn;100%. Outlined squares are grazing_same_side samples, near the rim.");

  // Slices.
  h << "<h2 id=\"slices\">Slices</h2>\n<p>Each candidate&rsquo;s BRDF along a slice of fixed "
       "light, evaluated densely (curves), and the measured samples that lie near the slice "
       "(dots). "
       "<b>In plane</b>: &phi;<sub>o</sub> = &phi;<sub>i</sub> + 180&deg; for positive "
       "&theta;<sub>o</sub> (the mirror side) and &phi;<sub>o</sub> = &phi;<sub>i</sub> for "
       "negative "
       "&theta;<sub>o</sub> (the light&rsquo;s side, where grazing_same_side lies). <b>Cross "
       "plane</b>: "
       "&phi;<sub>o</sub> = &phi;<sub>i</sub> &plusmn; 90&deg;. The polar angle of the light is "
       "the "
       "measured one nearest 30&deg;, 60&deg; and 80&deg; (shown in each title).</p>\n";
  h << figure(stage, image("slices_phi0.png"),
              "Light along the scratches (&phi;<sub>i</sub> = 0).");
  h << figure(stage, image("slices_phi90.png"),
              "Light across the scratches (&phi;<sub>i</sub> = 90&deg;).");

  // Renders.
  h << "<h2 id=\"renders\">Renders</h2>\n";
  if (renders.cells.empty()) {
    h << "<p>No candidate has a specular lobe: nothing to render.</p>\n";
  } else {
    h << "<p>The paper&rsquo;s brushed cylinder (top face brushed in circles, side around the "
         "circumference; docs/models.md claim 1) under each fitted model with a lobe, same light, "
         "eye "
         "and "
         "exposure ("
      << fmt(renders.exposure, "%.3g")
      << "&times;, clamped; the EXR files hold the linear values). Light &theta; = "
      << fmt(kLightTheta, "%g") << "&deg;, &phi; = " << fmt(kLightPhi, "%g")
      << "&deg;; eye &theta; = " << fmt(kViewTheta, "%g")
      << "&deg;, &phi; = " << fmt(kViewPhi, "%g")
      << "&deg; (world frame, &theta; from +y). Orange triangles mark the rim points at "
         "&theta; = &alpha; and &alpha; + 180&deg;, where claim 1 puts model T&rsquo;s "
         "highlights.</p>\n";
    h << figure(stage, image("cylinder.png"), "Brushed cylinder, one model per cell.");
    h << "<table>\n<tr><th>model</th><th>&alpha;</th><th>top</th><th>top, "
         "opposite</th><th>side</th>"
         "<th>side &minus; top</th><th>lined up</th></tr>\n";
    for (std::size_t i = 0; i < renders.cells.size(); ++i) {
      const CylinderHighlights& hl = renders.highlights[i];
      const bool flat = renders.top_uniform[i];
      const std::string flat_cell = "none: the top face is uniform (isotropic lobe)";
      h << "<tr" << (renders.cells[i] == sel.selected ? " class=\"selected\"" : "") << "><td>"
        << esc(sel.candidates[renders.cells[i]].label) << "</td><td class=\"num\">"
        << (hl.alpha_defined ? fmt(hl.alpha_deg, "%.1f") + "&deg;" : std::string("undefined"))
        << "</td><td>" << (flat ? flat_cell : face_cell(hl.top, hl.alpha_defined)) << "</td><td>"
        << (flat ? flat_cell : face_cell(hl.top_opposite, hl.alpha_defined)) << "</td><td>"
        << face_cell(hl.side, hl.alpha_defined) << "</td><td class=\"num\">"
        << (hl.comparable && !flat ? fmt(hl.side_minus_top_deg, "%+.1f") + "&deg;"
                                   : std::string("&mdash;"))
        << "</td><td>" << (hl.comparable && !flat ? (hl.aligned ? "yes" : "no") : "&mdash;")
        << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"meta\">Highlight angles are surface angles &theta; = atan2(z, x) of "
         "the brightest point on each face, refined by a parabola; &lsquo;claim&rsquo; is where "
         "claim 1 puts model T&rsquo;s highlight, &lsquo;pixel&rsquo; the angle one pixel subtends "
         "there. Model T&rsquo;s top and side highlights line up at &alpha;; model O&rsquo;s "
         "generally do not.</p>\n";
    h << figure(stage, image("sphere.png"),
                "Sphere brushed straight along the world x axis, same models, light and eye; one "
                "exposure for all cells (" +
                    fmt(renders.sphere_exposure, "%.3g") + "&times;, clamped).");
  }

  // Noise.
  std::string noise = sel.noise_model;
  if (!noise.empty())
    noise[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(noise[0])));
  h << "<h2 id=\"noise\">How the noise was modelled</h2>\n<p>" << esc(noise) << ".</p>\n";
  if (!d.has_sigma) {
    h << "<p>Estimated noise: floor s<sub>0</sub> = " << fmt(sel.noise_floor)
      << " (intensity units), relative s<sub>1</sub> = " << fmt(sel.noise_relative)
      << " (a fraction of the intensity). Every candidate was fitted with the weights "
         "1/&sigma;<sub>I</sub>, so that its likelihood (and hence AIC and BIC) does not treat "
         "bright "
         "and dark samples as equally noisy.</p>\n";
  }
  h << "<p>Residual space: " << esc(residual_space_name(ctx.in.compare.residual))
    << "; loss: " << esc(loss_name(ctx.in.compare.loss)) << ".</p>\n";

  // Files.
  h << "<h2 id=\"files\">Files</h2>\n<p>Beside this page: <code>report.json</code> (every number "
       "above), the PNG figures shown here";
  if (!exr_files.empty()) {
    h << ", and the linear renders ";
    for (std::size_t i = 0; i < exr_files.size(); ++i) {
      h << (i ? ", " : "") << "<a href=\"" << esc(exr_files[i]) << "\"><code>" << esc(exr_files[i])
        << "</code></a>";
    }
    h << " (OpenEXR, 32-bit float RGB, no tone mapping)";
  }
  h << ".</p>\n</body>\n</html>\n";
  return h.str();
}

// ---------------------------------------------------------------------------------------
// The report is written into a staging folder, then swapped into place (io/staged_dir.h).

std::string strip_trailing_separators(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

// Image files an existing report.json in `dir` lists (plain names only), to remove those the
// new report does not make.
std::vector<std::string> previous_images(const std::string& dir) {
  std::vector<std::string> names;
  std::ifstream in(fs::path(dir) / "report.json");
  if (!in) return names;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (!j.contains("images") || !j["images"].is_array()) return names;
    for (const auto& v : j["images"]) {
      if (!v.is_string()) continue;
      const std::string name = v.get<std::string>();
      const bool plain = !name.empty() && name.find('/') == std::string::npos && name[0] != '.';
      const bool image = name.ends_with(".png") || name.ends_with(".exr");
      if (plain && image) names.push_back(name);
    }
  } catch (const nlohmann::json::exception&) {
    // Not our report.json: leave every file alone.
  }
  return names;
}

}  // namespace

// ---------------------------------------------------------------------------------------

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

int main_rival(const Selection& sel) {
  if (sel.candidates.empty()) return -1;
  const Candidate& s = sel.candidates[sel.selected];
  int best = -1;
  for (int i = 0; i < static_cast<int>(sel.candidates.size()); ++i) {
    const Candidate& c = sel.candidates[i];
    if (i == sel.selected || !has_lobe(c)) continue;
    const bool other = !has_lobe(s) || member_lobe(c.options.model) != member_lobe(s.options.model);
    if (!other) continue;
    if (best < 0 || c.fit.bic < sel.candidates[best].fit.bic) best = i;
  }
  return best;
}

std::vector<std::string> summary_lines(const Selection& sel) {
  std::vector<std::string> lines;
  if (sel.candidates.empty()) return lines;
  const Candidate& s = sel.candidates[sel.selected];
  lines.push_back("selected: " + s.label + ": " + sel.reason);

  std::string params = "parameters (gauge " + s.fit.gauge + "):";
  bool first = true;
  auto add = [&](const NamedValue& v, const NamedValue* e, const std::string& unit) {
    params += std::string(first ? " " : ", ") + v.name + " = " + (v.values.size() > 1 ? "[" : "") +
              value_with_error(v, e) + (v.values.size() > 1 ? "]" : "") + unit;
    first = false;
  };
  for (std::size_t i = 0; i < s.fit.invariants.size(); ++i) {
    add(s.fit.invariants[i],
        i < s.fit.invariant_stderrs.size() ? &s.fit.invariant_stderrs[i] : nullptr, "");
  }
  if (s.options.free_psi) {
    if (const NamedValue* psi = find_named(s.fit.values, "psi"))
      add(*psi, find_named(s.fit.stderrs, "psi"), " deg");
  }
  // kd when the fit says it is there (more than two standard errors above 0 in a channel).
  if (const NamedValue* kd = find_named(s.fit.values, "kd")) {
    const NamedValue* e = find_named(s.fit.stderrs, "kd");
    bool significant = !has_lobe(s);
    for (std::size_t c = 0; c < kd->values.size(); ++c) {
      const double se = e != nullptr && c < e->values.size() ? e->values[c] : 0.0;
      if (kd->values[c] > 2.0 * se && kd->values[c] > 0.0) significant = true;
    }
    if (significant) add(*kd, e, "");
  }
  lines.push_back(params);

  const int rival = main_rival(sel);
  if (rival < 0) {
    lines.push_back("where the models part: no candidate of another form to compare with");
    return lines;
  }
  const Candidate& r = sel.candidates[rival];
  // Regions of at least kMinRegionSamples samples first: a ratio of errors over a handful
  // of samples says little.
  constexpr std::size_t kMinRegionSamples = 10;
  int where = -1;
  for (const std::size_t min_count : {kMinRegionSamples, std::size_t{1}}) {
    double most = -1.0;
    for (Region region : kRegions) {
      const int k = static_cast<int>(region);
      const RegionError& a = s.fit.by_region[k];
      const RegionError& b = r.fit.by_region[k];
      if (a.count < min_count) continue;
      const double gap =
          std::abs(std::log(std::max(a.relative_error, 1e-12) / std::max(b.relative_error, 1e-12)));
      if (gap > most) most = gap, where = k;
    }
    if (where >= 0) break;
  }
  if (where < 0) {
    lines.push_back("where the models part: no region holds samples");
    return lines;
  }
  const RegionError& a = s.fit.by_region[where];
  const RegionError& b = r.fit.by_region[where];
  lines.push_back("where the models part: " + std::string(region_name(kRegions[where])) + " (" +
                  std::to_string(a.count) + (a.count == 1 ? " sample" : " samples") +
                  "), relative error " + s.label + " " + percent(a.relative_error) + " vs " +
                  r.label + " " + percent(b.relative_error) + "; overall RMSE " +
                  fmt(s.fit.rmse, "%.3g") + " vs " + fmt(r.fit.rmse, "%.3g"));
  return lines;
}

ReportFiles write_report(const ReportInput& in, const std::string& dir,
                         const ReportOptions& options, const ProgressFn& progress) {
  if (in.data == nullptr || in.selection == nullptr || in.selection->candidates.empty()) {
    throw Error("internal: write_report needs a dataset and a selection with candidates");
  }
  const Dataset& d = *in.data;
  const Selection& sel = *in.selection;
  Context ctx{in, d, sel, {}, {}, main_rival(sel), 0.0};
  ctx.region.resize(d.size());
  double max_mean = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    ctx.region[i] = classify_sample(d, i);
    ++ctx.region_count[static_cast<int>(ctx.region[i])];
    max_mean = std::max(max_mean, ctx.measured_mean(i));
  }
  // Floor of the relative residual: the estimated additive noise, and never below 1e-4 of the
  // brightest sample (so that samples at the noise level do not show as huge relative errors).
  ctx.residual_floor = std::max(sel.noise_floor, 1e-4 * max_mean);
  if (!(ctx.residual_floor > 0.0)) ctx.residual_floor = 1e-12;

  StagedDir staging(dir);
  std::vector<ImageFile> images;
  std::vector<std::string> files;
  auto png = [&](const std::string& name, const std::string& what, const cv::Mat& m) {
    write_png(staging.file(name), m);
    images.push_back({name, what});
    files.push_back(name);
  };
  if (progress) progress("drawing charts...");
  png("coverage.png", "measurement design by angular region", coverage_figure(ctx));
  png("slices_phi0.png", "BRDF along in-plane and cross-plane slices, light along the scratches",
      slice_figure(ctx, 0.0));
  png("slices_phi90.png", "BRDF along in-plane and cross-plane slices, light across the scratches",
      slice_figure(ctx, 90.0));
  png("residuals.png", "signed relative residual over the half vector, per model",
      residual_figure(ctx));
  png("region_errors.png", "relative error by angular region, per model", region_figure(ctx));

  const RenderSet renders = make_renders(ctx, options, progress);
  std::vector<std::string> exr_files;
  nlohmann::json highlights = nlohmann::json::array();
  if (!renders.cells.empty()) {
    write_exr(staging.file("cylinder.exr"), renders.cylinder);
    write_exr(staging.file("sphere.exr"), renders.sphere);
    exr_files = {"cylinder.exr", "sphere.exr"};
    files.insert(files.end(), exr_files.begin(), exr_files.end());
    png("cylinder.png", "brushed cylinder under each model with a lobe", renders.cylinder_png);
    png("sphere.png", "straight-brushed sphere under each model with a lobe", renders.sphere_png);
    for (std::size_t i = 0; i < renders.cells.size(); ++i) {
      const Candidate& c = sel.candidates[renders.cells[i]];
      highlights.push_back({{"label", c.label},
                            {"model", std::string(member_name(c.options.model))},
                            {"cell", i},
                            {"light", direction_json(renders.light, kLightTheta, kLightPhi)},
                            {"view", direction_json(renders.view, kViewTheta, kViewPhi)},
                            {"measurement", highlights_to_json(renders.highlights[i])},
                            {"top_face_uniform", renders.top_uniform[i]},
                            {"text", format_highlights(renders.highlights[i])}});
    }
  }

  if (progress) progress("writing report.json and report.html...");
  const std::vector<std::string> summary = summary_lines(sel);
  nlohmann::json j;
  j["format"] = "anisofit comparison report 1";
  j["generator"] = options.generator;
  j["command_line"] = options.command_line;
  j["selected_model"] =
      sel.selected_model.empty() ? nlohmann::json(nullptr) : nlohmann::json(sel.selected_model);
  j["selected_label"] = sel.candidates[sel.selected].label;
  j["selected_index"] = sel.selected;
  j["main_rival_label"] =
      ctx.rival >= 0 ? nlohmann::json(sel.candidates[ctx.rival].label) : nlohmann::json();
  j["reason"] = sel.reason;
  j["summary"] = summary;
  j["models"] = nlohmann::json::array();
  for (const Candidate& c : sel.candidates) j["models"].push_back(candidate_json(c));
  j["noise_model"] = sel.noise_model;
  j["noise"] = {{"from_file", d.has_sigma},
                {"floor", number(sel.noise_floor)},
                {"relative", number(sel.noise_relative)}};
  j["dataset"] = dataset_json(ctx);
  j["highlights"] = highlights;
  j["images"] = nlohmann::json::array();
  j["figures"] = nlohmann::json::array();
  for (const ImageFile& i : images) {
    j["images"].push_back(i.file);
    j["figures"].push_back({{"file", i.file}, {"what", i.what}});
  }
  for (const std::string& e : exr_files) {
    j["images"].push_back(e);
    j["figures"].push_back(
        {{"file", e},
         {"what", "linear render (OpenEXR, float RGB) of " +
                      std::string(e == "cylinder.exr" ? "the cylinder" : "the sphere")}});
  }
  j["residual_floor"] = ctx.residual_floor;
  j["options"] = {{"folds", in.compare.folds},
                  {"seed", in.compare.seed},
                  {"residual", residual_space_name(in.compare.residual)},
                  {"loss", loss_name(in.compare.loss)},
                  {"threads", in.compare.threads},
                  {"with_psi_free", in.compare.with_psi_free}};
  j["seconds"] = sel.seconds;
  write_file_atomically(staging.file("report.json"),
                        [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  files.push_back("report.json");

  const std::string html =
      make_html(ctx, staging.path(), options, summary, renders, images, exr_files);
  write_file_atomically(staging.file("report.html"), [&](std::ostream& out) { out << html; });
  files.push_back("report.html");

  const std::vector<std::string> stale = previous_images(dir);
  staging.commit(files, stale);

  ReportFiles out;
  out.dir = strip_trailing_separators(dir);
  out.html = (fs::path(out.dir) / "report.html").string();
  out.json_path = (fs::path(out.dir) / "report.json").string();
  out.json = std::move(j);
  out.files = files;
  return out;
}

ComparisonOutcome run_comparison(const ComparisonRequest& request, const ProgressFn& progress) {
  ComparisonOutcome outcome;
  {
    std::error_code ec;
    const fs::file_status st = fs::status(strip_trailing_separators(request.out_dir), ec);
    if (fs::exists(st) && !fs::is_directory(st)) {
      throw Error("--out '" + request.out_dir + "' exists and is not a directory");
    }
  }
  auto t0 = Clock::now();
  if (progress) progress("loading " + request.data_path + "...");
  ReadReport csv;
  const Dataset data = read_dataset(request.data_path, request.read, &csv);
  outcome.load_seconds = seconds_since(t0);
  if (request.compare.folds > 0 && static_cast<std::size_t>(request.compare.folds) > data.size()) {
    throw Error("--folds " + std::to_string(request.compare.folds) + " is more than the " +
                std::to_string(data.size()) + " samples of '" + request.data_path +
                "': each fold needs at least one sample");
  }
  if (progress) {
    progress("loaded " + std::to_string(data.size()) + " samples, " +
             std::to_string(data.channels) + (data.channels == 1 ? " channel" : " channels") +
             (data.has_sigma ? ", with sigma" : ", no sigma") + " (" +
             fmt(outcome.load_seconds, "%.2f") + " s)");
    for (const std::string& w : csv.warnings) progress("warning: " + w);
    if (csv.format != "csv" || csv.kept != csv.records) progress(csv.domain);
  }

  CompareOptions compare = request.compare;
  std::vector<std::string> notes = csv.warnings;
  if (csv.format != "csv" || csv.kept != csv.records) notes.insert(notes.begin(), csv.domain);
  if (data.isotropic && compare.members.empty()) {
    compare.members = {FamilyMember::kLambert, FamilyMember::kTakagiIso};
    notes.push_back(
        "anisotropic candidates (takagi, ohira) not offered: the file's parametrisation is "
        "isotropic, so only lambert and takagi-iso are compared");
    if (progress) progress("warning: " + notes.back());
  }
  std::vector<std::string> labels;
  const std::vector<FamilyMember> members =
      compare.members.empty() ? std::vector<FamilyMember>(kFamily.begin(), kFamily.end())
                              : compare.members;
  for (FamilyMember m : members) {
    labels.push_back(std::string(member_name(m)));
    const bool anisotropic = m == FamilyMember::kTakagi || m == FamilyMember::kOhira;
    if (anisotropic && compare.with_psi_free)
      labels.push_back(std::string(member_name(m)) + " (psi free)");
  }
  if (progress) {
    if (!data.has_sigma)
      progress("estimating the noise model from takagi and ohira with psi free...");
    std::string list;
    for (std::size_t i = 0; i < labels.size(); ++i) list += (i ? ", " : "") + labels[i];
    progress("fitting " + std::to_string(labels.size()) + " candidates (" + list + ")" +
             (compare.folds >= 2 ? ", each refitted on " + std::to_string(compare.folds) +
                                       " folds for its held-out error"
                                 : std::string()) +
             "...");
  }
  t0 = Clock::now();
  const Selection sel = compare_models(data, compare);
  outcome.compare_seconds = seconds_since(t0);
  if (progress) {
    for (const Candidate& c : sel.candidates) {
      progress("  " + c.label + ": RMSE " + fmt(c.fit.rmse, "%.4g") + ", BIC " +
               fmt(c.fit.bic, "%.1f") + " (delta " + fmt(c.delta_bic, "%.1f") + ")" +
               (std::isfinite(c.heldout_rmse) ? ", held-out RMSE " + fmt(c.heldout_rmse, "%.4g")
                                              : std::string()) +
               ", " + fmt(c.fit.seconds, "%.2f") + " s" +
               (c.fit.converged ? "" : ", NOT converged"));
    }
    progress("compared in " + fmt(outcome.compare_seconds, "%.1f") + " s");
  }

  ReportInput input;
  input.data = &data;
  input.selection = &sel;
  input.data_path = request.data_path;
  input.compare = compare;
  input.csv_warnings = notes;
  t0 = Clock::now();
  outcome.report = write_report(input, request.out_dir, request.report, progress);
  outcome.report_seconds = seconds_since(t0);
  outcome.summary = summary_lines(sel);
  return outcome;
}

}  // namespace anisofit
