// ASTM E1392 scatter data, the text layout of the Cornell measurements:
//
//   header lines "KEYWORD value...", at least
//     NUM_POINTS n                   the number of data rows
//     VARS theta_i,phi_i,theta_s,phi_s,R,G,B   the columns, in file order (commas or spaces):
//                                    the four angles (radians; s = scattered, the view), in
//                                    any order, then 1 channel (any name) or 3 (R, G, B)
//   other keywords are kept as comments; then n rows of numbers separated by commas, spaces
//   or tabs. Values are BRDFs (1/sr). Rows with theta beyond 90 deg (transmission) are not
//   kept (counted).
// Errors are "FILE:LINE: message": a missing NUM_POINTS or VARS, a VARS list without the four
// angles or with a channel count other than 1 or 3, a row with the wrong number of fields, a
// field that is not a number, a negative polar angle, and a row count other than NUM_POINTS.
#pragma once

#include <string>

#include "io/formats.h"

namespace anisofit {

Dataset read_astm(const std::string& path, const DomainOptions& domain, ReadReport* report);

}  // namespace anisofit
