// UTIA anisotropic BRDF database tables (Filip and Vavra, "Template-based sampling of
// anisotropic BRDFs", 2014), the .bin layout:
//
//   no header; 248,832 little-endian IEEE float64 values = 3 planar channels (R, G, B) of
//   288 x 288; the value of channel c for light (theta_i, phi_i) and view (theta_v, phi_v) is
//   at index c*288^2 + 288*(48*iti + ipi) + 48*itv + ipv, theta = 15 deg * it (0..75),
//   phi = 7.5 deg * ip (0..352.5). theta = 0 holds 48 azimuths of the same direction, which
//   the instrument measured separately (the sample turned), and all are kept.
//
// The same table as a 288 x 288 RGB OpenEXR image (any pixel type; written FLOAT, ZIP):
// pixel (x, y), y from the top, holds table row 287 - y, column x (row 48*iti + ipi, column
// 48*itv + ipv): the first light direction at the bottom, as the public UTIA EXR loader and
// writer (ALTA's, after J. Filip's code) store it. Whether a file follows that order is
// checked from its values: the 48 rows of theta_i = 0 are one light direction (the sample
// turned) and agree up to noise, where the rows of theta_i = 75 deg do not. The reader reads
// a file whose top rows are the agreeing ones top-down and says so, and warns when neither end
// agrees (check_utia_rows); a .bin whose last rows agree is read as its layout says, with a
// warning.
//
// Values are BRDFs (1/sr). Negative cells occur (noise around zero) and are kept, counted in
// ReadReport::negative_values. ValueEncoding::kSrgb decodes the sRGB transfer curve from
// every value (odd-symmetric for negative values) for users who hold that the table is
// encoded; docs/formats.md says why linear is the default.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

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

// Whether the file starts with OpenEXR's magic number (how read_dataset tells the two apart).
// Throws Error as file_size does for a missing or special file.
bool is_openexr(const std::string& path);

// Reads the table stored as an OpenEXR image (the layout above); errors as read_utia_bin's,
// and a file OpenEXR cannot read, or of another size, or without R, G, B channels.
Dataset read_utia_exr(const std::string& path, ValueEncoding encoding, const DomainOptions& domain,
                      ReadReport* report);

// The row-order check: the relative spread of the first 48 rows (theta_i = 0 in the layout)
// and of the last 48 (theta_i = 75 deg) about their means, column by column. In order when the
// first block's spread is at most 1/kUtiaRowCheckRatio of the last's, reversed when the last's
// is at most that of the first's, else undecided.
inline constexpr double kUtiaRowCheckRatio = 4.0;
struct UtiaRowCheck {
  enum Verdict { kInOrder, kReversed, kUndecided };
  Verdict verdict = kUndecided;
  double first_block_spread = 0.0, last_block_spread = 0.0;
};
UtiaRowCheck check_utia_rows(const std::vector<double>& table);  // table in the .bin layout

// BRDF (1/sr, R, G, B) at light (theta_i, phi_i) and view (theta_o, phi_o), degrees.
using BrdfTable = std::function<std::array<double, 3>(double theta_i, double phi_i, double theta_o,
                                                      double phi_o)>;

// Writes the table of `brdf` on the UTIA grid as a .bin file, atomically, values linear.
// Throws Error (nothing written) if a value is not finite.
void write_utia_bin(const std::string& path, const BrdfTable& brdf);
// The same table as an OpenEXR image (FLOAT R, G, B, the row order above), atomically; a value
// beyond float's range is refused (nothing written).
void write_utia_exr(const std::string& path, const BrdfTable& brdf);

}  // namespace anisofit
