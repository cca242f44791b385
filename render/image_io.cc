#include "render/image_io.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/exr.h"

namespace anisofit {
namespace {

void check_not_empty(const RgbImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != 3 * static_cast<size_t>(image.width) * image.height) {
    throw Error("cannot write '" + path + "': the image is empty or inconsistent (" +
                std::to_string(image.width) + "x" + std::to_string(image.height) + ")");
  }
}

double srgb_from_linear(double x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

}  // namespace

RgbImage hstack(const std::vector<RgbImage>& images, float fill) {
  int width = 0, height = 0;
  for (const RgbImage& image : images) {
    width += image.width;
    height = std::max(height, image.height);
  }
  RgbImage out(width, height);
  std::fill(out.pixels.begin(), out.pixels.end(), fill);
  int x0 = 0;
  for (const RgbImage& image : images) {
    for (int y = 0; y < image.height; ++y) {
      std::copy(image.at(0, y), image.at(0, y) + 3 * image.width, out.at(x0, y));
    }
    x0 += image.width;
  }
  return out;
}

void write_exr_uncommitted(AtomicPath& out, const RgbImage& image) {
  check_not_empty(image, out.destination());
  write_exr_rgb(out.temp_path(), out.destination(), image.width, image.height, image.pixels.data());
}

void write_exr(const std::string& path, const RgbImage& image) {
  AtomicPath out(path);
  write_exr_uncommitted(out, image);
  out.commit();
}

RgbImage read_exr(const std::string& path) {
  ExrRgb e = read_exr_rgb(path);
  RgbImage image;
  image.width = e.width, image.height = e.height, image.pixels = std::move(e.pixels);
  return image;
}

ToneCurve tone_curve_from_name(const std::string& name) {
  if (name == "clamp") return ToneCurve::kClamp;
  if (name == "reinhard") return ToneCurve::kReinhard;
  throw Error("unknown tone curve '" + name + "' (expected clamp or reinhard)");
}

cv::Mat tone_map(const RgbImage& image, const ToneMap& tone) {
  cv::Mat out(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    auto* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.width; ++x) {
      const float* p = image.at(x, y);
      for (int ch = 0; ch < 3; ++ch) {
        double v = tone.exposure * p[ch];
        if (tone.curve == ToneCurve::kReinhard && v > 0.0) v = v / (1.0 + v);
        v = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : (v > 0 ? 1.0 : 0.0);
        // OpenCV stores BGR.
        row[x][2 - ch] = static_cast<unsigned char>(std::lround(255.0 * srgb_from_linear(v)));
      }
    }
  }
  return out;
}

cv::Mat add_captions(const cv::Mat& bgr8, int cell_width,
                     const std::vector<std::string>& captions) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thickness = 1;
  // Text scaled to the cell: readable at 200 px and up, never wider than the cell.
  double scale = std::clamp(cell_width / 420.0, 0.4, 0.8);
  int baseline = 0;
  for (const std::string& text : captions) {
    while (scale > 0.3 &&
           cv::getTextSize(text, font, scale, thickness, &baseline).width > cell_width - 8) {
      scale *= 0.9;
    }
  }
  const int text_height = cv::getTextSize("Ag", font, scale, thickness, &baseline).height;
  const int strip = text_height + baseline + 12;
  cv::Mat out(bgr8.rows + strip, bgr8.cols, CV_8UC3, cv::Scalar(40, 40, 40));
  bgr8.copyTo(out(cv::Rect(0, 0, bgr8.cols, bgr8.rows)));
  for (size_t i = 0; i < captions.size(); ++i) {
    const cv::Size size = cv::getTextSize(captions[i], font, scale, thickness, &baseline);
    const int x = static_cast<int>(i) * cell_width + (cell_width - size.width) / 2;
    const int y = bgr8.rows + 6 + text_height;
    cv::putText(out, captions[i], cv::Point(std::max(x, 2), y), font, scale,
                cv::Scalar(255, 255, 255), thickness, cv::LINE_AA);
  }
  return out;
}

std::vector<unsigned char> encode_png(const cv::Mat& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  switch (image.type()) {
    case CV_8UC1:
      png.format = PNG_FORMAT_GRAY;
      break;
    case CV_8UC3:
      png.format = PNG_FORMAT_BGR;
      break;
    case CV_8UC4:
      png.format = PNG_FORMAT_BGRA;
      break;
    default:
      throw Error("cannot encode an image as PNG: not an 8-bit grey, BGR or BGRA image");
  }
  if (image.empty()) throw Error("cannot encode an image as PNG: the image is empty");
  png.width = static_cast<png_uint_32>(image.cols);
  png.height = static_cast<png_uint_32>(image.rows);
  // The stride in components; rows of a view into a larger Mat are not contiguous.
  const auto stride = static_cast<png_int_32>(image.step[0] / image.elemSize1());
  // One call into a buffer of the largest size the image can take (libpng's bound): asked
  // for its size first, libpng would compress the image twice.
  std::vector<unsigned char> bytes(PNG_IMAGE_PNG_SIZE_MAX(png));
  png_alloc_size_t size = bytes.size();
  if (png_image_write_to_memory(&png, bytes.data(), &size, 0, image.data, stride, nullptr) != 0) {
    bytes.resize(size);
    return bytes;
  }
  const std::string why = png.message;
  png_image_free(&png);
  throw Error("cannot encode an image as PNG: " + why);
}

void write_png_uncommitted(AtomicPath& out, const cv::Mat& bgr8) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) {
    throw Error("cannot write '" + out.destination() + "': not an 8-bit colour image");
  }
  // The temporary name has no .png extension, so encode in memory rather than imwrite.
  std::vector<unsigned char> bytes;
  try {
    bytes = encode_png(bgr8);
  } catch (const Error& e) {
    throw Error("cannot write '" + out.destination() + "': " + e.what());
  }
  FILE* f = std::fopen(out.temp_path().c_str(), "wb");
  if (f == nullptr)
    throw Error("cannot write '" + out.destination() + "': cannot create a file there");
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const bool closed = std::fclose(f) == 0;
  if (written != bytes.size() || !closed) {
    throw Error("cannot write '" + out.destination() + "': write failed (disk full?)");
  }
}

void write_png(const std::string& path, const cv::Mat& bgr8) {
  AtomicPath out(path);
  write_png_uncommitted(out, bgr8);
  out.commit();
}

void write_png(const std::string& path, const RgbImage& image, const ToneMap& tone) {
  check_not_empty(image, path);
  write_png(path, tone_map(image, tone));
}

}  // namespace anisofit
