#include "io/exr.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <cstddef>
#include <exception>
#include <filesystem>

#include "core/error.h"
#include "core/memory.h"

namespace anisofit {

namespace {
constexpr std::size_t kPixelStride = 3 * sizeof(float);
const char* const kNames[3] = {"R", "G", "B"};
}  // namespace

void write_exr_rgb(const std::string& file, const std::string& name, int width, int height,
                   const float* rgb) {
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    // zlib's fastest level: a report's 1536 x 256 strip writes in three quarters of the time
    // of OpenEXR's default (level 4) for a file 5 % larger.
    header.zipCompressionLevel() = 1;
    for (const char* n : kNames) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    // OpenEXR only reads through the slices; the cast does not lead to a write.
    char* base = reinterpret_cast<char*>(const_cast<float*>(rgb));
    const std::size_t row_stride = kPixelStride * static_cast<std::size_t>(width);
    Imf::FrameBuffer frame;
    for (int c = 0; c < 3; ++c) {
      frame.insert(kNames[c],
                   Imf::Slice(Imf::FLOAT, base + c * sizeof(float), kPixelStride, row_stride));
    }
    // The file is complete (offset table written) when the OutputFile is destroyed.
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(height);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("cannot write '" + name + "': " + e.what());
  }
}

ExrRgb read_exr_rgb(const std::string& path, const ExrReadOptions& options) {
  if (!std::filesystem::is_regular_file(path)) {
    throw Error("cannot read '" + path + "': no such file");
  }
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    const long width = long(window.max.x) - window.min.x + 1;
    const long height = long(window.max.y) - window.min.y + 1;
    if (width <= 0 || height <= 0) throw Error("cannot read '" + path + "': empty data window");
    if ((options.width > 0 && width != options.width) ||
        (options.height > 0 && height != options.height)) {
      throw Error("'" + path + "': the image must be " + std::to_string(options.width) + " x " +
                  std::to_string(options.height) + " pixels, this one is " + std::to_string(width) +
                  " x " + std::to_string(height));
    }
    const Imf::ChannelList& channels = file.header().channels();
    const bool rgb =
        channels.findChannel("R") && channels.findChannel("G") && channels.findChannel("B");
    const bool grey = options.grey_as_rgb && channels.findChannel("Y") != nullptr;
    if (!rgb && !grey) {
      std::string missing;
      for (const char* n : kNames) {
        if (!channels.findChannel(n)) missing += std::string(missing.empty() ? "" : ", ") + n;
      }
      throw Error("cannot read '" + path + "': channel" + (missing.size() > 1 ? "s " : " ") +
                  missing + " missing (R, G and B" + (options.grey_as_rgb ? ", or Y," : "") +
                  " needed)");
    }
    ExrRgb image;
    image.width = static_cast<int>(width), image.height = static_cast<int>(height);
    resize_huge(image.pixels, 3 * static_cast<std::size_t>(width) * height,
                "the pixels of '" + path + "'");
    // Slices are addressed with absolute data-window coordinates.
    const std::size_t row_stride = kPixelStride * static_cast<std::size_t>(width);
    char* base = reinterpret_cast<char*>(image.pixels.data()) -
                 static_cast<std::ptrdiff_t>(window.min.x) * std::ptrdiff_t(kPixelStride) -
                 static_cast<std::ptrdiff_t>(window.min.y) * std::ptrdiff_t(row_stride);
    Imf::FrameBuffer frame;
    for (int c = 0; c < 3; ++c) {
      frame.insert(rgb ? kNames[c] : "Y",
                   Imf::Slice(Imf::FLOAT, base + c * sizeof(float), kPixelStride, row_stride));
      if (!rgb) break;
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    if (!rgb) {
      for (std::size_t i = 0; i < image.pixels.size(); i += 3) {
        image.pixels[i + 1] = image.pixels[i + 2] = image.pixels[i];
      }
    }
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("cannot read '" + path + "' as an OpenEXR image: " + e.what());
  }
}

}  // namespace anisofit
