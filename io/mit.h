// MIT anisotropic BRDF data (Ngan, Durand and Matusik, "Experimental analysis of BRDF
// models", 2005), the .dat layout:
//
//   16 little-endian int32 header fields: [0..3] bins of theta_in, theta_out, phi_diff,
//   phi_in; [6] parametrisation (1 = standard, the only one defined); [7] binning (0 =
//   uniform, the only one defined); [9] half data (1: phi_diff covers [0, 180) deg, 0:
//   [0, 360)); [10] channels (3); the others reserved. Then the channels, planar, each of
//   n = n0 n1 n2 n3 float32; cell (i, j, k, l) of theta_in, theta_out, phi_diff, phi_in at
//   l + n3 (k + n2 (j + n1 i)). theta_in, theta_out cover [0, 90) deg, phi_in [0, 360).
//   A negative value marks a cell that was not measured.
//
// A cell is read as one sample at its centre, phi_out = phi_in + phi_diff; a cell with a
// negative value in any channel is not kept (counted as not measured).
#pragma once

#include <string>

#include "io/formats.h"

namespace anisofit {

inline constexpr int kMitHeaderFields = 16;

// Reads a .dat file through the domain. Throws Error naming the file and the header field
// for a short header, bins that are not positive, an unknown parametrisation or binning, a
// half-data flag other than 0 or 1, a channel count other than 1 or 3, a size that does not
// match the header, or a value that is not finite (its cell).
Dataset read_mit(const std::string& path, const DomainOptions& domain, ReadReport* report);

}  // namespace anisofit
