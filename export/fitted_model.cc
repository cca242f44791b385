#include "export/fitted_model.h"

#include <filesystem>
#include <fstream>
#include <ios>
#include <iostream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"
#include "io/json_schema.h"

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

// The parameters a fit file must give for its member: every one the fit writes in params but
// ka, which a fit holds at 0 unless asked to free it (and then writes).
std::vector<std::string> required_parameters(FamilyMember member) {
  switch (member) {
    case FamilyMember::kLambert:
      return {"kd"};
    case FamilyMember::kTakagiIso:
      return {"a", "c", "ks", "kd"};  // b is a, and the round lobe has no psi
    case FamilyMember::kTakagi:
      return {"a", "b", "c", "ks", "kd", "psi"};
    case FamilyMember::kOhira:
      return {"p", "q", "r", "ks", "kd", "psi"};
  }
  return {};
}

nlohmann::json parse_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error("'" + path + "' is a directory, not a fit file");
  }
  // "-" is standard input (README "One grammar").
  std::ifstream file;
  if (path != "-") {
    file.open(path);
    if (!file) throw Error("cannot read '" + path + "'");
  }
  std::istream& in = path == "-" ? std::cin : file;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("'" + path + "' is not JSON: " + json_refusal(e));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond a double (a 400-digit integer, 1e400): the reader's message quotes it
    // whole; a short excerpt says enough.
    std::string what = e.what();
    const auto open = what.find('\'');
    const auto close = what.rfind('\'');
    if (open != std::string::npos && close > open) what = what.substr(open + 1, close - open - 1);
    throw Error("'" + path + "' holds a number too large for a double: " + quoted_excerpt(what));
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + path + "' is not JSON anisofit can read: " + json_refusal(e));
  } catch (const std::ios_base::failure& e) {
    throw Error("cannot read '" + path + "': " + e.what());
  }
}

FittedModel read_model(const std::string& path) {
  nlohmann::json j = parse_file(path);
  check_schema(j, {kFitSchema, kCompareReportSchema}, path);
  FittedModel out;
  out.source = path;
  if (j.is_object() && j.contains("models") && j.contains("selected_model") &&
      j["selected_model"].is_null()) {
    // The candidate at selected_index is only shown for reference: it is not the model.
    std::string reason =
        j.contains("reason") && j["reason"].is_string() ? j["reason"].get<std::string>() : "";
    const std::string said = "no model is selected: ";
    if (reason.rfind(said, 0) == 0) reason = reason.substr(said.size());
    throw Error("'" + path + "': the comparison selected no model" +
                (reason.empty() ? std::string() : " (" + reason + ")") +
                "; fit the model wanted with anisofit fit and use that file");
  }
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
  std::string first_list;  // the first per-channel parameter given as a list
  for (const auto& [name, value] : params.items()) {
    if (!value.is_array()) continue;
    const int size = static_cast<int>(value.size());
    if (!first_list.empty() && size != channels) {
      throw Error("'" + path + "': params." + name + " has " + std::to_string(size) +
                  " values and params." + first_list + " " + std::to_string(channels) +
                  ": per-channel parameters give one value or one per channel, alike");
    }
    if (first_list.empty()) first_list = name, channels = size;
  }
  if (channels != 1 && channels != 3) {
    throw Error("'" + path + "': per-channel parameters have " + std::to_string(channels) +
                " values; 1 or 3 expected");
  }
  p.channels = channels;
  for (int c = 1; c < channels; ++c) p.ks[c] = p.ks[0], p.kd[c] = p.kd[0], p.ka[c] = p.ka[0];
  p = member_params(out.member, p);
  for (const auto& item : params.items()) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const std::string& name = item.key();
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
      if (!spec->per_channel) {
        throw Error("'" + path + "': params." + name + " is a list, but " + name +
                    " has one value for every channel");
      }
      for (int c = 0; c < channels; ++c) p.set(name, c, number(value[c]));
    } else {
      const double v = number(value);
      for (int c = 0; c < (spec->per_channel ? channels : 1); ++c) p.set(name, c, v);
    }
  }
  // A parameter the model needs and the file lacks is not taken from the table's defaults:
  // the model would silently be another.
  for (const std::string& name : required_parameters(out.member)) {
    if (!params.contains(name)) {
      throw Error("'" + path + "': params." + name +
                  " is missing: " + std::string(member_name(out.member)) +
                  " needs it (the model is not known without it)");
    }
  }
  if (out.member == FamilyMember::kTakagiIso) {
    // takagi-iso's b is a: a file writes a alone (or b equal to it).
    if (params.contains("b") && p.s2 != p.s1) {
      throw Error("'" + path + "': params.b (" + format_sig(p.s2, 10) +
                  ") differs from params.a (" + format_sig(p.s1, 10) + "): takagi-iso has b = a");
    }
    p.s2 = p.s1;
  }
  validate(p);
  out.params = p;
  return out;
}

}  // namespace

FittedModel read_fitted_model(const std::string& path) {
  try {
    return read_model(path);
  } catch (const nlohmann::json::exception& e) {
    // A key of another type than a fit file has (a label that is not text, models that are
    // not objects): the file's fault, not ours.
    throw Error("'" + path + "' is not a fit file anisofit can read: " + json_refusal(e));
  }
}

}  // namespace anisofit
