// Float RGB images in OpenEXR files: the one place anisofit speaks to OpenEXR (renders in
// render/image_io.h, the UTIA table image in io/utia.h).
//
// Pixels are 3 floats (R, G, B) a pixel, rows from top to bottom (OpenEXR's increasing y).
// Files are written FLOAT, ZIP-compressed, complete when the call returns; any pixel type is
// read (OpenEXR converts half and uint to float).
#pragma once

#include <string>
#include <vector>

namespace anisofit {

struct ExrRgb {
  int width = 0, height = 0;
  std::vector<float> pixels;  // 3 * width * height
};

// Writes `file` (a path the caller commits, e.g. AtomicPath::temp_path()); `name` is the path
// errors speak of. Throws Error "cannot write 'NAME': ..." on any OpenEXR failure.
void write_exr_rgb(const std::string& file, const std::string& name, int width, int height,
                   const float* rgb);

struct ExrReadOptions {
  int width = 0, height = 0;  // > 0: the size required, checked before the pixels are read
  bool grey_as_rgb = true;    // a file with only Y is read as grey; false: R, G, B required
};

// Reads `path`. Throws Error naming the file when it is missing, not a readable EXR, of
// another size than required, or without the channels required.
ExrRgb read_exr_rgb(const std::string& path, const ExrReadOptions& options = {});

}  // namespace anisofit
