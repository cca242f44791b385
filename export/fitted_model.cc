#include "export/fitted_model.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/angles.h"
#include "core/error.h"

namespace anisofit {

FittedModel read_fitted_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("'" + path + "' is not JSON: " + e.what());
  }
  FittedModel out;
  out.source = path;
  if (j.is_object() && j.contains("models") && j.contains("selected_index")) {
    const auto& models = j["models"];
    const auto& index = j["selected_index"];
    if (!models.is_array() || !index.is_number_integer() || index.get<long>() < 0 ||
        index.get<std::size_t>() >= models.size()) {
      throw Error("'" + path + "': selected_index does not name an entry of models");
    }
    out.source += ", selected candidate " + models[index.get<std::size_t>()].value("label", "?");
    j = models[index.get<std::size_t>()];
  }
  if (!j.is_object() || !j.contains("model") || !j["model"].is_string()) {
    throw Error("'" + path + "': no \"model\" (a file from anisofit fit --json or compare)");
  }
  if (!j.contains("params") || !j["params"].is_object()) {
    throw Error("'" + path + "': no \"params\" object");
  }
  out.member = member_from_name(j["model"].get<std::string>());
  const Lobe lobe = member_lobe(out.member);
  ModelParams p = ModelParams::defaults(lobe);
  const auto& params = j["params"];
  int channels = 1;
  for (const auto& item : params.items()) {
    if (item.value().is_array()) channels = static_cast<int>(item.value().size());
  }
  if (channels != 1 && channels != 3) {
    throw Error("'" + path + "': per-channel parameters have " + std::to_string(channels) +
                " values; 1 or 3 expected");
  }
  p.channels = channels;
  for (int c = 1; c < channels; ++c) p.ks[c] = p.ks[0], p.kd[c] = p.kd[0], p.ka[c] = p.ka[0];
  if (!member_has_lobe(out.member)) p.ks = {0.0, 0.0, 0.0};
  for (const auto& item : params.items()) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const std::string& name = item.key();
    const nlohmann::json& value = item.value();
    const ParamSpec* spec = find_param(lobe, name);
    if (!spec)
      throw Error("'" + path + "': unknown parameter \"" + name + "\" of " +
                  j["model"].get<std::string>());
    auto number = [&](const nlohmann::json& v) {
      if (!v.is_number()) {
        throw Error("'" + path + "': params." + name +
                    " is not a number (not identifiable?): the model is not known");
      }
      return v.get<double>();
    };
    if (value.is_array()) {
      for (int c = 0; c < channels; ++c) p.set(name, c, number(value[c]));
    } else {
      const double v = number(value);
      for (int c = 0; c < (spec->per_channel ? channels : 1); ++c) p.set(name, c, v);
    }
  }
  validate(p);
  out.params = p;
  return out;
}

}  // namespace anisofit
