#include "fit/options.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "brdf/member_params.h"
#include "brdf/params.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

double parse_positive(const std::string& text, const std::string& what) {
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty() || !std::isfinite(v) ||
      !(v > 0.0)) {
    throw Error(what + ": '" + text + "' is not a positive number");
  }
  return v;
}

}  // namespace

ResidualSpace parse_residual_space(const std::string& text) {
  if (text == "linear") return ResidualSpace::kLinear;
  if (text == "log") return ResidualSpace::kLog;
  throw Error("unknown residual space '" + text + "' (expected linear or log)");
}

std::string residual_space_name(ResidualSpace s) {
  return s == ResidualSpace::kLinear ? "linear" : "log";
}

Ceiling parse_ceiling(const std::string& text) {
  Ceiling ceiling;
  if (text == "auto") return ceiling;
  if (text == "none") {
    ceiling.kind = Ceiling::Kind::kNone;
    return ceiling;
  }
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty() || !std::isfinite(v) ||
      !(v > 0.0)) {
    throw Error("'" + text +
                "' is not a ceiling: give the BRDF value (1/sr, a finite positive number) at "
                "which the instrument saturates, auto (find a pile-up at the data's largest "
                "value) or none (fit every value as measured)");
  }
  ceiling.kind = Ceiling::Kind::kGiven;
  ceiling.value = v;
  return ceiling;
}

std::string ceiling_name(const Ceiling& ceiling) {
  switch (ceiling.kind) {
    case Ceiling::Kind::kAuto:
      return "auto";
    case Ceiling::Kind::kNone:
      return "none";
    case Ceiling::Kind::kGiven:
      return format_exact(ceiling.value);
  }
  return "auto";
}

LossSpec parse_loss(const std::string& text) {
  LossSpec loss;
  if (text.empty() || text == "none") return loss;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (kind == "huber") {
    loss.kind = LossSpec::Kind::kHuber;
  } else if (kind == "cauchy") {
    loss.kind = LossSpec::Kind::kCauchy;
  } else {
    throw Error("unknown loss '" + text +
                "' (expected none, huber:S, cauchy:S, huber:auto or cauchy:auto)");
  }
  if (colon == std::string::npos) {
    throw Error("loss '" + text + "' needs a scale in residual units, e.g. " + kind + ":0.1");
  }
  if (text.substr(colon + 1) == "auto") {
    loss.auto_scale = true;
    return loss;
  }
  loss.scale = parse_positive(text.substr(colon + 1), "the scale of " + kind);
  return loss;
}

std::string loss_name(const LossSpec& loss) {
  char buf[64];
  switch (loss.kind) {
    case LossSpec::Kind::kNone:
      return "none";
    case LossSpec::Kind::kHuber:
      if (loss.auto_scale) return "huber:auto";
      std::snprintf(buf, sizeof buf, "huber:%g", loss.scale);
      return buf;
    case LossSpec::Kind::kCauchy:
      if (loss.auto_scale) return "cauchy:auto";
      std::snprintf(buf, sizeof buf, "cauchy:%g", loss.scale);
      return buf;
  }
  return "none";
}

std::string shape_scale_name(FamilyMember model) { return std::string(member_scale_name(model)); }

std::string gauge_reason(FamilyMember model) {
  const std::string scale = shape_scale_name(model);
  return "the lobe is homogeneous of degree 1 in its semi-axes, so scaling (" +
         std::string(model == FamilyMember::kOhira ? "p, q, r" : "a, b, c") +
         ") by s and ks by 1/s gives identical intensities: the data cannot determine both " +
         scale + " and ks, and exactly one of them must be held";
}

Gauge gauge_holding(std::string_view name, double value, FamilyMember model) {
  const std::string scale = shape_scale_name(model);
  Gauge g;
  if (name == scale) {
    g.kind = Gauge::Kind::kShapeScale;
  } else if (name == "ks") {
    g.kind = Gauge::Kind::kSpecular;
  } else {
    throw Error("the gauge can hold " + scale + " or ks for model " +
                std::string(member_name(model)) + ", not '" + std::string(name) + "'");
  }
  if (model == FamilyMember::kLambert && g.kind == Gauge::Kind::kSpecular) {
    throw Error("holding ks makes no sense for lambert, which has no specular term");
  }
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw Error("the held " + std::string(name) + " must be a positive number, not " +
                format_sig(value));
  }
  g.value = value;
  return g;
}

std::string gauge_name(const Gauge& gauge, FamilyMember model) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s=%g",
                gauge.kind == Gauge::Kind::kSpecular ? "ks" : shape_scale_name(model).c_str(),
                gauge.value);
  return buf;
}

void free_parameter(std::string_view name, FamilyMember model, FitOptions* options) {
  const std::string scale = shape_scale_name(model);
  if (name == "psi") {
    if (model == FamilyMember::kLambert || model == FamilyMember::kTakagiIso) {
      throw Error("model " + std::string(member_name(model)) +
                  " is isotropic, so the scratch angle psi is not identifiable");
    }
    options->free_psi = true;
  } else if (name == "ka") {
    options->free_ka = true;
  } else if (name == "light-scale") {
    options->free_light_scale = true;
  } else if (name == "dtheta-i" || name == "dtheta-o" || name == "dphi") {
    const int j = name == "dtheta-i" ? 0 : name == "dtheta-o" ? 1 : 2;
    if (model == FamilyMember::kLambert && j > 0) {
      throw Error(
          "model lambert depends on the light's polar angle alone (kd cos theta_i), so "
          "an offset of the view's angles (" +
          std::string(name) + ") cannot be fitted");
    }
    options->angles.free[j] = true;
  } else if (name == scale || name == "all") {
    throw Error(scale + " and ks cannot both be free. " +
                "The lobe is homogeneous of degree 1 in its semi-axes, so scaling the semi-axes "
                "by s and ks by 1/s leaves every intensity unchanged; the Jacobian has the null "
                "vector (semi-axes, -ks) and the parameters would wander. The gauge holds one "
                "of them (" +
                scale + " or ks).");
  } else {
    throw Error(
        "cannot be freed (expected psi, ka, light-scale, or an angle offset dtheta-i, dtheta-o "
        "or dphi; the other parameters of the model are always free)");
  }
}

void set_initial_value(std::string_view name, const std::vector<double>& values, FamilyMember model,
                       FitOptions* options) {
  if (!member_has_param(model, name)) {
    throw Error(member_lacks_param(model, name));
  }
  const ParamSpec* spec = find_param(member_lobe(model), name);
  if (values.size() != 1 && !(spec->per_channel && values.size() == 3)) {
    throw Error("expected " + std::string(spec->per_channel ? "1 or 3 values" : "one value"));
  }
  // Each value within the range a model is evaluated in (brdf/params.h, docs/models.md
  // "Parameter ranges"), and psi within a turn either way: the model repeats every half turn,
  // and beyond that an angle in degrees loses its fraction (at 1e17, all of it).
  const bool semi_axis =
      spec->full_index == kIndexS1 || spec->full_index == kIndexS2 || spec->full_index == kIndexS3;
  for (double v : values) {
    const std::string text = format_sig(v);
    if (!std::isfinite(v)) throw Error(text + " is not a finite number");
    if (spec->domain == Domain::kPositive && !(v > 0.0)) throw Error("must be > 0, got " + text);
    if (spec->domain == Domain::kNonNegative && !(v >= 0.0))
      throw Error("must be >= 0, got " + text);
    if (semi_axis && !(v >= kMinSemiAxis && v <= kMaxSemiAxis)) {
      throw Error(text + " is outside [" + format_sig(kMinSemiAxis) + ", " +
                  format_sig(kMaxSemiAxis) + "], the range of a semi-axis");
    }
    if (spec->per_channel && !(std::fabs(v) <= kMaxCoefficient)) {
      throw Error(text + " is beyond " + format_sig(kMaxCoefficient) +
                  " in magnitude, the range of a coefficient");
    }
    if (spec->full_index == kIndexPsi && !(std::fabs(v) <= kMaxInitialPsiDeg)) {
      const std::string turn = format_sig(kMaxInitialPsiDeg);
      throw Error(text + " is outside [-" + turn + ", " + turn +
                  "] degrees (psi is an angle, and the model repeats every 180 degrees: give it "
                  "within a turn)");
    }
  }
  options->init[std::string(name)] = values;
}

}  // namespace anisofit
