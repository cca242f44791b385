#include "app/directions.h"

#include "core/error.h"
#include "core/parse.h"
#include "render/render.h"

namespace anisofit::app {

Vec3<double> parse_direction(const std::string& option, const std::string& text, double* theta,
                             double* phi) {
  const auto comma = text.find(',');
  const std::optional<double> t =
      comma == std::string::npos ? std::nullopt : parse_finite(text.substr(0, comma));
  const std::optional<double> p =
      comma == std::string::npos ? std::nullopt : parse_finite(text.substr(comma + 1));
  if (!t || !p) {
    throw Error(option + ": expected THETA,PHI in degrees (two numbers, e.g. 45,30), got '" + text +
                "'");
  }
  if (*t < 0.0 || *t > 180.0) {
    throw Error(option + ": THETA is measured from the +y axis and must be in [0, 180], got " +
                text.substr(0, comma));
  }
  *theta = *t, *phi = *p;
  return world_direction(*theta, *phi);
}

}  // namespace anisofit::app
