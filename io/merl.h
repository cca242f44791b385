// MERL isotropic BRDF binaries (Matusik, Pfister, Brand and McMillan, "A data-driven
// reflectance model", 2003):
//
//   three little-endian int32: n_theta_h, n_theta_d, n_phi_d (90, 90, 180 in the database);
//   then 3 planar channels (R, G, B) of n_theta_h * n_theta_d * n_phi_d float64, cell
//   (ih, id, ip) at ip + n_phi_d * (id + n_theta_d * ih).
//   theta_h is indexed by its square root: ih = floor(sqrt(theta_h / 90 deg) * n_theta_h),
//   theta_d linearly over [0, 90) deg, phi_d over [0, 180) deg (reciprocity folds the rest).
//   Stored value * scale = BRDF (1/sr), scale = 1/1500, 1.15/1500, 1.66/1500 for R, G, B.
//   A negative stored value marks a cell that was not measured.
//
// A cell is read as one sample at its centre: theta_h = ((ih + 0.5) / n_theta_h)^2 * 90 deg,
// theta_d = (id + 0.5) * 90 / n_theta_d deg, phi_d = (ip + 0.5) * 180 / n_phi_d deg, with
// phi_h = 0; light and view follow from Rusinkiewicz's half/difference frame. Cells with a
// direction at or below the surface, and cells not measured, are not kept (counted). The
// Dataset is marked isotropic: only the azimuth difference is known.
#pragma once

#include <array>
#include <string>

#include "io/formats.h"
#include "io/utia.h"  // BrdfTable

namespace anisofit {

inline constexpr std::array<double, 3> kMerlScale = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};
inline constexpr int kMerlThetaH = 90, kMerlThetaD = 90, kMerlPhiD = 180;

struct MerlGrid {
  int theta_h = kMerlThetaH, theta_d = kMerlThetaD, phi_d = kMerlPhiD;
  std::size_t cells() const { return static_cast<std::size_t>(theta_h) * theta_d * phi_d; }
};

// Light and view of cell (ih, id, ip) at its centre (the convention above).
void merl_cell_directions(const MerlGrid& grid, int ih, int id, int ip, Vec3<double>* light,
                          Vec3<double>* view);

// Reads a MERL binary through the domain. Throws Error naming the file for a header shorter
// than 12 bytes, dimensions that are not positive, a size that does not match them, or a
// stored value that is not finite (its cell).
Dataset read_merl(const std::string& path, const DomainOptions& domain, ReadReport* report);

// Writes the table of `brdf` (evaluated at every cell centre; cells whose directions are not
// both above the surface hold -1, "not measured") as a MERL binary, atomically. Throws Error
// (nothing written) if a value is not finite.
void write_merl(const std::string& path, const BrdfTable& brdf, const MerlGrid& grid = {});

}  // namespace anisofit
