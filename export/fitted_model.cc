#include "export/fitted_model.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

// nlohmann's message of a refused text, with the token it quotes (what it "last read", or the
// number whose "parsing" overflowed: up to a whole file of one string) cut to an excerpt.
std::string json_refusal(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  for (const std::string marker : {"last read: '", "parsing '"}) {
    const std::size_t at = what.find(marker);
    if (at == std::string::npos) continue;
    std::string token = what.substr(at + marker.size());
    if (!token.empty() && token.back() == '\'') token.pop_back();
    return what.substr(0, at + marker.size() - 1) + quoted_excerpt(token);
  }
  return what.size() <= 300 ? what : quoted_excerpt(what, 200);
}

}  // namespace

FittedModel read_fitted_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw Error("'" + path + "' is not JSON: " + json_refusal(e));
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
    const nlohmann::json& entry = models[index.get<std::size_t>()];
    if (!entry.is_object()) {
      throw Error("'" + path + "': models[" + std::to_string(index.get<std::size_t>()) +
                  "], the selected candidate, is not an object");
    }
    const bool labelled = entry.contains("label") && entry["label"].is_string();
    out.source += ", selected candidate " + (labelled ? entry["label"].get<std::string>() : "?");
    j = entry;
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
  // Every list the same length, 1 or 3 (the channels), and only for per-channel parameters.
  int channels = 1;
  std::string listed;  // the first parameter given as a list
  for (const auto& [name, value] : params.items()) {
    const ParamSpec* spec = find_param(lobe, name);
    if (!value.is_array() || spec == nullptr) continue;  // an unknown name is refused below
    if (!spec->per_channel) {
      throw Error("'" + path + "': params." + name + " is a list; it takes one number");
    }
    const int n = static_cast<int>(std::min<std::size_t>(value.size(), 1000));
    if (listed.empty()) {
      channels = n, listed = name;
    } else if (n != channels) {
      throw Error("'" + path + "': params." + listed + " has " + std::to_string(channels) +
                  " values but params." + name + " " + std::to_string(n) +
                  "; per-channel parameters take 1 or 3, the same for all");
    }
  }
  if (channels != 1 && channels != 3) {
    throw Error("'" + path + "': per-channel parameters have " + std::to_string(channels) +
                " values; 1 or 3 expected");
  }
  p.channels = channels;
  for (int c = 1; c < channels; ++c) p.ks[c] = p.ks[0], p.kd[c] = p.kd[0], p.ka[c] = p.ka[0];
  if (!member_has_lobe(out.member)) p.ks = {0.0, 0.0, 0.0};
  for (const auto& item : params.items()) {
    const std::string& name = item.key();  // a name, not a binding: the lambda below takes it
    const nlohmann::json& value = item.value();
    const ParamSpec* spec = find_param(lobe, name);
    if (!spec)
      throw Error("'" + path + "': unknown parameter " + quoted_excerpt(name) + " of " +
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
