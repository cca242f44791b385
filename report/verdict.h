// What a comparison says, in words: the verdict a reader can repeat (first on the page),
// the three summary lines the commands print, and the honest text of parameter cells and
// warnings (channel labels, "at bound", parametrisations the design cannot tell apart,
// warnings merged across channels and models).
#pragma once

#include <string>
#include <vector>

#include "fit/selection.h"

namespace anisofit::report {

// One or two sentences: which model the data support, in the words of docs/models.md,
// how much worse the best simpler candidate predicts held-out samples (or fits, without
// folds), and where the main rival misses, each number rounded to what it means.
std::vector<std::string> verdict_sentences(const Selection& sel);

// The selection's reason (SelectionVerdict) as one sentence with numbers: what the selected
// model says of the surface, its BIC (and held-out RMSE) against the best simpler, richer and
// same-size candidates, a held-out error that disagrees, the candidates not considered and
// those that failed; or why nothing is selected.
std::string selection_reason(const Selection& sel);

// A parameter's value(s) ± standard error as text: one value per channel labelled "R: ",
// "G: ", "B: " for three channels; "at bound 0" instead of ± for a parameter at an active
// bound; "held" for a parameter the fit held. `pm` joins value and error.
std::string parameter_text(const FitResult& fit, const NamedValue& value, const NamedValue* error,
                           const std::string& pm = " ± ");

// Where one candidate's fit is another parametrisation of a second candidate's, a note for
// the parameter table: takagi (psi free) found (b, a, psi + 90) of a takagi fit (the same
// surface, docs/models.md "The gauge"), shown canonically; for ohira (psi free) with p and
// q exchanged and psi near ±90 the surface is NOT the same, and the note says when this
// design cannot tell the two apart (costs within 1 %). Empty when there is nothing to say.
std::string parametrisation_note(const Selection& sel, int candidate);

// Warnings of every fit, merged: one sentence per distinct warning, followed by the models
// (and, for per-channel parameters, the channels) it applies to.
struct MergedWarning {
  std::string sentence;
  std::vector<std::string> models;    // labels, in the selection's order
  std::vector<std::string> channels;  // "R", "G", "B" when the warning was per channel
};
std::vector<MergedWarning> merged_warnings(const Selection& sel);
// "kd at its bound 0 (no diffuse term) in channels R, G, B of takagi, ohira"
std::string merged_warning_text(const MergedWarning& w);

}  // namespace anisofit::report
