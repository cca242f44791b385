// Named parameters of the two models: the table that the command line, the fitter and the
// docs all read, the plain-data parameter set, parsing of "name=value" and validation.
//
// Names are exactly those of docs/models.md: a b c ks kd ka psi (takagi), p q r ks kd ka psi
// (ohira). psi is given and reported in degrees; ModelParams stores it in radians.
// Per-channel parameters (ks, kd, ka) take one value or three comma-separated values (RGB).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "brdf/model.h"

namespace anisofit {

enum class Domain { kPositive, kNonNegative, kAnyReal };

struct ParamSpec {
  std::string_view name;
  std::string_view meaning;
  std::string_view unit;
  Domain domain;
  double default_value;  // in the unit shown (degrees for psi)
  bool per_channel;
  FullIndex full_index;  // index in a one-channel full parameter vector (model.h); for
                         // per-channel parameters of C channels use index_ks/kd/ka (model.h)
};

// The seven parameters of a lobe, in the order s1, s2, s3, ks, kd, ka, psi.
const std::vector<ParamSpec>& param_table(Lobe lobe);
const ParamSpec* find_param(Lobe lobe, std::string_view name);  // nullptr if unknown

std::string_view lobe_name(Lobe lobe);       // "takagi" or "ohira"
Lobe lobe_from_name(std::string_view name);  // throws Error naming the accepted names

// One model: lobe, channel count, shape and per-channel coefficients. psi in radians.
struct ModelParams {
  Lobe lobe = Lobe::kTakagi;
  int channels = 1;
  double s1 = 0.1, s2 = 0.3, s3 = 1.0;
  double psi = 0.0;
  std::array<double, kMaxChannels> ks{1.0, 1.0, 1.0};
  std::array<double, kMaxChannels> kd{0.0, 0.0, 0.0};
  std::array<double, kMaxChannels> ka{0.0, 0.0, 0.0};

  // Table defaults for the lobe, one channel.
  static ModelParams defaults(Lobe lobe);

  // Full parameter vector (model.h layout), size num_full_params(channels).
  std::vector<double> full_vector() const;
  static ModelParams from_full_vector(Lobe lobe, int channels, const double* x);

  // Value of a named parameter for a channel (psi in degrees).
  double get(std::string_view name, int channel = 0) const;
  void set(std::string_view name, int channel, double value);  // psi in degrees
};

// Applies assignments such as "a=0.05", "ks=0.9,0.6,0.3", "psi=30" to the table defaults.
// Any per-channel parameter given three values makes the model RGB; single values are then
// shared by all channels. Throws Error for unknown names, malformed numbers, repeats, or a
// channel count other than 1 or 3. Validates the result (validate()).
ModelParams params_from_assignments(Lobe lobe, const std::vector<std::string>& assignments);

// The range of parameters a model is evaluated in, to full double precision and without
// overflow, whatever its gauge (docs/models.md, "Parameter ranges"). The lobe is evaluated in
// the unit gauge (model.h unit_gauge_lobe), so what bounds it is the shape, not the size:
//   a, b, c (p, q, r)          each in [kMinSemiAxis, kMaxSemiAxis]: normal doubles, so
//                              that their ratios are exact to rounding and the lobe (at
//                              most 2c) is finite;
//   a/c, b/c (p/r, q/r)        each in [1/kMaxShapeRatio, kMaxShapeRatio]: the sums of
//                              squares of the chord and of its gradient (up to ratio^4)
//                              stay within the normal doubles for every direction;
//   ks*c (ks*r), kd, |ka|      at most kMaxCoefficient per channel, so that the intensity
//                              (at most ka + kd + 2 ks c) is finite.
inline constexpr double kMinSemiAxis = 1e-307, kMaxSemiAxis = 1e307;
inline constexpr double kMaxShapeRatio = 1e50;
inline constexpr double kMaxCoefficient = 1e300;

// Refuses impossible parameters: NaN or infinite values, semi-axes <= 0, ks or kd < 0, and
// parameters outside the range above. The message names the parameter (or the ratio or
// product), its value and the range. Throws Error.
void validate(const ModelParams& params);

// The term that makes the model's values large, named as validate() names its ranges: the
// largest over the channels of |ka|, kd and 2 ks c (2 ks r), the terms of the bound of the
// intensity: "ks times c (1e+300 x 1)", "kd (1e+300)", "ka (channel 2) (-1e+300)".
std::string largest_term(const ModelParams& params);

// The one check of a value of the model that an output stores (eval's BRDF, a table's cell, a
// pixel, a renderer fit's intensities): throws Error unless `value` is a finite number of
// magnitude at most `limit`, the largest `output` holds. The sentence names the value, where
// it is, the limit and the term that makes it so (largest_term):
//   "<what> is not a finite number<where>: <term> is too large", or
//   "<what><where> is <value>, more than <output> holds (<limit>): <term> is too large".
// `where` starts with a space (" at theta_i = 89.5 deg"), or is empty.
void require_representable(const ModelParams& params, double value, const std::string& what,
                           const std::string& where,
                           double limit = std::numeric_limits<double>::max(),
                           const std::string& output = "a double");

// Ways the parameters leave the paper's domain (0 < a <= b <= c; p != q, p, q < r), in
// words; empty when inside. These are legitimate to evaluate but worth telling the user.
std::vector<std::string> domain_warnings(const ModelParams& params);

// Whether the model has a specular term: some channel's ks is not 0 (lambert's are all 0).
bool has_lobe(const ModelParams& params);

// The same intensities in the gauge s3 = 1 (s divided by s3, ks times it), where every lobe
// term is of order 1: a gauge far from 1 (c = 1e100, ks = 1e300) would overflow them.
ModelParams in_unit_gauge(ModelParams params);

// Intensity of each channel for unit local directions l and v.
std::array<double, kMaxChannels> intensity(const ModelParams& params, const Vec3<double>& l,
                                           const Vec3<double>& v);

}  // namespace anisofit
