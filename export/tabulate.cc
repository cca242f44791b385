#include "export/tabulate.h"

#include <cctype>
#include <filesystem>

#include "brdf/frame.h"
#include "brdf/units.h"

namespace anisofit {

BrdfTable model_brdf_table(const ModelParams& params) {
  return [params](double ti, double pi, double to, double po) {
    const Vec3<double> l = direction_from_degrees(ti, pi);
    const Vec3<double> v = direction_from_degrees(to, po);
    std::array<double, 3> out{0.0, 0.0, 0.0};
    if (l.z() <= 0.0 || v.z() <= 0.0) return out;
    const auto in = intensity(params, l, v);
    for (int c = 0; c < 3; ++c) {
      out[c] = brdf_from_intensity(in[params.channels == 3 ? c : 0], l.z());
    }
    return out;
  };
}

bool is_exr_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext.size() == 4 && std::tolower(static_cast<unsigned char>(ext[1])) == 'e' &&
         std::tolower(static_cast<unsigned char>(ext[2])) == 'x' &&
         std::tolower(static_cast<unsigned char>(ext[3])) == 'r';
}

void tabulate_utia(const std::string& path, const ModelParams& params) {
  if (is_exr_path(path)) {
    write_utia_exr(path, model_brdf_table(params));
  } else {
    write_utia_bin(path, model_brdf_table(params));
  }
}

void tabulate_merl(const std::string& path, const ModelParams& params, const MerlGrid& grid) {
  write_merl(path, model_brdf_table(params), grid);
}

}  // namespace anisofit
