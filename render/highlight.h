// Where the highlights of a brushed cylinder (or disk) are, compared with docs/models.md claim 1.
//
// With H the world half vector of L and V, alpha = atan2(hz, hx). Claim 1: under model T the
// lobe, as a function of the surface angle theta, peaks on the top face at theta = alpha and
// alpha + 180 deg and on the side at theta = alpha, for any a and b. Under model O the peaks
// generally do not line up.
//
// On each face the lobe depends on theta alone (H, and for model O the mirror direction on
// the top face, are the same at every point of a line of constant theta), so a highlight is a
// radial streak on the top face and a vertical stripe on the side. Measurement, per face:
//   1. the brightest pixel (largest lobe value of the ray through a pixel centre); on the top
//      face only pixels at distance >= 0.5 from the axis are used, where a pixel subtends the
//      smallest angles;
//   2. refinement: a least-squares parabola of lobe against theta through every pixel of that
//      face within two pixel angles of the brightest one; its vertex is the centre if the
//      parabola opens downwards and its vertex lies in that window, otherwise the brightest
//      pixel's angle is kept.
// The second top highlight is the brightest pixel of the top face more than 90 deg from the
// first; it counts as found only if it is a separate peak (more than 100 deg from the first).
// Of the two, the one nearer alpha is reported as `top`, the other as `top_opposite`.
// The pixel angle at a highlight is the largest change of theta between its pixel centre and
// the centre of a 4-neighbour on the same face: the resolution of the measurement there.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "render/render.h"

namespace anisofit {

struct FaceHighlight {
  bool found = false;
  double theta_deg = 0.0;             // measured centre, degrees in [0, 360)
  double peak_pixel_theta_deg = 0.0;  // angle of the brightest pixel, degrees in [0, 360)
  std::string method;                 // "parabola" or "brightest pixel"
  double expected_deg = 0.0;          // what claim 1 says for model T: alpha or alpha + 180
  double error_deg = 0.0;             // theta - expected, wrapped to (-180, 180]
  double pixel_angle_deg = 0.0;       // angle one pixel subtends at the brightest pixel
  int x = -1, y = -1;                 // brightest pixel
  double lobe = 0.0;                  // lobe value there

  // |error| <= pixel angle (false if not found or alpha is undefined).
  bool within_one_pixel() const;
};

struct CylinderHighlights {
  Vec3<double> half_vector;    // world
  bool alpha_defined = false;  // false when hx = hz = 0 (H vertical): no preferred angle
  double alpha_deg = 0.0;      // atan2(hz, hx) in [0, 360)
  FaceHighlight top;           // top-face highlight nearer alpha
  FaceHighlight top_opposite;  // top-face highlight nearer alpha + 180
  FaceHighlight side;          // side highlight (not measured for the disk)
  // side - top in degrees, wrapped to (-180, 180], and whether that is within the sum of the
  // two pixel angles (the highlights line up to the resolution of the image). Both need the
  // top and side highlights found.
  bool comparable = false;
  double side_minus_top_deg = 0.0;
  bool aligned = false;
};

// Measures the highlights of a cylinder or disk render. Throws Error for the sphere scene.
CylinderHighlights measure_cylinder_highlights(const Render& render);

// Where claim 1 puts the T highlights, for the reader: image positions (pixels of the
// render) of the rim points at theta = alpha (on the bottom rim of the cylinder, below the
// side highlight; on the rim of the disk) and theta = alpha + 180 (on the top rim). `below`
// says the marker goes under the point (else above it). Empty when alpha is undefined.
struct RimMark {
  double x, y;
  bool below;
};
std::vector<RimMark> alpha_marks(const Render& render, const CylinderHighlights& h);
// Draws each mark as a small orange triangle pointing at its point, `x_offset` pixels right.
void draw_marks(cv::Mat& bgr8, int x_offset, const std::vector<RimMark>& marks);

// Human-readable lines (no trailing newline) and JSON (angles in degrees, missing = null).
std::string format_highlights(const CylinderHighlights& h);
nlohmann::json highlights_to_json(const CylinderHighlights& h);

}  // namespace anisofit
