#include "export/tabulate.h"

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

void tabulate_utia(const std::string& path, const ModelParams& params) {
  write_utia_bin(path, model_brdf_table(params));
}

void tabulate_merl(const std::string& path, const ModelParams& params, const MerlGrid& grid) {
  write_merl(path, model_brdf_table(params), grid);
}

}  // namespace anisofit
