#include "app/model_choice.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>

#include "core/error.h"

namespace anisofit::app {
namespace {

std::string member_list() {
  std::string names;
  for (const FamilyMember m : kFamily) {
    names += std::string(names.empty() ? "" : ", ") + std::string(member_name(m));
  }
  return names;
}

bool is_member_name(const std::string& text) {
  return std::any_of(kFamily.begin(), kFamily.end(),
                     [&](FamilyMember m) { return member_name(m) == text; });
}

}  // namespace

std::string model_option_help() { return member_list() + ", or a fit file FIT.json"; }

bool names_fit_file(const std::string& model) {
  if (is_member_name(model)) return false;
  const std::filesystem::path p(model);
  if (p.extension() == ".json") return true;
  std::error_code ec;
  return model == "-" || std::filesystem::exists(p, ec);
}

ModelChoice choose_model(const std::string& model, const std::vector<std::string>& params,
                         const std::string& option) {
  ModelChoice c;
  c.name = model;
  if (names_fit_file(model)) {
    if (!params.empty()) {
      throw Error("--param with " + option + " " + model +
                  ": a fit file gives every parameter (name a member of the family, such as "
                  "--model takagi, to give them)");
    }
    const FittedModel f = read_fitted_model(model);
    c.member = f.member;
    c.params = f.params;
    c.source = (model == "-" ? "standard input" : f.source) + " (" +
               std::string(member_name(f.member)) + ")";
    c.origin = f.source;
    c.fitted = true;
    return c;
  }
  if (!is_member_name(model)) {
    throw CLI::ValidationError(option,
                               "unknown model '" + model + "': give " + model_option_help());
  }
  c.member = member_from_name(model);
  c.params = member_params_from_assignments(c.member, params);
  c.source = model;
  c.origin = option + " " + model;
  for (const std::string& p : params) c.origin += " --param " + p;
  return c;
}

}  // namespace anisofit::app
