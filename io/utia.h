// UTIA anisotropic BRDF database tables (Filip and Vavra, "Template-based sampling of
// anisotropic BRDFs", 2014), the .bin layout:
//
//   no header; 248,832 little-endian IEEE float64 values = 3 planar channels (R, G, B) of
//   288 x 288; the value of channel c for light (theta_i, phi_i) and view (theta_v, phi_v) is
//   at index c*288^2 + 288*(48*iti + ipi) + 48*itv + ipv, theta = 15 deg * it (0..75),
//   phi = 7.5 deg * ip (0..352.5). theta = 0 holds 48 azimuths of the same direction, which
//   the instrument measured separately (the sample turned), and all are kept.
//
// Values are BRDFs (1/sr). Negative cells occur (noise around zero) and are kept, counted in
// ReadReport::negative_values. ValueEncoding::kSrgb decodes the sRGB transfer curve from
// every value (odd-symmetric for negative values) for users who hold that the table is
// encoded; docs/formats.md says why linear is the default.
#pragma once

#include <array>
#include <functional>
#include <string>

#include "io/formats.h"

namespace anisofit {

inline constexpr int kUtiaThetaSteps = 6, kUtiaPhiSteps = 48;
inline constexpr double kUtiaThetaStepDeg = 15.0, kUtiaPhiStepDeg = 7.5;
inline constexpr int kUtiaSide = kUtiaThetaSteps * kUtiaPhiSteps;         // 288
inline constexpr std::size_t kUtiaValues = 3ull * kUtiaSide * kUtiaSide;  // 248,832

// Index of channel c's value in the table (the layout above).
inline std::size_t utia_index(int c, int iti, int ipi, int itv, int ipv) {
  return static_cast<std::size_t>(c) * kUtiaSide * kUtiaSide +
         static_cast<std::size_t>(kUtiaSide) * (kUtiaPhiSteps * iti + ipi) + kUtiaPhiSteps * itv +
         ipv;
}

// The sRGB transfer curve and its inverse, odd-symmetric (f(-x) = -f(x)).
double srgb_decode(double encoded);
double srgb_encode(double linear);

// Reads a .bin table: every cell a sample (RGB), through the domain. Throws Error naming the
// file for a size other than 248,832 * 8 bytes, a value that is not finite (its channel and
// angles), or a domain that leaves nothing.
Dataset read_utia_bin(const std::string& path, ValueEncoding encoding, const DomainOptions& domain,
                      ReadReport* report);

// BRDF (1/sr, R, G, B) at light (theta_i, phi_i) and view (theta_o, phi_o), degrees.
using BrdfTable = std::function<std::array<double, 3>(double theta_i, double phi_i, double theta_o,
                                                      double phi_o)>;

// Writes the table of `brdf` on the UTIA grid as a .bin file, atomically, values linear.
// Throws Error (nothing written) if a value is not finite.
void write_utia_bin(const std::string& path, const BrdfTable& brdf);

}  // namespace anisofit
