// The model of a fit file: what `tabulate` and `export` start from.
//
// Accepts the JSON of `anisofit fit --json` (keys model, params) or a comparison report.json
// (the candidate at selected_index of models). Parameters are read by their docs/models.md
// names (psi in degrees; ks, kd, ka one number or [r, g, b]); lambert has no lobe (ks = 0).
#pragma once

#include <string>

#include "brdf/family.h"
#include "brdf/params.h"

namespace anisofit {

struct FittedModel {
  FamilyMember member = FamilyMember::kTakagi;
  ModelParams params;
  std::string source;  // the file, and "selected candidate <label>" for a report
};

// Throws Error naming the file for a document of another kind or of a newer version than this
// anisofit reads (its "schema" and "schema_version", io/json_schema.h; a file without them,
// from an earlier anisofit, is read), and naming the file and the key for a file that is a
// directory or is not JSON (a number beyond a double included), lacks model or params, names
// an unknown model, lacks a parameter its model needs (all of its params but ka, which a fit
// holds at 0 unless freed; b of takagi-iso, which is a), or gives a parameter that is not a
// number (null: not identifiable, is refused too: the model is then not known).
FittedModel read_fitted_model(const std::string& path);

}  // namespace anisofit
