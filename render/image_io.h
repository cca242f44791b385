// Images of renders: the linear float image, OpenEXR files, tone-mapped PNG files.
//
// RgbImage holds linear radiance (the model's intensity I for a light of unit intensity),
// three floats per pixel in the order R, G, B, rows from top to bottom. EXR files keep it
// exactly (32-bit FLOAT channels R, G, B, no tone mapping). PNG files are 8-bit sRGB made by
// the tone map below. Every writer goes through AtomicPath (io/atomic_file.h): a file either
// appears complete or not at all, and a missing directory is an Error naming it.
//
// Tone map (PNG only), per channel: x = exposure * linear, then either
//   clamp     y = clamp(x, 0, 1)              (values above 1 / exposure clip to white), or
//   reinhard  y = x / (1 + x)                 (x >= 0; compresses highlights, never clips),
// then the sRGB transfer function (12.92 y below 0.0031308, else 1.055 y^(1/2.4) - 0.055),
// rounded to 8 bits.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.h"

namespace anisofit {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // 3 * width * height floats: R, G, B of (x, y) at 3 (y w + x)

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), pixels(3 * static_cast<size_t>(w) * h, 0.0f) {}
  float* at(int x, int y) { return &pixels[3 * (static_cast<size_t>(y) * width + x)]; }
  const float* at(int x, int y) const { return &pixels[3 * (static_cast<size_t>(y) * width + x)]; }
};

// Images side by side, left to right, top-aligned; shorter ones are padded with `fill`.
RgbImage hstack(const std::vector<RgbImage>& images, float fill = 0.0f);

// Writes `image` as an OpenEXR file (FLOAT R, G, B, ZIP compression), atomically.
void write_exr(const std::string& path, const RgbImage& image);
// Writes the EXR into out.temp_path() without committing: lets a caller commit several
// outputs together once all of them are written.
void write_exr_uncommitted(AtomicPath& out, const RgbImage& image);

// Reads an EXR file into linear RGB floats. Channels R, G, B are read (a file with only Y is
// read as grey). Throws Error naming the file if it is missing or not a readable EXR.
RgbImage read_exr(const std::string& path);

enum class ToneCurve { kClamp, kReinhard };
ToneCurve tone_curve_from_name(const std::string& name);  // "clamp" or "reinhard"; throws Error

struct ToneMap {
  double exposure = 1.0;  // linear multiplier applied before the curve
  ToneCurve curve = ToneCurve::kClamp;
};

// 8-bit sRGB image (OpenCV CV_8UC3, BGR order as OpenCV expects) made by the tone map.
cv::Mat tone_map(const RgbImage& image, const ToneMap& tone = {});

// Adds a caption strip under an image made of cells of width `cell_width` laid side by side:
// captions[i] is centred under cell i in white on dark grey (cv::putText, Hershey simplex).
cv::Mat add_captions(const cv::Mat& bgr8, int cell_width, const std::vector<std::string>& captions);

// An 8-bit image as the bytes of a PNG file: grey (CV_8UC1), BGR (CV_8UC3) or BGRA (CV_8UC4),
// written by libpng (its simplified API) rather than OpenCV's imgcodecs, whose hundred and
// more shared libraries (GDAL, DICOM, video codecs) every command would otherwise load at
// start. Throws Error for another type or when libpng fails.
std::vector<unsigned char> encode_png(const cv::Mat& image);

// Writes an 8-bit BGR image as PNG, atomically (encoded in memory, then written).
void write_png(const std::string& path, const cv::Mat& bgr8);
void write_png_uncommitted(AtomicPath& out, const cv::Mat& bgr8);
// Tone-maps then writes.
void write_png(const std::string& path, const RgbImage& image, const ToneMap& tone = {});

}  // namespace anisofit
