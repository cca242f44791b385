// How visible the difference between two renders of one scene is, as a person would see it.
//
// Relative luminance error: Y = 0.2126 R + 0.7152 G + 0.0722 B of the linear images (ITU-R
// BT.709 / sRGB primaries), |Y_other - Y_reference| / Y_reference at every lit pixel: a
// pixel of the reference that shows the object (not background) and whose luminance is at
// least kLitFraction of the reference's white point (so that pixels lit by nothing but
// ambient light near 0 do not divide by ~0). Mean and 99th percentile over the lit pixels.
//
// Perceptual colour difference: both images tone-mapped with the same exposure (the one
// the report displays: x = exposure * linear, clamped to [0, 1]), converted from linear
// sRGB to CIE XYZ (D65) to CIELAB, and compared with CIEDE2000 (Sharma, Wu and Dalal 2005,
// kL = kC = kH = 1). About 1 is a just-noticeable difference side by side; mean and 99th
// percentile over the same lit pixels.
#pragma once

#include <array>
#include <vector>

#include "render/image_io.h"
#include "render/render.h"

namespace anisofit {

inline constexpr double kLitFraction = 1e-3;

// Linear sRGB in [0, 1] to CIELAB (D65 white).
std::array<double, 3> linear_srgb_to_lab(double r, double g, double b);
// CIEDE2000 colour difference of two CIELAB colours.
double ciede2000(const std::array<double, 3>& lab1, const std::array<double, 3>& lab2);

struct ImageDifference {
  std::size_t lit_pixels = 0;
  double luminance_error_mean = 0.0;  // relative, a fraction
  double luminance_error_p99 = 0.0;
  double delta_e_mean = 0.0;  // CIEDE2000
  double delta_e_p99 = 0.0;
  std::vector<float> delta_e;  // per pixel (width * height), 0 where not lit
};

// `other` against `reference` (same size; throws Error otherwise). `white_point` is the
// reference luminance shown as white (1 / exposure).
ImageDifference compare_renders(const Render& reference, const Render& other, double white_point);

}  // namespace anisofit
