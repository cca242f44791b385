// ASTM E1392 scatter data, the text layout of the Cornell measurements:
//
//   header lines "KEYWORD value...", at least
//     NUM_POINTS n                   the number of data rows
//     VARS theta_i,phi_i,theta_s,phi_s,R,G,B   the columns, in file order (commas or spaces):
//                                    the four angles (radians, or degrees with
//                                    AngleUnit::kDegrees, --angles degrees; s = scattered,
//                                    the view), in any order, then 1 channel (any name) or 3
//                                    (R, G, B)
//   other keywords are kept as comments; then n rows of numbers separated by commas, spaces
//   or tabs. Values are BRDFs (1/sr). Rows with theta beyond 90 deg (transmission) are not
//   kept (counted).
// Errors are "FILE:LINE: message": a missing NUM_POINTS or VARS, a VARS list without the four
// angles or with a channel count other than 1 or 3, a row with the wrong number of fields, a
// field that is not a number, a negative polar angle, an angle the unit cannot hold
// (angle_refusal in io/formats.h: a theta beyond pi, a phi beyond 2 pi, which is what degrees
// read as radians look like), and a row count other than NUM_POINTS.
#pragma once

#include <string>

#include "io/formats.h"

namespace anisofit {

Dataset read_astm(const std::string& path, const DomainOptions& domain, ReadReport* report,
                  AngleUnit angles = AngleUnit::kRadians);

}  // namespace anisofit
