#include "io/merl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/memory.h"
#include "io/atomic_file.h"

namespace anisofit {

void merl_cell_directions(const MerlGrid& g, int ih, int id, int ip, Vec3<double>* light,
                          Vec3<double>* view) {
  const double u = (ih + 0.5) / g.theta_h;
  directions_from_half_diff(u * u * 0.5 * kPi, 0.0, (id + 0.5) * 0.5 * kPi / g.theta_d,
                            (ip + 0.5) * kPi / g.phi_d, light, view);
}

Dataset read_merl(const std::string& path, const DomainOptions& domain, ReadReport* report) {
  const std::uint64_t bytes = file_size(path);
  if (bytes < 12) {
    throw Error("'" + path + "': a MERL binary starts with three int32 dimensions (12 bytes); " +
                "the file has " + std::to_string(bytes) + " bytes");
  }
  std::int32_t dims[3];
  read_bytes(path, 0, dims, sizeof dims);
  for (int k = 0; k < 3; ++k) {
    if (dims[k] <= 0 || dims[k] > 100000) {
      throw Error("'" + path + "': dimension " + std::to_string(k + 1) + " at byte " +
                  std::to_string(4 * k) + " is " + std::to_string(dims[k]) +
                  " (a MERL binary holds 90 x 90 x 180): not a MERL file?");
    }
  }
  const MerlGrid grid{dims[0], dims[1], dims[2]};
  const std::uint64_t expected = 12 + 3ull * grid.cells() * sizeof(double);
  if (bytes != expected) {
    throw Error("'" + path + "': dimensions " + std::to_string(dims[0]) + " x " +
                std::to_string(dims[1]) + " x " + std::to_string(dims[2]) + " need " +
                std::to_string(expected) + " bytes, the file has " + std::to_string(bytes) +
                (bytes < expected ? " (truncated)" : ""));
  }
  // One read of the whole table; every cell goes from it straight into the Dataset.
  std::vector<double> table;
  resize_huge(table, 3 * grid.cells(), "the table of '" + path + "'");
  read_bytes(path, 12, table.data(), table.size() * sizeof(double));
  report->records = grid.cells();
  if (grid.theta_h != kMerlThetaH || grid.theta_d != kMerlThetaD || grid.phi_d != kMerlPhiD) {
    report->warnings.push_back("'" + path + "': dimensions " + std::to_string(dims[0]) + " x " +
                               std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                               ", not the database's 90 x 90 x 180");
  }

  Dataset data;
  data.channels = 3;
  data.source = path;
  data.isotropic = true;
  data.reserve(grid.cells() / 2 / std::max<std::size_t>(domain.subsample, 1));
  SampleSink sink(&data, domain, report);
  const std::size_t plane = grid.cells();
  for (int ih = 0; ih < grid.theta_h; ++ih) {
    for (int id = 0; id < grid.theta_d; ++id) {
      for (int ip = 0; ip < grid.phi_d; ++ip) {
        const std::size_t k = ip + static_cast<std::size_t>(grid.phi_d) *
                                       (id + static_cast<std::size_t>(grid.theta_d) * ih);
        double v[3];
        bool measured = true;
        for (int c = 0; c < 3; ++c) {
          const double raw = table[c * plane + k];
          if (!std::isfinite(raw)) {
            throw Error("'" + path + "': the value of channel " + "RGB"[c] + " of cell (" +
                        std::to_string(ih) + ", " + std::to_string(id) + ", " + std::to_string(ip) +
                        ") at byte " + std::to_string(12 + (c * plane + k) * sizeof(double)) +
                        " is not finite");
          }
          if (raw < 0.0) measured = false;
          v[c] = raw * kMerlScale[c];
        }
        if (!measured) {
          ++report->unmeasured;
          continue;
        }
        Vec3<double> l, w;
        merl_cell_directions(grid, ih, id, ip, &l, &w);
        sink.add_directions(l, w, v);
      }
    }
  }
  sink.finish(path);
  return data;
}

void write_merl(const std::string& path, const BrdfTable& brdf, const MerlGrid& grid) {
  const std::size_t plane = grid.cells();
  std::vector<double> table(3 * plane);
  for (int ih = 0; ih < grid.theta_h; ++ih) {
    for (int id = 0; id < grid.theta_d; ++id) {
      for (int ip = 0; ip < grid.phi_d; ++ip) {
        const std::size_t k = ip + static_cast<std::size_t>(grid.phi_d) *
                                       (id + static_cast<std::size_t>(grid.theta_d) * ih);
        Vec3<double> l, v;
        merl_cell_directions(grid, ih, id, ip, &l, &v);
        if (l.z() <= 0.0 || v.z() <= 0.0) {
          for (int c = 0; c < 3; ++c) table[c * plane + k] = -1.0;
          continue;
        }
        double ti, pi, to, po;
        degrees_from_direction(l, &ti, &pi);
        degrees_from_direction(v, &to, &po);
        const std::array<double, 3> f = brdf(ti, pi, to, po);
        for (int c = 0; c < 3; ++c) {
          if (!std::isfinite(f[c])) {
            throw Error("'" + path + "': the BRDF is not finite at cell (" + std::to_string(ih) +
                        ", " + std::to_string(id) + ", " + std::to_string(ip) +
                        "); nothing written");
          }
          table[c * plane + k] = f[c] / kMerlScale[c];
        }
      }
    }
  }
  const std::int32_t dims[3] = {grid.theta_h, grid.theta_d, grid.phi_d};
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(dims), sizeof dims);
    out.write(reinterpret_cast<const char*>(table.data()),
              static_cast<std::streamsize>(table.size() * sizeof(double)));
  });
}

}  // namespace anisofit
