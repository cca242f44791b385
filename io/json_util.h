// JSON descriptions of model parameters, synthetic designs and noise, shared by the
// manifests of synthetic datasets and by result files. Keys keep insertion order.
//
// Parameters use the names of brdf/params.h (psi in degrees); per-channel parameters are a
// number for one channel and an [r, g, b] array for three.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "brdf/family.h"
#include "brdf/params.h"
#include "samples/synthetic.h"

namespace anisofit {

using Json = nlohmann::ordered_json;

// A per-channel value: a number for one channel, an array for RGB.
inline Json channel_values_to_json(const std::array<double, kMaxChannels>& values, int channels) {
  if (channels == 1) return values[0];
  Json array = Json::array();
  for (int ch = 0; ch < channels; ++ch) array.push_back(values[ch]);
  return array;
}

// {"a": .., "b": .., "c": .., "ks": .., "kd": .., "ka": .., "psi": ..} in table order.
inline Json params_to_json(const ModelParams& params) {
  Json out = Json::object();
  for (const ParamSpec& spec : param_table(params.lobe)) {
    if (spec.per_channel) {
      std::array<double, kMaxChannels> v{};
      for (int ch = 0; ch < params.channels; ++ch) v[ch] = params.get(spec.name, ch);
      out[std::string(spec.name)] = channel_values_to_json(v, params.channels);
    } else {
      out[std::string(spec.name)] = params.get(spec.name);
    }
  }
  return out;
}

// The quantities the data determine whatever the gauge (docs/models.md, "Gauge"):
// a/c, b/c, ks*c for takagi; p/r, q/r, ks*r for ohira.
inline Json gauge_invariants_to_json(const ModelParams& params) {
  const std::string s1(shape_param_name(params.lobe, 0)), s2(shape_param_name(params.lobe, 1)),
      s3(shape_param_name(params.lobe, 2));
  std::array<double, kMaxChannels> ks_s3{};
  for (int ch = 0; ch < params.channels; ++ch) ks_s3[ch] = params.ks[ch] * params.s3;
  Json out = Json::object();
  out[s1 + "/" + s3] = params.s1 / params.s3;
  out[s2 + "/" + s3] = params.s2 / params.s3;
  out["ks*" + s3] = channel_values_to_json(ks_s3, params.channels);
  return out;
}

inline Json model_to_json(const ModelParams& params) {
  Json out = Json::object();
  out["model"] = std::string(lobe_name(params.lobe));
  out["channels"] = params.channels;
  out["params"] = params_to_json(params);
  out["gauge_invariant"] = gauge_invariants_to_json(params);
  return out;
}

// The design and the options that apply to its kind.
inline Json design_to_json(const Design& d) {
  Json out = Json::object();
  out["kind"] = std::string(design_kind_name(d.kind));
  switch (d.kind) {
    case DesignKind::kGrid:
      out["theta_step_deg"] = d.theta_step;
      out["phi_step_deg"] = d.phi_step;
      out["theta_max_deg"] = d.theta_max;
      break;
    case DesignKind::kPlanes:
      out["theta_step_deg"] = d.theta_step;
      out["scan_step_deg"] = d.scan_step;
      out["theta_max_deg"] = d.theta_max;
      out["phi_i_deg"] = d.plane_phi_i;
      break;
    case DesignKind::kUtia:
      out["theta_deg"] = "0..75 step 15";
      out["phi_deg"] = "0..352.5 step 7.5";
      break;
    case DesignKind::kRandom:
      out["count"] = d.count;
      out["theta_max_deg"] = d.theta_max;
      break;
    case DesignKind::kLights:
      out["count"] = d.count;
      out["theta_max_deg"] = d.theta_max;
      out["light_theta_deg"] = d.light_theta;
      out["phi_i_deg"] = d.plane_phi_i;
      break;
    case DesignKind::kHalfDiff:
      out["rings"] = d.rings;
      out["theta_d_step_deg"] = d.theta_step;
      out["phi_step_deg"] = d.phi_step;
      out["theta_d_max_deg"] = d.theta_max;
      break;
  }
  out["retro_cone_deg"] = d.retro_cone;
  out["grazing"] = d.grazing;
  out["theta_ceiling_deg"] = d.theta_ceiling;
  return out;
}

inline Json noise_to_json(const Noise& n) {
  Json out = Json::object();
  out["relative"] = n.relative;
  out["floor"] = n.floor;
  out["photon_gain"] = n.photon_gain;
  out["outlier_fraction"] = n.outlier_fraction;
  if (n.outlier_fraction > 0.0) {
    out["outlier_mode"] = std::string(outlier_mode_name(n.outlier_mode));
    if (n.outlier_mode == OutlierMode::kMultiply) out["outlier_factor"] = n.outlier_factor;
  }
  out["sigma_recorded"] = n.record_sigma;
  return out;
}

}  // namespace anisofit
