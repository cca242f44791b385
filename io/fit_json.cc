#include "io/fit_json.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "io/json_schema.h"

namespace anisofit {
namespace {

nlohmann::json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json values_json(const std::vector<double>& v) {
  if (v.size() == 1) return number(v[0]);
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

nlohmann::json named_json(const std::vector<NamedValue>& list) {
  nlohmann::json o = nlohmann::json::object();
  for (const NamedValue& nv : list) o[nv.name] = values_json(nv.values);
  return o;
}

std::string num(double v) {
  if (std::isnan(v)) return "unknown";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

nlohmann::json warning_json(const Warning& w) {
  nlohmann::json j = nlohmann::json::object();
  j["code"] = std::string(warning_code_name(w.code));
  j["message"] = warning_message(w);
  for (const auto& [key, value] : w.values) {
    if (const double* d = std::get_if<double>(&value)) {
      j[key] = number(*d);
    } else if (const std::string* t = std::get_if<std::string>(&value)) {
      j[key] = *t;
    } else {
      j[key] = std::get<std::vector<std::string>>(value);
    }
  }
  return j;
}

nlohmann::json warnings_json(const std::vector<Warning>& warnings) {
  nlohmann::json a = nlohmann::json::array();
  for (const Warning& w : warnings) a.push_back(warning_json(w));
  return a;
}

nlohmann::json light_scales_json(const std::vector<LightScale>& lights) {
  nlohmann::json out = nlohmann::json::array();
  for (const LightScale& l : lights) {
    out.push_back({{"theta_i_deg", l.theta_i_deg},
                   {"phi_i_deg", l.phi_i_deg},
                   {"scale", number(l.scale)},
                   {"error", number(l.error)},
                   {"samples", l.samples},
                   {"held", l.held}});
  }
  return out;
}

nlohmann::json fit_result_json(const FitResult& r) {
  nlohmann::json j;
  j["model"] = std::string(member_name(r.model));
  j["gauge"] = r.gauge;
  j["params"] = named_json(r.values);
  j["stderr"] = named_json(r.stderrs);
  j["invariants"] = named_json(r.invariants);
  j["invariants_stderr"] = named_json(r.invariant_stderrs);
  j["rmse"] = number(r.rmse);
  nlohmann::json by = nlohmann::json::object(), rel = nlohmann::json::object(),
                 counts = nlohmann::json::object();
  for (Region region : kRegions) {
    const RegionError& e = r.by_region[static_cast<int>(region)];
    const std::string name(region_name(region));
    by[name] = e.count ? number(e.rmse) : nlohmann::json(nullptr);
    rel[name] = e.count ? number(e.relative_error) : nlohmann::json(nullptr);
    counts[name] = e.count;
  }
  j["rmse_by_region"] = by;
  j["relative_error_by_region"] = rel;
  nlohmann::json floored = nlohmann::json::array();
  for (Region region : kRegions) {
    if (r.by_region[static_cast<int>(region)].floored)
      floored.push_back(std::string(region_name(region)));
  }
  j["relative_error_floored"] = floored;
  j["n_by_region"] = counts;
  j["cost"] = number(r.cost);
  j["aic"] = number(r.aic);
  j["bic"] = number(r.bic);
  j["n_samples"] = r.n_samples;
  j["n_residuals"] = r.n_residuals;
  j["n_free"] = r.n_free;
  j["iterations"] = r.iterations;
  j["starts"] = r.starts_tried;
  j["seconds"] = r.seconds;
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& [name, seconds] : r.stage_seconds)
    stages.push_back({{"stage", name}, {"seconds", seconds}});
  j["stage_seconds"] = stages;
  j["converged"] = r.converged;
  j["termination"] = r.termination;
  j["residual"] = r.residual;
  j["loss"] = r.loss;
  j["free"] = r.free_names;
  nlohmann::json corr = nlohmann::json::array();
  for (const auto& row : r.correlation) {
    nlohmann::json jr = nlohmann::json::array();
    for (double v : row) jr.push_back(number(v));
    corr.push_back(jr);
  }
  j["correlation"] = corr;
  j["covariance"] = r.covariance_kind;
  j["rank_deficient"] = r.rank_deficient;
  j["active_bounds"] = r.active_bounds;
  nlohmann::json at_bound = nlohmann::json::object();
  for (const BoundAt& b : r.at_bound)
    at_bound[b.parameter] = {{"side", b.side}, {"bound", b.bound}};
  j["at_bound"] = at_bound;
  j["residual_tails"] = {{"noise_level", number(r.noise_level)},
                         {"share_beyond_5", number(r.tail_share)}};
  j["first_order"] = {{"decrement", number(r.first_order_decrement)},
                      {"threshold", kOptimalityTolerance},
                      {"ok", r.first_order_ok}};
  if (!r.light_scales.empty()) {  // --free light-scale
    j["light_scales"] = light_scales_json(r.light_scales);
    j["light_scale_rounds"] = r.light_scale_rounds;
  }
  if (r.angle_offsets.free[0] || r.angle_offsets.free[1] || r.angle_offsets.free[2]) {
    const AngleOffsetFit& a = r.angle_offsets;
    nlohmann::json free = nlohmann::json::array(), values = nlohmann::json::object(),
                   errors = nlohmann::json::object();
    for (int k = 0; k < kAngleOffsetCount; ++k) {
      const std::string key(angle_offset_key(k));
      values[key] = number(a.deg[k]);
      if (!a.free[k]) continue;
      free.push_back(std::string(angle_offset_name(k)));
      errors[key] = number(a.se_deg[k]);
    }
    j["angle_offsets_deg"] = {{"free", free},
                              {"values", values},
                              {"stderr", errors},
                              {"rounds", a.rounds},
                              {"converged", a.converged}};
  }
  j["warnings"] = warnings_json(r.warnings);
  return j;
}

nlohmann::ordered_json fit_file_json(const FitResult& result, const std::string& data,
                                     double load_seconds) {
  nlohmann::json j = fit_result_json(result);
  j["data"] = data;
  j["load_seconds"] = load_seconds;
  return with_schema(kFitSchema, j);
}

std::string fit_result_summary(const FitResult& r, SummaryWarnings warnings) {
  std::ostringstream os;
  os << "model " << member_name(r.model) << " (gauge " << r.gauge << ", residual " << r.residual
     << ", loss " << r.loss << ")\n";
  os << "  " << r.n_samples << " samples, " << r.n_free << " free parameters, " << r.starts_tried
     << " start(s), " << r.iterations << " iterations, " << num(r.seconds) << " s, "
     << (r.converged ? "converged" : "NOT converged") << " (" << r.termination << ")\n";
  os << "parameters (+- standard error):\n";
  for (const NamedValue& v : r.values) {
    const NamedValue* e = nullptr;
    for (const NamedValue& s : r.stderrs) {
      if (s.name == v.name) e = &s;
    }
    os << "  " << v.name << (v.name == "psi" ? " (deg)" : "") << " =";
    for (std::size_t c = 0; c < v.values.size(); ++c) {
      os << " " << num(v.values[c]);
      const std::string name =
          v.values.size() > 1 ? v.name + "[" + std::to_string(c) + "]" : v.name;
      std::string side;
      for (const BoundAt& b : r.at_bound) {
        if (b.parameter == name) side = b.side;
      }
      if (!side.empty()) {
        os << " (at its " << side << " bound)";
      } else if (e != nullptr) {
        os << " +- " << num(e->values[c]);
      }
    }
    if (e == nullptr) os << "  (held)";
    os << "\n";
  }
  if (!r.invariants.empty()) {
    os << "gauge-invariant:";
    for (std::size_t i = 0; i < r.invariants.size(); ++i) {
      os << "  " << r.invariants[i].name << " =";
      for (std::size_t c = 0; c < r.invariants[i].values.size(); ++c) {
        os << " " << num(r.invariants[i].values[c]) << " +- "
           << num(r.invariant_stderrs[i].values[c]);
      }
    }
    os << "\n";
  }
  if (!r.light_scales.empty()) {
    os << "light scales (the brightest held at 1; " << r.light_scale_rounds << " fits):";
    for (const LightScale& l : r.light_scales) {
      os << "  theta_i " << num(l.theta_i_deg) << " phi_i " << num(l.phi_i_deg) << ": "
         << num(l.scale) << (l.held ? " (held)" : " +- " + num(l.error));
    }
    os << "\n";
  }
  if (r.angle_offsets.free[0] || r.angle_offsets.free[1] || r.angle_offsets.free[2]) {
    os << "angle offsets (deg, the encoders' reading above the truth):";
    for (int k = 0; k < kAngleOffsetCount; ++k) {
      os << "  " << angle_offset_name(k) << " = " << num(r.angle_offsets.deg[k]);
      os << (r.angle_offsets.free[k] ? " +- " + num(r.angle_offsets.se_deg[k]) : " (held)");
    }
    os << "  (" << r.angle_offsets.rounds << " refits"
       << (r.angle_offsets.converged ? "" : ", NOT converged") << ")\n";
  }
  os << "standard errors: " << r.covariance_kind << "\n";
  os << "rmse " << num(r.rmse) << " (intensity units); by region:";
  for (Region region : kRegions) {
    const RegionError& e = r.by_region[static_cast<int>(region)];
    os << "  " << region_name(region) << " ";
    if (e.count == 0) {
      os << "(none)";
    } else {
      os << num(e.rmse) << " [rel " << num(e.relative_error)
         << (e.floored ? " (data below floor)" : "") << ", n " << e.count << "]";
    }
  }
  os << "\ncost " << num(r.cost) << ", AIC " << num(r.aic) << ", BIC " << num(r.bic) << "\n";
  if (warnings == SummaryWarnings::kInclude) {
    for (const Warning& w : r.warnings) os << "warning: " << warning_message(w) << "\n";
  }
  return os.str();
}

}  // namespace anisofit
