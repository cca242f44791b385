#include "export/tabulate.h"

#include <cctype>
#include <filesystem>
#include <limits>

#include "brdf/frame.h"
#include "brdf/units.h"
#include "core/format.h"

namespace anisofit {

BrdfTable model_brdf_table(const ModelParams& params, const std::array<double, 3>& limits,
                           const std::string& output) {
  return [params, limits, output](double ti, double pi, double to, double po) {
    const Vec3<double> l = direction_from_degrees(ti, pi);
    const Vec3<double> v = direction_from_degrees(to, po);
    std::array<double, 3> out{0.0, 0.0, 0.0};
    if (l.z() <= 0.0 || v.z() <= 0.0) return out;
    const auto in = intensity(params, l, v);
    for (int c = 0; c < 3; ++c) {
      out[c] = brdf_from_intensity(in[params.channels == 3 ? c : 0], l.z());
      // Nothing the output cannot hold is written: eval's check, with the output's limit.
      if (!(std::fabs(out[c]) <= limits[c])) {
        const std::string channel =
            params.channels == 3 ? " (channel " + std::to_string(c) + ")" : "";
        require_representable(
            params, out[c], "the model's BRDF" + channel,
            " at theta_i = " + format_sig(ti, 10) + ", phi_i = " + format_sig(pi, 10) +
                ", theta_o = " + format_sig(to, 10) + ", phi_o = " + format_sig(po, 10) + " deg",
            limits[c], output);
      }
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
    const double f = std::numeric_limits<float>::max();
    write_utia_exr(path, model_brdf_table(params, {f, f, f}, "the OpenEXR image's 32-bit float"));
  } else {
    write_utia_bin(path, model_brdf_table(params));
  }
}

void tabulate_merl(const std::string& path, const ModelParams& params, const MerlGrid& grid) {
  // MERL stores the BRDF divided by its scale (1/1500 for red): the largest BRDF it holds is
  // the largest double times the scale.
  const double d = std::numeric_limits<double>::max();
  write_merl(path,
             model_brdf_table(params, {d * kMerlScale[0], d * kMerlScale[1], d * kMerlScale[2]},
                              "the MERL binary, which stores it divided by its scale (1/1500 "
                              "for red) in a double,"),
             grid);
}

}  // namespace anisofit
