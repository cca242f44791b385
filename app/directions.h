// Directions on the command line, one way for every command that takes --light or --view.
#pragma once

#include <string>

#include "brdf/frame.h"

namespace anisofit::app {

// "THETA,PHI" in degrees (theta from the world +y axis, in [0, 180]; render/render.h) as a
// world direction; throws Error naming `option` for anything else.
Vec3<double> parse_direction(const std::string& option, const std::string& text, double* theta,
                             double* phi);

}  // namespace anisofit::app
