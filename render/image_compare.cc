#include "render/image_compare.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/error.h"

namespace anisofit {
namespace {

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

double lab_f(double t) {
  constexpr double kDelta = 6.0 / 29.0;
  return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t at = std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + at, v.end());
  return v[at];
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

}  // namespace

std::array<double, 3> linear_srgb_to_lab(double r, double g, double b) {
  const double x = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
  const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
  const double z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
  const double fx = lab_f(x / 0.95047), fy = lab_f(y / 1.0), fz = lab_f(z / 1.08883);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

double ciede2000(const std::array<double, 3>& lab1, const std::array<double, 3>& lab2) {
  const double L1 = lab1[0], a1 = lab1[1], b1 = lab1[2];
  const double L2 = lab2[0], a2 = lab2[1], b2 = lab2[2];
  const double C1 = std::hypot(a1, b1), C2 = std::hypot(a2, b2);
  const double Cbar = 0.5 * (C1 + C2);
  const double Cbar7 = std::pow(Cbar, 7.0);
  const double G = 0.5 * (1.0 - std::sqrt(Cbar7 / (Cbar7 + std::pow(25.0, 7.0))));
  const double a1p = (1.0 + G) * a1, a2p = (1.0 + G) * a2;
  const double C1p = std::hypot(a1p, b1), C2p = std::hypot(a2p, b2);
  auto hue = [](double b, double ap) {
    if (b == 0.0 && ap == 0.0) return 0.0;
    const double h = std::atan2(b, ap) / kDegToRad;
    return h < 0.0 ? h + 360.0 : h;
  };
  const double h1p = hue(b1, a1p), h2p = hue(b2, a2p);
  const double dLp = L2 - L1, dCp = C2p - C1p;
  double dhp = 0.0;
  if (C1p * C2p != 0.0) {
    dhp = h2p - h1p;
    if (dhp > 180.0) dhp -= 360.0;
    if (dhp < -180.0) dhp += 360.0;
  }
  const double dHp = 2.0 * std::sqrt(C1p * C2p) * std::sin(0.5 * dhp * kDegToRad);
  const double Lbp = 0.5 * (L1 + L2), Cbp = 0.5 * (C1p + C2p);
  double hbp = h1p + h2p;
  if (C1p * C2p != 0.0) {
    if (std::abs(h1p - h2p) <= 180.0) {
      hbp = 0.5 * (h1p + h2p);
    } else {
      hbp = h1p + h2p < 360.0 ? 0.5 * (h1p + h2p + 360.0) : 0.5 * (h1p + h2p - 360.0);
    }
  }
  const double T = 1.0 - 0.17 * std::cos((hbp - 30.0) * kDegToRad) +
                   0.24 * std::cos(2.0 * hbp * kDegToRad) +
                   0.32 * std::cos((3.0 * hbp + 6.0) * kDegToRad) -
                   0.20 * std::cos((4.0 * hbp - 63.0) * kDegToRad);
  const double dtheta = 30.0 * std::exp(-std::pow((hbp - 275.0) / 25.0, 2.0));
  const double Cbp7 = std::pow(Cbp, 7.0);
  const double RC = 2.0 * std::sqrt(Cbp7 / (Cbp7 + std::pow(25.0, 7.0)));
  const double SL =
      1.0 + 0.015 * (Lbp - 50.0) * (Lbp - 50.0) / std::sqrt(20.0 + (Lbp - 50.0) * (Lbp - 50.0));
  const double SC = 1.0 + 0.045 * Cbp, SH = 1.0 + 0.015 * Cbp * T;
  const double RT = -std::sin(2.0 * dtheta * kDegToRad) * RC;
  const double l = dLp / SL, c = dCp / SC, h = dHp / SH;
  return std::sqrt(l * l + c * c + h * h + RT * c * h);
}

ImageDifference compare_renders(const Render& reference, const Render& other, double white_point) {
  if (reference.width() != other.width() || reference.height() != other.height()) {
    throw Error("compare_renders: images of different sizes");
  }
  ImageDifference d;
  d.delta_e.assign(static_cast<std::size_t>(reference.width()) * reference.height(), 0.0f);
  const double exposure = white_point > 0.0 ? 1.0 / white_point : 1.0;
  std::vector<double> rel, de;
  for (int y = 0; y < reference.height(); ++y) {
    for (int x = 0; x < reference.width(); ++x) {
      const std::size_t i = reference.index(x, y);
      if (reference.face[i] == Face::kBackground) continue;
      const float* p = reference.image.at(x, y);
      const float* q = other.image.at(x, y);
      const double yr = luminance(p);
      if (!(yr >= kLitFraction * white_point) || !(yr > 0.0)) continue;
      rel.push_back(std::abs(luminance(q) - yr) / yr);
      auto lab = [&](const float* v) {
        auto c = [&](float t) { return std::clamp(exposure * t, 0.0, 1.0); };
        return linear_srgb_to_lab(c(v[0]), c(v[1]), c(v[2]));
      };
      const double e = ciede2000(lab(p), lab(q));
      de.push_back(e);
      d.delta_e[i] = static_cast<float>(e);
    }
  }
  d.lit_pixels = rel.size();
  d.luminance_error_mean = mean(rel);
  d.luminance_error_p99 = percentile(rel, 0.99);
  d.delta_e_mean = mean(de);
  d.delta_e_p99 = percentile(de, 0.99);
  return d;
}

}  // namespace anisofit
