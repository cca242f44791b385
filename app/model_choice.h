// --model and --param, one way for every command that evaluates a model (eval, render,
// tabulate, export): a member of the family by name (lambert, takagi-iso, takagi, ohira)
// with its parameters, or a fitted model as a fit file (anisofit fit --json-out FIT.json, or
// a compare report.json: export/fitted_model.h).
#pragma once

#include <string>
#include <vector>

#include "brdf/family.h"
#include "brdf/member_params.h"
#include "brdf/params.h"
#include "export/fitted_model.h"

namespace anisofit::app {

struct ModelChoice {
  FamilyMember member = FamilyMember::kTakagi;
  ModelParams params;
  std::string name;    // as given: the member's name or the fit file
  std::string source;  // for messages: "takagi", or "fit.json (takagi)"
  std::string origin;  // where the parameters come from: the fit file ("fit.json", "r.json,
                       // selected candidate takagi"), or "--model takagi --param ..."
  bool fitted = false;

  // The model as export/ takes it.
  FittedModel as_fitted() const { return {member, params, origin}; }
};

// What --model accepts, for help texts.
std::string model_option_help();

// True when `model` names a fit file rather than a member: it ends in .json, or it is no
// member's name and a file of that name exists.
bool names_fit_file(const std::string& model);

// The model --model and --param name. An unknown model is a usage error (CLI::ValidationError,
// status 2) listing the accepted names; a fit file with --param is refused (Error): its
// parameters are the fit's.
ModelChoice choose_model(const std::string& model, const std::vector<std::string>& params,
                         const std::string& option = "--model");

}  // namespace anisofit::app
