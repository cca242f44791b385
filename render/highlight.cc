#include "render/highlight.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"

namespace anisofit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTopMinRadius = 0.5;  // top-face pixels nearer the axis are not used
constexpr double kWindowPixels = 2.0;  // refinement window, in pixel angles
constexpr double kSeparatePeak = 100.0 * kDegToRad;

using PixelFilter = std::function<bool(int x, int y)>;

// Largest |change of theta| from pixel (x, y) to a 4-neighbour on the same face.
double pixel_angle(const Render& r, int x, int y) {
  const size_t i = r.index(x, y);
  double best = 0.0;
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int nx = x + dx[k], ny = y + dy[k];
    if (nx < 0 || ny < 0 || nx >= r.width() || ny >= r.height()) continue;
    const size_t j = r.index(nx, ny);
    if (r.face[j] != r.face[i]) continue;
    best = std::max(best, std::abs(wrap_radians_pi(r.theta[j] - r.theta[i])));
  }
  return best;
}

// Brightest pixel of `face` among those passing `filter`, refined by a parabola (see header).
// theta in radians while working; converted to degrees at the end.
FaceHighlight measure_face(const Render& r, Face face, const PixelFilter& filter,
                           double* theta_rad) {
  FaceHighlight h;
  double best = 0.0;
  for (int y = 0; y < r.height(); ++y) {
    for (int x = 0; x < r.width(); ++x) {
      const size_t i = r.index(x, y);
      if (r.face[i] != face || !(r.lobe[i] > best) || !filter(x, y)) continue;
      best = r.lobe[i];
      h.x = x, h.y = y;
    }
  }
  if (h.x < 0) return h;
  h.found = true;
  h.lobe = best;
  const double peak_theta = r.theta[r.index(h.x, h.y)];
  const double pixel = pixel_angle(r, h.x, h.y);
  h.pixel_angle_deg = pixel * kRadToDeg;
  h.peak_pixel_theta_deg = wrap_degrees_360((peak_theta)*kRadToDeg);
  h.method = "brightest pixel";
  *theta_rad = peak_theta;

  const double window = kWindowPixels * pixel;
  if (!(window > 0.0)) {
    h.theta_deg = h.peak_pixel_theta_deg;
    return h;
  }
  // Least squares lobe ~ c0 + c1 s + c2 s^2 with s = (theta - peak_theta) / window.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  int count = 0;
  for (int y = 0; y < r.height(); ++y) {
    for (int x = 0; x < r.width(); ++x) {
      const size_t i = r.index(x, y);
      if (r.face[i] != face || !(r.lobe[i] > 0.0)) continue;
      const double s = wrap_radians_pi(r.theta[i] - peak_theta) / window;
      if (std::abs(s) > 1.0 || !filter(x, y)) continue;
      const Eigen::Vector3d row(1.0, s, s * s);
      normal += row * row.transpose();
      rhs += row * r.lobe[i];
      ++count;
    }
  }
  if (count >= 3) {
    const Eigen::ColPivHouseholderQR<Eigen::Matrix3d> qr(normal);
    if (qr.rank() == 3) {
      const Eigen::Vector3d c = qr.solve(rhs);
      if (c[2] < 0.0) {
        const double vertex = -c[1] / (2.0 * c[2]);
        if (std::abs(vertex) <= 1.0) {
          *theta_rad = peak_theta + vertex * window;
          h.method = "parabola";
        }
      }
    }
  }
  h.theta_deg = wrap_degrees_360((*theta_rad) * kRadToDeg);
  return h;
}

void set_expected(FaceHighlight* h, bool alpha_defined, double expected_deg) {
  if (!alpha_defined || !h->found) {
    h->expected_deg = alpha_defined ? expected_deg : kNaN;
    h->error_deg = kNaN;
    return;
  }
  h->expected_deg = expected_deg;
  h->error_deg = wrap_degrees_180(h->theta_deg - expected_deg);
}

std::string number(double v, int decimals = 2, int width = 0) {
  if (!std::isfinite(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%*.*f", width, decimals, v);
  return buffer;
}

nlohmann::json number_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json face_json(const FaceHighlight& h) {
  if (!h.found) return {{"found", false}};
  return {{"found", true},
          {"theta_deg", h.theta_deg},
          {"peak_pixel_theta_deg", h.peak_pixel_theta_deg},
          {"method", h.method},
          {"expected_deg", number_json(h.expected_deg)},
          {"error_deg", number_json(h.error_deg)},
          {"pixel_angle_deg", h.pixel_angle_deg},
          {"within_one_pixel", h.within_one_pixel()},
          {"pixel", {h.x, h.y}},
          {"lobe", h.lobe}};
}

std::string face_line(const char* label, const FaceHighlight& h) {
  std::string line = label;
  if (!h.found) return line + "none (no lit pixel with a positive lobe)";
  line += number(h.theta_deg, 2, 6) + " deg  (expected " + number(h.expected_deg) + ", error " +
          number(h.error_deg) + ", pixel angle " + number(h.pixel_angle_deg) + " deg, " + h.method +
          ")";
  return line;
}

}  // namespace

bool FaceHighlight::within_one_pixel() const {
  return found && std::isfinite(error_deg) && std::abs(error_deg) <= pixel_angle_deg;
}

CylinderHighlights measure_cylinder_highlights(const Render& r) {
  if (r.scene.kind == SceneKind::kSphere) {
    throw Error("highlight measurement needs the cylinder or disk scene, not the sphere");
  }
  CylinderHighlights out;
  out.half_vector = half_vector(r.light, r.view);
  const double hx = out.half_vector.x(), hz = out.half_vector.z();
  out.alpha_defined = std::hypot(hx, hz) > 1e-9;
  out.alpha_deg = out.alpha_defined ? wrap_degrees_360((std::atan2(hz, hx)) * kRadToDeg) : kNaN;

  // Top face: the outer half in radius (distance from the axis of the ray's hit point).
  std::vector<char> outer(r.face.size(), 0);
  for (int y = 0; y < r.height(); ++y) {
    for (int x = 0; x < r.width(); ++x) {
      const size_t i = r.index(x, y);
      if (r.face[i] != Face::kTop) continue;
      SurfaceHit hit;
      if (intersect(r.scene, r.camera.ray_origin(x + 0.5, y + 0.5), r.camera.ray_direction(),
                    &hit)) {
        outer[i] = std::hypot(hit.point.x(), hit.point.z()) >= kTopMinRadius;
      }
    }
  }
  const PixelFilter on_outer_top = [&](int x, int y) { return outer[r.index(x, y)] != 0; };
  double first_theta = 0.0;
  FaceHighlight first = measure_face(r, Face::kTop, on_outer_top, &first_theta);
  FaceHighlight second;
  if (first.found) {
    const double peak = r.theta[r.index(first.x, first.y)];
    const PixelFilter far_half = [&](int x, int y) {
      const size_t i = r.index(x, y);
      return outer[i] != 0 && std::abs(wrap_radians_pi(r.theta[i] - peak)) > 0.5 * kPi;
    };
    double second_theta = 0.0;
    second = measure_face(r, Face::kTop, far_half, &second_theta);
    if (second.found && std::abs(wrap_radians_pi(second_theta - first_theta)) <= kSeparatePeak) {
      second = FaceHighlight();  // the tail of the first peak, not a peak of its own
    }
  }
  // The one nearer alpha is `top`.
  bool first_is_top = true;
  if (out.alpha_defined && first.found &&
      std::abs(wrap_degrees_180(first.theta_deg - out.alpha_deg)) > 90.0) {
    first_is_top = false;
  }
  out.top = first_is_top ? first : second;
  out.top_opposite = first_is_top ? second : first;
  set_expected(&out.top, out.alpha_defined, out.alpha_deg);
  set_expected(&out.top_opposite, out.alpha_defined,
               out.alpha_defined ? std::fmod(out.alpha_deg + 180.0, 360.0) : kNaN);

  if (r.scene.kind == SceneKind::kCylinder) {
    double side_theta = 0.0;
    out.side = measure_face(
        r, Face::kSide, [](int, int) { return true; }, &side_theta);
    set_expected(&out.side, out.alpha_defined, out.alpha_deg);
  }

  // Compare the side with the nearer of the top highlights.
  if (out.side.found && (out.top.found || out.top_opposite.found)) {
    const FaceHighlight* nearest = nullptr;
    for (const FaceHighlight* t : {&out.top, &out.top_opposite}) {
      if (!t->found) continue;
      if (nearest == nullptr ||
          std::abs(wrap_degrees_180(out.side.theta_deg - t->theta_deg)) <
              std::abs(wrap_degrees_180(out.side.theta_deg - nearest->theta_deg))) {
        nearest = t;
      }
    }
    out.comparable = true;
    out.side_minus_top_deg = wrap_degrees_180(out.side.theta_deg - nearest->theta_deg);
    out.aligned =
        std::abs(out.side_minus_top_deg) <= out.side.pixel_angle_deg + nearest->pixel_angle_deg;
  }
  return out;
}

std::vector<RimMark> alpha_marks(const Render& r, const CylinderHighlights& h) {
  std::vector<RimMark> marks;
  if (!h.alpha_defined) return marks;
  const double a = h.alpha_deg * kDegToRad;
  const double near_y = r.scene.kind == SceneKind::kCylinder ? -r.scene.height : 0.0;
  const Eigen::Vector2d near = r.camera.project(Vec3<double>(std::cos(a), near_y, std::sin(a)));
  const Eigen::Vector2d far = r.camera.project(Vec3<double>(-std::cos(a), 0.0, -std::sin(a)));
  marks.push_back({near.x(), near.y(), true});
  marks.push_back({far.x(), far.y(), false});
  return marks;
}

void draw_marks(cv::Mat& bgr8, int x_offset, const std::vector<RimMark>& marks) {
  const cv::Scalar orange(0, 140, 255);
  for (const RimMark& m : marks) {
    const double x = m.x + x_offset;
    const double sign = m.below ? 1.0 : -1.0;
    const double tip = m.y + sign * 4.0, base = m.y + sign * 14.0;
    const cv::Point points[3] = {
        cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(tip))),
        cv::Point(static_cast<int>(std::lround(x - 5.0)), static_cast<int>(std::lround(base))),
        cv::Point(static_cast<int>(std::lround(x + 5.0)), static_cast<int>(std::lround(base)))};
    cv::fillConvexPoly(bgr8, points, 3, orange, cv::LINE_AA);
  }
}

std::string format_highlights(const CylinderHighlights& h) {
  std::ostringstream os;
  os << "half vector H = (" << number(h.half_vector.x(), 4) << ", " << number(h.half_vector.y(), 4)
     << ", " << number(h.half_vector.z(), 4) << "), alpha = atan2(hz, hx) = "
     << (h.alpha_defined ? number(h.alpha_deg) + " deg" : std::string("undefined (H vertical)"))
     << "\n";
  os << face_line("  top           ", h.top) << "\n";
  os << face_line("  top, opposite ", h.top_opposite) << "\n";
  os << face_line("  side          ", h.side);
  if (h.comparable) {
    os << "\n  side - nearest top highlight: " << number(h.side_minus_top_deg)
       << " deg: " << (h.aligned ? "aligned" : "not aligned") << " (resolution "
       << "= the two pixel angles)";
  }
  return os.str();
}

nlohmann::json highlights_to_json(const CylinderHighlights& h) {
  nlohmann::json j = {
      {"half_vector", {h.half_vector.x(), h.half_vector.y(), h.half_vector.z()}},
      {"alpha_deg", number_json(h.alpha_deg)},
      {"top", face_json(h.top)},
      {"top_opposite", face_json(h.top_opposite)},
      {"side", face_json(h.side)},
  };
  if (h.comparable) {
    j["side_minus_top_deg"] = h.side_minus_top_deg;
    j["aligned"] = h.aligned;
  } else {
    j["side_minus_top_deg"] = nullptr;
    j["aligned"] = nullptr;
  }
  return j;
}

}  // namespace anisofit
