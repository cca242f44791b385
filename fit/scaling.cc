#include "fit/scaling.h"

#include <string>

#include "brdf/family.h"
#include "fit/problem.h"

namespace anisofit {
namespace {

// The factor of a parameter or invariant by its docs/models.md name.
double factor_of(const std::string& name, const FitScaling& s) {
  for (Lobe lobe : {Lobe::kTakagi, Lobe::kOhira}) {
    for (int axis = 0; axis < 3; ++axis) {
      if (name == shape_param_name(lobe, axis)) return s.shape;
    }
    if (name == lobe_scale_name(lobe)) return s.intensity;
  }
  if (name == "ks") return s.specular;
  if (name == "kd" || name == "ka") return s.intensity;
  return 1.0;  // psi and the shape ratios
}

void scale_values(std::vector<NamedValue>* list, const FitScaling& s) {
  for (NamedValue& v : *list) {
    const double f = factor_of(v.name, s);
    for (double& x : v.values) x *= f;
  }
}

}  // namespace

FitScaling fit_scaling(const Dataset& data, const FitOptions& options) {
  FitScaling s;
  s.intensity = intensity_scale(data, options.residual, options.threads);
  if (options.gauge.kind == Gauge::Kind::kShapeScale) {
    s.shape = options.gauge.value;
    s.specular = s.intensity / s.shape;
  } else {
    s.specular = options.gauge.value;
    s.shape = s.intensity / s.specular;
  }
  return s;
}

FitOptions internal_options(const FitOptions& options, const FitScaling& scaling, bool has_sigma) {
  FitOptions o = options;
  o.gauge.value = 1.0;
  if (!has_sigma) o.loss.scale = options.loss.scale / scaling.intensity;
  for (auto& [name, values] : o.init) {
    const double f = factor_of(name, scaling);
    for (double& v : values) v /= f;
  }
  return o;
}

void to_user_units(const FitScaling& s, bool has_sigma, FitResult* r) {
  r->params.s1 *= s.shape, r->params.s2 *= s.shape, r->params.s3 *= s.shape;
  for (int c = 0; c < kMaxChannels; ++c) {
    r->params.ks[c] *= s.specular;
    r->params.kd[c] *= s.intensity;
    r->params.ka[c] *= s.intensity;
  }
  scale_values(&r->values, s);
  scale_values(&r->stderrs, s);
  scale_values(&r->invariants, s);
  scale_values(&r->invariant_stderrs, s);
  if (!has_sigma) r->cost *= s.intensity * s.intensity;
}

}  // namespace anisofit
