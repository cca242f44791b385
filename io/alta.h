// ALTA text data (Belcour et al., the ALTA library's "vertical segment" files):
//
//   #DIM n m                 n input coordinates, m output values (1 or 3) per row
//   #PARAM_IN NAME           the input parametrisation, angles in radians (in degrees with
//                            AngleUnit::kDegrees, --angles degrees):
//     SPHERICAL_TL_PL_TV_PV      theta_l, phi_l, theta_v, phi_v                   (n = 4)
//     ISOTROPIC_TL_TV_PROJ_DPHI  theta_l, theta_v cos(dphi), theta_v sin(dphi)    (n = 3)
//     RUSIN_TH_TD_PD             theta_h, theta_d, phi_d (phi_h = 0)              (n = 3)
//     RUSIN_TH_PH_TD_PD          theta_h, phi_h, theta_d, phi_d                   (n = 4)
//   #PARAM_OUT NAME          INV_STERADIAN (the BRDF, 1/sr) or INV_STERADIAN_COSINE_FACTOR
//                            (BRDF * cos theta_l); missing: INV_STERADIAN, with a warning
//   #VS k                    optional: k = 2, each row ends with the interval (min, max) of
//                            each output; k = 1, with the half-width of each; sigma is the
//                            half-width of the interval
// Other lines starting with '#' are comments. A data row holds n + m (+ m k) numbers
// separated by spaces or tabs. Rows with a direction below the surface are not kept
// (counted); an isotropic parametrisation marks the Dataset isotropic (phi_l = 0).
// Errors are "FILE:LINE: message": a missing #DIM or #PARAM_IN, an unknown parametrisation,
// a dimension that does not match it, a row with the wrong number of fields, a field that is
// not a number, a negative polar angle, an angle the unit cannot hold (angle_refusal in
// io/formats.h: a polar angle beyond pi, another beyond 2 pi, which is what degrees read as
// radians look like), an interval that is empty, and binary ALTA data.
#pragma once

#include <string>

#include "io/formats.h"

namespace anisofit {

Dataset read_alta(const std::string& path, const DomainOptions& domain, ReadReport* report,
                  AngleUnit angles = AngleUnit::kRadians);

}  // namespace anisofit
