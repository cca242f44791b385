// What a fit is asked to do: the model, which parameters are free, the gauge, the residual
// space and loss, and how it starts; the functions below check what is asked of the parameters
// (each throws Error with a message naming the bad value).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "brdf/family.h"
#include "core/error.h"
#include "core/interrupt.h"

namespace anisofit {

// Residual spaces: linear  r = (I_model - I_data) / sigma_I   (sigma_I = 1 without sigma)
//                  log     r = (log(1 + I_model) - log(1 + I_data)) / (sigma_I / (1 + I_data))
enum class ResidualSpace { kLinear, kLog };

struct LossSpec {
  enum class Kind { kNone, kHuber, kCauchy };
  Kind kind = Kind::kNone;
  double scale = 1.0;  // S, in residual units
  // --loss huber:auto / cauchy:auto: S from the data (fit/robust.h fit_auto_scale).
  bool auto_scale = false;
};

// The gauge (docs/models.md "Gauge"): exactly one of {c, ks} ({r, ks} for ohira) is held.
// kShapeScale holds c (or r) at `value`; kSpecular holds ks of the first channel at `value`.
struct Gauge {
  enum class Kind { kShapeScale, kSpecular };
  Kind kind = Kind::kShapeScale;
  double value = 1.0;
};

// The instrument's ceiling (docs/fitting.md "Saturated samples"): values of an instrument that
// saturated pile up at its largest reading and say only that the true value is at least there.
// kAuto censors a pile-up of samples at the data's largest value where one is found
// (fit/saturation.h); kGiven censors every sample at or above `value` (BRDF, 1/sr, the same for
// every channel); kNone fits every value as measured.
struct Ceiling {
  enum class Kind { kAuto, kNone, kGiven };
  Kind kind = Kind::kAuto;
  double value = 0.0;  // kGiven: finite and > 0
};

// The instrument's angle zero errors (docs/fitting.md "Angle offsets"): offsets its encoders
// read above the truth on every sample, the light's polar angle (dtheta-i), the view's
// (dtheta-o), and the azimuth between the light's and the view's arms (dphi, split evenly
// between the two: a turn of both together is psi's). The true angles are theta_i - dtheta_i,
// theta_o - dtheta_o, phi_i + dphi / 2 and phi_o - dphi / 2.
inline constexpr int kAngleOffsetCount = 3;
struct AngleOffsets {
  std::array<bool, kAngleOffsetCount> free{};  // fitted (--free dtheta-i, dtheta-o, dphi)
  std::array<double, kAngleOffsetCount> at{};  // radians: applied to every sample's angles
  bool any_free() const { return free[0] || free[1] || free[2]; }
  bool any_applied() const { return at[0] != 0.0 || at[1] != 0.0 || at[2] != 0.0; }
};
// "dtheta-i", "dtheta-o", "dphi" (the --free names), and their JSON keys "dtheta_i", ...
// (inline: the output layers name them without linking the fit).
inline std::string_view angle_offset_name(int j) {
  constexpr std::string_view kNames[kAngleOffsetCount] = {"dtheta-i", "dtheta-o", "dphi"};
  return kNames[j];
}
inline std::string_view angle_offset_key(int j) {
  constexpr std::string_view kKeys[kAngleOffsetCount] = {"dtheta_i", "dtheta_o", "dphi"};
  return kKeys[j];
}
// --free light-scale's fits at most (fit/light_scale.h).
inline constexpr int kLightScaleRounds = 8;

struct FitOptions {
  FamilyMember model = FamilyMember::kTakagi;
  bool free_psi = false;  // psi stays at its initial value (0 unless --init psi=...) otherwise
  bool free_ka = false;   // the ambient term is a scene hack: held at 0 unless freed
  // One scale per fixed light, the brightest held at 1 (fit/light_scale.h, --free light-scale).
  bool free_light_scale = false;
  // --free light-scale's fits at most and the light held at 1 (-1: the brightest as the
  // scales go). A comparison fits its candidates to data its
  // estimate has already divided by the scales with 1 round and that estimate's held light:
  // the scales stay where they are, and the candidates' errors take in their uncertainty.
  int light_scale_rounds = kLightScaleRounds;
  int light_scale_held = -1;
  Gauge gauge;
  ResidualSpace residual = ResidualSpace::kLinear;
  LossSpec loss;
  Ceiling ceiling;
  AngleOffsets angles;
  int starts = 4;  // grid starts polished by Ceres
  // The starts are polished on an evenly spaced subsample of this many samples when the data
  // has more than twice as many (fit/polish.h); the benchmark varies it.
  std::size_t polish_subsample = 16384;
  int threads = 0;           // 0: all hardware threads
  bool paper_domain = true;  // 0 < a <= b <= c; p, q <= r
  int max_iterations = 200;
  // Test the result against the nearest alternatives, each one more fit of the same data:
  // the lobe against lambert, a held psi against psi free (fit/diagnostics.h), a held ka
  // against an offset (fit/held_tests.h). Held-out refits, which only need the parameters,
  // skip them.
  bool test_alternatives = true;
  // The held ka's test even where test_alternatives is off (compare's candidates: the
  // comparison weighs the lobe against lambert and psi held against free, not an offset).
  bool test_held_ka = false;
  // Compute only what a refit's caller reads: the parameters, the cost, rmse, AIC and BIC.
  // No sandwich covariance, regions or solution warnings (held-out refits and the
  // alternatives' refits, which read nothing else).
  bool essentials_only = false;
  // User initial values, by docs/models.md name (psi in degrees); per-channel ones 1 or 3 values.
  // When any is given the grid search is skipped; missing shape values take the table
  // defaults and missing linear coefficients are solved for.
  std::map<std::string, std::vector<double>> init;
  // Asked between the stages of the fit and at every solver iteration; true stops the fit,
  // which then throws Interrupted (core/interrupt.h; Ctrl-C in the Python module). Empty:
  // never asked. What it refers to must outlive the fit.
  std::function<bool()> interrupted;
};

ResidualSpace parse_residual_space(const std::string& text);
std::string residual_space_name(ResidualSpace s);
// "none", "huber:S", "cauchy:S", "huber:auto", "cauchy:auto"
LossSpec parse_loss(const std::string& text);
std::string loss_name(const LossSpec& loss);
// "auto", "none" or a positive number V (BRDF, 1/sr); throws Error for anything else.
Ceiling parse_ceiling(const std::string& text);
std::string ceiling_name(const Ceiling& ceiling);  // "auto", "none", "0.25"

// The parameters a fit holds, frees and starts from, by their docs/models.md names. Each
// throws Error with a message about the parameter, to which a front end (the command line's
// --gauge, --free and --init in app/options.h, the Python module's arguments) adds its own
// spelling of the request.

// "c", or "r" for ohira: the shape scale the gauge may hold.
std::string shape_scale_name(FamilyMember model);
// Why exactly one of the shape scale and ks is held, in a sentence.
std::string gauge_reason(FamilyMember model);
// The gauge holding the member's parameter `name` (its shape scale or ks) at `value`, which
// must be finite and positive. Refuses any other parameter, and ks for lambert.
Gauge gauge_holding(std::string_view name, double value, FamilyMember model);
std::string gauge_name(const Gauge& gauge, FamilyMember model);  // "c=1", "ks=0.5"
// Frees psi, ka, light-scale (one scale per fixed light) or an angle offset (dtheta-i, dtheta-o,
// dphi). Refuses, with the reason, the shape scale (or "all"), which cannot be free with ks; psi of
// an isotropic member; dtheta-o and dphi of lambert, whose intensity does not depend on the view;
// and any other name (those parameters are always free).
void free_parameter(std::string_view name, FamilyMember model, FitOptions* options);
// Starts the fit from `values` of parameter `name` (psi in degrees; one value, or three for a
// per-channel parameter). A name the member does not have (member_param_names: ohira's a,
// lambert's psi or ks, takagi-iso's b or psi) is refused, naming the member's parameters; so
// is a value outside the parameter's domain and range (brdf/params.h: a semi-axis in
// [kMinSemiAxis, kMaxSemiAxis], ks and kd >= 0, |ks|, |kd|, |ka| <= kMaxCoefficient) and a psi
// beyond kMaxInitialPsiDeg either way.
inline constexpr double kMaxInitialPsiDeg = 360.0;
void set_initial_value(std::string_view name, const std::vector<double>& values, FamilyMember model,
                       FitOptions* options);

}  // namespace anisofit
