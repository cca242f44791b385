#include "study/stability_trial.h"

#include <chrono>
#include <sstream>

#include "core/error.h"
#include "core/warning.h"
#include "fit/options.h"
#include "fit/result.h"
#include "fit/selection.h"
#include "fit/solver.h"
#include "report/verdict.h"

namespace anisofit::study {
namespace {

// The model compare_models() selects, judged like a fit: a selected member of another form
// than the truth's lacks the truth's quantities and so misses it.
FitResult selected_fit(const Dataset& data, const Method& m) {
  CompareOptions co;
  co.folds = 0;
  co.threads = 1;
  co.residual = m.residual;
  const Selection sel = compare_models(data, co);
  if (sel.selected_model.empty() || sel.selected < 0 ||
      sel.selected >= static_cast<int>(sel.candidates.size())) {
    FitResult none;  // no candidate selected: the reason says why
    none.warnings.push_back(
        Warning(WarningCode::kNothingSelected, {{"reason", report::selection_reason(sel)}}));
    return none;
  }
  return sel.candidates[sel.selected].fit;
}

}  // namespace

Trial run_trial(const Condition& c, const Method& m, std::uint64_t seed) {
  Trial t;
  const auto t0 = std::chrono::steady_clock::now();
  const TruthInvariants truth = truth_invariants(c.truth, c.fitted);
  FitResult r;
  try {
    const Dataset data = make_data(c, seed);
    FitOptions o;
    o.model = c.fitted;
    o.threads = 1;
    o.residual = m.residual;
    o.free_psi = m.free_psi || c.force_free_psi;
    if (c.free_everything) {
      free_parameter(shape_scale_name(o.model), o.model, &o);
      free_parameter("ks", o.model, &o);
    }
    if (m.user_start) o.init = start_values(c, o.free_psi);
    if (m.compare) {
      r = selected_fit(data, m);
    } else if (m.loss != LossSpec::Kind::kNone) {
      o.loss.kind = m.loss;
      o.loss.auto_scale = true;  // --loss huber:auto (fit/robust.h)
    }
    if (!m.compare) r = fit(data, o);
  } catch (const Error& e) {
    t.outcome = Outcome::kError;
    t.detail = std::string("error: ") + e.what();
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return t;
  }
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.warned = !r.warnings.empty();

  const Verdict verdict = judge(truth, r);
  t.outcome = verdict.outcome;
  std::ostringstream detail;
  detail << verdict.compared;
  if (m.compare) detail << "selected " << member_name(r.model) << ", ";
  detail << "converged " << (r.converged ? "yes" : "no") << ", " << r.warnings.size()
         << " warnings";
  for (const Warning& w : r.warnings) detail << "\n      warning: " << warning_message(w);
  t.detail = detail.str();
  return t;
}

}  // namespace anisofit::study
