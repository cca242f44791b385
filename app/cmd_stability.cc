// anisofit stability: the map of where each fitting method fails (docs/stability.md).
//
// Hard conditions (ill-posed designs, weak or dirty data, bad starts, data made by other
// models) are each synthesised over many seeds and fitted by each method (residual space,
// loss, psi free or held, a user start or none) through the public fit(). Every fit is
// classified against the truth (rules in kRules below, printed into the doc):
//   right           every gauge-invariant quantity within tolerance of the truth;
//   within errors   not right, but every miss within kSigmaFactor of its own standard error
//                   (or that error unknown): the fit said how little it knows;
//   warned          wrong beyond its errors, and at least one warning;
//   error           fit() refused with an Error (a loud failure);
//   silent          wrong beyond its errors and no warning at all: never acceptable.
//
//   anisofit stability --seeds 10 --jobs 2 --doc docs/stability.md
//       --chart docs/figures/stability.svg --json stability.json
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.h"
#include "app/options.h"
#include "brdf/frame.h"
#include "brdf/params.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"
#include "fit/options.h"
#include "fit/result.h"
#include "fit/selection.h"
#include "fit/solver.h"
#include "io/atomic_file.h"
#include "io/json_util.h"
#include "render/image_io.h"
#include "report/charts.h"
#include "report/verdict.h"
#include "samples/reference_models.h"
#include "samples/synthetic.h"

namespace anisofit::app {
namespace {

// ---- What "reaching the truth" means ---------------------------------------------------

constexpr double kShapeTolerance = 0.05;     // relative, a/c, b/c, ks*c (p/r, q/r, ks*r)
constexpr double kPsiToleranceDeg = 2.0;     // scratch direction, modulo 180 deg
constexpr double kMismatchTolerance = 0.25;  // relative, a/c and b/c against another model
constexpr double kSigmaFactor = 4.0;         // a miss within 4 standard errors is honest
constexpr double kPsiMatters = 1.5;          // psi is compared when the long/short axis ratio
                                             // of the truth is at least this

const char* const kRules =
    "A fit **reaches the truth** when every gauge-invariant quantity is within tolerance: "
    "a/c, b/c and ks·c (p/r, q/r, ks·r for model O) within 5 % relative, and psi within 2° "
    "(modulo 180°) when the true lobe is anisotropic (long over short axis at least 1.5; "
    "otherwise psi is not identifiable and not compared). Data made by Ward's or the GGX "
    "model have no T parameters: their truth is T's shape with the same half widths at half "
    "maximum in the half vector (`samples/reference_models.h`), a/c and b/c within 25 % and "
    "psi within 2°; ks·c is not compared. A fit that misses is **within its errors** when "
    "every miss is at most 4 of its own reported standard errors (an unknown, infinite or "
    "NaN error counts as saying so; a held psi has none); otherwise it is **warned** when "
    "the result carries at least one warning and **silent** when it carries none. "
    "**Error**: fit() refused the problem with a message.";

// ---- Truths ------------------------------------------------------------------------------

enum class TruthKind { kModel, kWard, kGgx };

struct Truth {
  TruthKind kind = TruthKind::kModel;
  ModelParams model;  // kModel: lobe, shape, coefficients (gauge s3 = 1)
  WardParams ward;
  GgxParams ggx;
};

// Gauge-invariant quantities of the truth, in the fit's names ("a/c", ...), psi in degrees.
struct TruthInvariants {
  std::map<std::string, double> values;
  double psi_deg = 0.0;
  bool psi_matters = false;
  double tolerance = kShapeTolerance;
  bool mismatch = false;  // made by another model: no error bars apply
};

TruthInvariants truth_invariants(const Truth& t, FamilyMember fitted) {
  TruthInvariants out;
  const bool ohira = fitted == FamilyMember::kOhira;
  const std::string n1 = ohira ? "p/r" : "a/c", n2 = ohira ? "q/r" : "b/c";
  double r1 = 0, r2 = 0;
  if (t.kind == TruthKind::kModel) {
    r1 = t.model.s1 / t.model.s3, r2 = t.model.s2 / t.model.s3;
    out.values[ohira ? "ks*r" : "ks*c"] = t.model.ks[0] * t.model.s3;
    out.psi_deg = t.model.psi * kRadToDeg;
  } else if (t.kind == TruthKind::kWard) {
    r1 = ward_half_width_tangent(t.ward.alpha_x), r2 = ward_half_width_tangent(t.ward.alpha_y);
    out.psi_deg = t.ward.psi * kRadToDeg;
    out.tolerance = kMismatchTolerance, out.mismatch = true;
  } else {
    r1 = ggx_half_width_tangent(t.ggx.alpha_x), r2 = ggx_half_width_tangent(t.ggx.alpha_y);
    out.psi_deg = t.ggx.psi * kRadToDeg;
    out.tolerance = kMismatchTolerance, out.mismatch = true;
  }
  out.values[n1] = r1, out.values[n2] = r2;
  out.psi_matters = std::max(r1, r2) >= kPsiMatters * std::min(r1, r2);
  return out;
}

double psi_miss_deg(double a_deg, double b_deg) {
  double d = std::fmod(std::fabs(a_deg - b_deg), 180.0);
  return std::min(d, 180.0 - d);
}

// ---- Conditions --------------------------------------------------------------------------

enum class Start { kNearTruth, kFarOff, kAtBound };

struct Condition {
  std::string name;  // short, for tables and --conditions
  std::string what;  // one sentence for the doc
  FamilyMember fitted = FamilyMember::kTakagi;
  Truth truth;
  Design design;
  Noise noise;
  std::function<bool(const Dataset&, std::size_t)> keep;  // null: every sample
  Start start = Start::kNearTruth;                        // the start of methods that give one
  bool force_free_psi = false;                            // every method fits psi
  bool free_everything = false;                           // ask for a, b, c and ks all free
};

ModelParams takagi(double a, double b, double ks, double kd, double psi_deg = 0.0) {
  ModelParams p = ModelParams::defaults(Lobe::kTakagi);
  p.s1 = a, p.s2 = b, p.s3 = 1.0, p.ks[0] = ks, p.kd[0] = kd, p.psi = psi_deg * kDegToRad;
  return p;
}

Design random_design(std::size_t count) {
  Design d;
  d.kind = DesignKind::kRandom;
  d.count = count;
  return d;
}

double half_angle_deg(const Dataset& d, std::size_t i) { return std::acos(d.hz[i]) * kRadToDeg; }

std::vector<Condition> conditions() {
  std::vector<Condition> out;
  const ModelParams base = takagi(0.05, 0.25, 0.5, 0.1);
  Noise one_percent;
  one_percent.relative = 0.01;
  auto add = [&](std::string name, std::string what) -> Condition& {
    Condition c;
    c.name = std::move(name), c.what = std::move(what);
    c.truth.model = base;
    c.design = random_design(2000);
    c.noise = one_percent;
    out.push_back(std::move(c));
    return out.back();
  };
  add("clean",
      "the reference: T with a/c 0.05, b/c 0.25, ks 0.5, kd 0.1, 2000 random samples, "
      "1 % noise");
  add("far start",
      "as clean, methods with a start begin far off: a and b x10 (at most 0.95), "
      "ks / 100, kd + 0.5 (psi + 40 deg when free)")
      .start = Start::kFarOff;
  add("bound start",
      "as clean, methods with a start begin at the bounds: a = b = c, ks and kd "
      "at their lower bound")
      .start = Start::kAtBound;
  {
    Condition& c = add("near-isotropic",
                       "a/c 0.1, b/c 0.105, psi 20 deg, psi free for every "
                       "method: psi is barely identifiable");
    c.truth.model = takagi(0.1, 0.105, 0.5, 0.1, 20.0);
    c.force_free_psi = true;
  }
  add("a,b,c,ks free",
      "as clean, asking for all four of a, b, c and ks free (the gauge: "
      "rank-deficient by construction)")
      .free_everything = true;
  {
    Condition& c = add("grazing only",
                       "only samples with light and view at theta >= 70 deg "
                       "(600 grazing same-side samples and random ones)");
    c.design = random_design(3000);
    c.design.grazing = 600;
    c.keep = [](const Dataset& d, std::size_t i) {
      return d.theta_i[i] >= 70.0 && d.theta_o[i] >= 70.0;
    };
  }
  add("no peak", "as clean without the samples whose half vector is within 10 deg of the normal")
      .keep = [](const Dataset& d, std::size_t i) { return half_angle_deg(d, i) >= 10.0; };
  add("half hemisphere", "as clean without the views on one side (view y < 0)").keep =
      [](const Dataset& d, std::size_t i) { return d.vy[i] >= 0.0; };
  {
    Condition& c = add("in-plane",
                       "a/c 0.003, b/c 0.06, ks 0.5, kd 0.1, psi 30 deg free; only "
                       "the incidence planes of lights at azimuths 0, 45, 90 deg, "
                       "0.5 % noise");
    c.truth.model = takagi(0.003, 0.06, 0.5, 0.1, 30.0);
    c.design.kind = DesignKind::kPlanes;
    c.design.theta_step = 5.0;
    c.design.scan_step = 1.0;
    c.design.theta_max = 85.0;
    c.noise.relative = 0.005;
    c.force_free_psi = true;
    c.keep = [](const Dataset& d, std::size_t i) {
      const double dphi = std::fabs(std::remainder(d.phi_o[i] - d.phi_i[i], 360.0));
      return dphi < 1e-6 || std::fabs(dphi - 180.0) < 1e-6 || d.theta_i[i] == 0.0 ||
             d.theta_o[i] == 0.0;
    };
  }
  {
    Condition& c = add("O singular frame",
                       "model O (p/r 0.1, q/r 0.3) fitted by O, lights "
                       "within 12 deg of the scratch azimuth at theta_i >= "
                       "75 deg, where O's frame is singular");
    c.fitted = FamilyMember::kOhira;
    ModelParams o = ModelParams::defaults(Lobe::kOhira);
    o.s1 = 0.1, o.s2 = 0.3, o.s3 = 1.0, o.ks[0] = 0.5, o.kd[0] = 0.1, o.psi = 0.0;
    c.truth.model = o;
    c.design = random_design(30000);
    c.keep = [](const Dataset& d, std::size_t i) {
      return d.theta_i[i] >= 75.0 && std::fabs(d.ly[i]) <= std::sin(12.0 * kDegToRad);
    };
  }
  add("outliers 1%", "as clean with 1 % of the samples x10").noise.outlier_fraction = 0.01;
  add("outliers 10%", "as clean with 10 % of the samples x10").noise.outlier_fraction = 0.10;
  add("noise 10%", "as clean with 10 % relative noise").noise.relative = 0.10;
  add("noise 30%", "as clean with 30 % relative noise").noise.relative = 0.30;
  add("N = 10", "as clean with 10 random samples").design.count = 10;
  add("N = 50", "as clean with 50 random samples").design.count = 50;
  add("N = 200", "as clean with 200 random samples").design.count = 200;
  add("peak 1e4 x diffuse", "as clean with the peak 2 ks c = 10^4 kd (kd 5e-5)").truth.model.kd[0] =
      5e-5;
  {
    Condition& c = add("peak 1e-2 x diffuse",
                       "as clean with the peak 2 ks c = 10^-2 kd (kd 5, "
                       "ks 0.025): a weak lobe");
    c.truth.model.kd[0] = 5.0, c.truth.model.ks[0] = 0.025;
  }
  add("narrow a/c 0.003",
      "a/c 0.003, b/c 0.015, 2000 random samples: narrower than the "
      "sampling")
      .truth.model = takagi(0.003, 0.015, 0.5, 0.1);
  add("broad b/c 0.95", "a/c 0.3, b/c 0.95: a lobe almost as broad as the hemisphere").truth.model =
      takagi(0.3, 0.95, 0.5, 0.1);
  add("psi 5 deg held",
      "a/c 0.01, b/c 0.2 (b/a 20) with the scratches at psi 5 deg; methods "
      "that hold psi hold it at 0")
      .truth.model = takagi(0.01, 0.2, 0.5, 0.1, 5.0);
  {
    Condition& c = add("Ward data",
                       "Ward's rolled aluminium (rho_d 0.1, rho_s 0.21, alpha_x "
                       "0.04, alpha_y 0.09), fitted by T");
    c.truth.kind = TruthKind::kWard;
    c.truth.ward = WardParams{0.1, 0.21, 0.04, 0.09, 0.0};
  }
  {
    Condition& c = add("GGX data",
                       "anisotropic GGX (kd 0.1, ks 0.5, alpha_x 0.05, alpha_y "
                       "0.2, Smith masking), fitted by T");
    c.truth.kind = TruthKind::kGgx;
    c.truth.ggx = GgxParams{0.1, 0.5, 0.05, 0.2, 0.0};
  }
  return out;
}

Dataset make_data(const Condition& c, std::uint64_t seed) {
  Dataset all;
  switch (c.truth.kind) {
    case TruthKind::kModel:
      all = synthesize(c.truth.model, c.design, c.noise, seed);
      break;
    case TruthKind::kWard:
      all = synthesize_ward(c.truth.ward, c.design, c.noise, seed);
      break;
    case TruthKind::kGgx:
      all = synthesize_ggx(c.truth.ggx, c.design, c.noise, seed);
      break;
  }
  if (!c.keep) return all;
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (c.keep(all, i)) rows.push_back(i);
  }
  return all.subset(rows);
}

// ---- Methods -----------------------------------------------------------------------------

struct Method {
  std::string name;
  ResidualSpace residual = ResidualSpace::kLinear;
  LossSpec::Kind loss = LossSpec::Kind::kNone;
  bool free_psi = false;
  bool user_start = false;
  bool compare = false;  // compare_models() instead of fit(): the selected candidate is judged
};

std::vector<Method> methods() {
  using K = LossSpec::Kind;
  return {
      {"default", ResidualSpace::kLinear, K::kNone, false, false},
      {"log", ResidualSpace::kLog, K::kNone, false, false},
      {"huber", ResidualSpace::kLinear, K::kHuber, false, false},
      {"cauchy", ResidualSpace::kLinear, K::kCauchy, false, false},
      {"psi free", ResidualSpace::kLinear, K::kNone, true, false},
      {"start", ResidualSpace::kLinear, K::kNone, false, true},
      {"log+huber+psi", ResidualSpace::kLog, K::kHuber, true, false},
      {"compare", ResidualSpace::kLinear, K::kNone, false, false, true},
  };
}

// The user start of a condition, by name; c (r) is the gauge's, 1. psi only when it is
// free: a held psi given with --init is not a start but the value the fit keeps.
std::map<std::string, std::vector<double>> start_values(const Condition& c, bool free_psi) {
  const TruthInvariants t = truth_invariants(c.truth, c.fitted);
  const bool ohira = c.fitted == FamilyMember::kOhira;
  double r1 = t.values.at(ohira ? "p/r" : "a/c"), r2 = t.values.at(ohira ? "q/r" : "b/c");
  double ks = 0.5, kd = 0.1;
  if (c.truth.kind == TruthKind::kModel) ks = c.truth.model.ks[0], kd = c.truth.model.kd[0];
  if (c.truth.kind == TruthKind::kWard) kd = c.truth.ward.rho_d / kPi;
  if (c.truth.kind == TruthKind::kGgx) kd = c.truth.ggx.kd / kPi;
  double psi = t.psi_deg;
  switch (c.start) {
    case Start::kNearTruth:  // a plausible user guess: 30 % off, 3 deg off
      r1 *= 1.3, r2 *= 0.8, ks *= 1.3, kd *= 1.2, psi += 3.0;
      break;
    case Start::kFarOff:
      r1 = std::min(10 * r1, 0.95), r2 = std::min(10 * r2, 0.95), ks /= 100, kd += 0.5;
      psi += 40.0;
      break;
    case Start::kAtBound:
      r1 = 1.0, r2 = 1.0, ks = 0.0, kd = 0.0;
      break;
  }
  if (!ohira && r1 > r2) std::swap(r1, r2);
  std::map<std::string, std::vector<double>> init = {
      {ohira ? "p" : "a", {r1}}, {ohira ? "q" : "b", {r2}}, {"ks", {ks}}, {"kd", {kd}}};
  if (free_psi) init["psi"] = {psi};
  return init;
}

// ---- One fit, classified -----------------------------------------------------------------

enum class Outcome { kRight, kWithinErrors, kWarned, kError, kSilent };
constexpr int kNumOutcomes = 5;
const char* const kOutcomeNames[kNumOutcomes] = {"right", "within errors", "warned", "error",
                                                 "silent"};

struct Trial {
  Outcome outcome = Outcome::kError;
  bool warned = false;
  double seconds = 0.0;
  std::string detail;  // what was fitted against the truth, and the warnings
};

double value_of(const std::vector<NamedValue>& list, const std::string& name) {
  for (const NamedValue& v : list) {
    if (v.name == name && !v.values.empty()) return v.values[0];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

bool has_named(const std::vector<NamedValue>& list, const std::string& name) {
  return std::any_of(list.begin(), list.end(), [&](const NamedValue& v) { return v.name == name; });
}

// Whether a method applies to a condition: compare_models() has no gauge to break.
bool applies(const Condition& c, const Method& m) { return !(m.compare && c.free_everything); }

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

  bool right = true, within = true;
  std::ostringstream detail;
  for (const auto& [name, want] : truth.values) {
    if (truth.mismatch && name.rfind("ks", 0) == 0) continue;
    const double got = value_of(r.invariants, name);
    const double se = value_of(r.invariant_stderrs, name);
    const bool ok = std::isfinite(got) && std::fabs(got / want - 1.0) <= truth.tolerance;
    const bool honest =
        !truth.mismatch && has_named(r.invariants, name) &&
        (!std::isfinite(se) || (std::isfinite(got) && std::fabs(got - want) <= kSigmaFactor * se));
    right = right && ok;
    within = within && (ok || honest);
    detail << name << " " << format_sig(got, 4) << " +- " << format_sig(se, 2) << " (truth "
           << format_sig(want, 4) << ")  ";
  }
  if (truth.psi_matters) {
    const double got = value_of(r.values, "psi");
    const double miss = psi_miss_deg(got, truth.psi_deg);
    const bool ok = miss <= kPsiToleranceDeg;
    const bool free = has_named(r.stderrs, "psi");
    const double se = free ? value_of(r.stderrs, "psi") : 0.0;
    const bool honest =
        !truth.mismatch && free && (!std::isfinite(se) || miss <= kSigmaFactor * se);
    right = right && ok;
    within = within && (ok || honest);
    detail << "psi " << format_sig(got, 4) << " +- " << format_sig(se, 2) << " (truth "
           << format_sig(truth.psi_deg, 4) << ")  ";
  }
  if (right) {
    t.outcome = Outcome::kRight;
  } else if (within) {
    t.outcome = Outcome::kWithinErrors;
  } else {
    t.outcome = t.warned ? Outcome::kWarned : Outcome::kSilent;
  }
  if (m.compare) detail << "selected " << member_name(r.model) << ", ";
  detail << "converged " << (r.converged ? "yes" : "no") << ", " << r.warnings.size()
         << " warnings";
  for (const Warning& w : r.warnings) detail << "\n      warning: " << warning_message(w);
  t.detail = detail.str();
  return t;
}

// ---- The sweep ---------------------------------------------------------------------------

struct Cell {
  std::array<int, kNumOutcomes> counts{};
  int warned = 0;
  std::vector<double> seconds;
  std::vector<std::uint64_t> silent_seeds;
  int n() const {
    int s = 0;
    for (int k : counts) s += k;
    return s;
  }
};

double median_of(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct SweepArgs {
  int seeds = 10;
  int jobs = 1;
  std::vector<std::string> only_conditions, only_methods;
  std::string doc, chart, json;
  bool verbose = false;
};

template <typename T>
std::vector<T> select(const std::vector<T>& all, const std::vector<std::string>& names,
                      const char* what) {
  if (names.empty()) return all;
  std::vector<T> out;
  for (const std::string& n : names) {
    auto it = std::find_if(all.begin(), all.end(), [&](const T& x) { return x.name == n; });
    if (it == all.end()) {
      std::string known;
      for (const T& x : all) known += (known.empty() ? "'" : ", '") + x.name + "'";
      throw Error(std::string("unknown ") + what + " '" + n + "' (known: " + known + ")");
    }
    out.push_back(*it);
  }
  return out;
}

// Runs every (condition, method, seed); cells[condition][method].
std::vector<std::vector<Cell>> sweep(const std::vector<Condition>& conds,
                                     const std::vector<Method>& meths, const SweepArgs& args) {
  struct Task {
    int ci, mi;
    std::uint64_t seed;
  };
  std::vector<Task> tasks;
  for (int ci = 0; ci < static_cast<int>(conds.size()); ++ci)
    for (int mi = 0; mi < static_cast<int>(meths.size()); ++mi)
      for (int s = 1; s <= args.seeds && applies(conds[ci], meths[mi]); ++s)
        tasks.push_back({ci, mi, static_cast<std::uint64_t>(s)});
  std::vector<Trial> trials(tasks.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  auto worker = [&] {
    for (std::size_t k = next++; k < tasks.size(); k = next++) {
      const Task& task = tasks[k];
      trials[k] = run_trial(conds[task.ci], meths[task.mi], task.seed);
      if (args.verbose) {
        std::lock_guard<std::mutex> lock(print);
        std::cerr << conds[task.ci].name << " | " << meths[task.mi].name << " | seed " << task.seed
                  << ": " << kOutcomeNames[static_cast<int>(trials[k].outcome)] << " ("
                  << format_fixed(trials[k].seconds, 3) << " s)\n      " << trials[k].detail
                  << "\n";
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < args.jobs; ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();

  std::vector<std::vector<Cell>> cells(conds.size(), std::vector<Cell>(meths.size()));
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    Cell& cell = cells[tasks[k].ci][tasks[k].mi];
    ++cell.counts[static_cast<int>(trials[k].outcome)];
    cell.warned += trials[k].warned ? 1 : 0;
    cell.seconds.push_back(trials[k].seconds);
    if (trials[k].outcome == Outcome::kSilent) cell.silent_seeds.push_back(tasks[k].seed);
  }
  return cells;
}

// ---- Outputs -----------------------------------------------------------------------------

Json to_json(const std::vector<Condition>& conds, const std::vector<Method>& meths,
             const std::vector<std::vector<Cell>>& cells, int seeds) {
  Json out = Json::object();
  out["seeds"] = seeds;
  Json cs = Json::array();
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    Json c = Json::object();
    c["name"] = conds[ci].name;
    Json ms = Json::array();
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      const Cell& cell = cells[ci][mi];
      Json m = Json::object();
      m["method"] = meths[mi].name;
      m["fits"] = cell.n();
      for (int k = 0; k < kNumOutcomes; ++k) m[kOutcomeNames[k]] = cell.counts[k];
      m["with warnings"] = cell.warned;
      m["silent seeds"] = cell.silent_seeds;
      m["median seconds"] = median_of(cell.seconds);
      ms.push_back(m);
    }
    c["methods"] = ms;
    cs.push_back(c);
  }
  out["conditions"] = cs;
  return out;
}

const std::array<charts::Colour, kNumOutcomes> kOutcomeColours = {
    charts::rgb(46, 139, 87),    // right: green
    charts::rgb(140, 200, 235),  // within errors: light blue
    charts::rgb(240, 170, 60),   // warned: orange
    charts::rgb(150, 150, 150),  // error: grey
    charts::rgb(215, 40, 40),    // silent: red
};

// Conditions (rows) x methods (columns); each cell split left to right into the shares of
// the outcomes, coloured by outcome, with the number of silent fits written in it.
svg::Canvas draw_map(const std::vector<Condition>& conds, const std::vector<Method>& meths,
                     const std::vector<std::vector<Cell>>& cells, int seeds) {
  charts::Plot plot;
  const int nc = static_cast<int>(conds.size()), nm = static_cast<int>(meths.size());
  plot.width = 220 + 105 * nm;
  plot.height = 150 + 26 * nc;
  plot.title = "Where each method fails: outcome of " + std::to_string(seeds) + " seeds per cell";
  plot.notes = {
      "green right, blue within its errors, orange wrong but warned, grey refused "
      "with an error, red wrong and silent (their count written in the cell)"};
  plot.grid = false;
  plot.legend = charts::LegendPlace::kNone;
  plot.x.label = "method";
  plot.x.min = 0, plot.x.max = nm;
  plot.y.label = "condition";
  plot.y.min = 0, plot.y.max = nc;
  for (int mi = 0; mi < nm; ++mi) {
    plot.x.ticks.push_back(mi + 0.5);
    plot.x.tick_labels.push_back(meths[mi].name);
  }
  for (int ci = 0; ci < nc; ++ci) {
    plot.y.ticks.push_back(nc - ci - 0.5);
    plot.y.tick_labels.push_back(conds[ci].name);
  }
  for (int ci = 0; ci < nc; ++ci) {
    for (int mi = 0; mi < nm; ++mi) {
      const Cell& cell = cells[ci][mi];
      const int n = std::max(cell.n(), 1);
      double x = mi + 0.04;
      const double width = 0.92, y0 = nc - ci - 0.92, y1 = nc - ci - 0.08;
      for (int k = 0; k < kNumOutcomes; ++k) {
        if (cell.counts[k] == 0) continue;
        const double w = width * cell.counts[k] / n;
        charts::Shade s;
        s.x0 = x, s.x1 = x + w, s.y0 = y0, s.y1 = y1;
        s.colour = kOutcomeColours[k];
        plot.shades.push_back(s);
        x += w;
      }
      const int silent = cell.counts[static_cast<int>(Outcome::kSilent)];
      if (silent > 0 || cell.n() == 0) {
        charts::Label label;
        label.x = mi + 0.5, label.y = nc - ci - 0.68;
        label.text = cell.n() == 0 ? "n/a" : std::to_string(silent) + " silent";
        label.colour = charts::rgb(0, 0, 0);
        label.align = charts::Align::kCentre;
        label.size = 12;
        plot.labels.push_back(label);
      }
    }
  }
  return charts::draw(plot);
}

std::string cell_text(const Cell& cell) {
  if (cell.n() == 0) return "n/a";
  const auto& k = cell.counts;
  std::string s = std::to_string(k[0]) + " · " + std::to_string(k[1]) + " · " +
                  std::to_string(k[2]) + " · " + std::to_string(k[3]) + " · ";
  const int silent = k[static_cast<int>(Outcome::kSilent)];
  s += silent > 0 ? "**" + std::to_string(silent) + "**" : "0";
  return s;
}

std::string method_words(const Method& m) {
  std::string s = residual_space_name(m.residual) + " residuals, loss ";
  s += m.loss == LossSpec::Kind::kNone    ? "none"
       : m.loss == LossSpec::Kind::kHuber ? "huber"
                                          : "cauchy";
  s += m.loss == LossSpec::Kind::kNone ? "" : " (--loss KIND:auto, scale from the data)";
  s += m.free_psi ? ", psi free" : ", psi held at 0";
  s += m.user_start ? ", the condition's start given with --init" : ", no start (grid search)";
  if (m.compare) {
    s = "compare_models() (every member of the family, psi held and free, BIC; no folds), "
        "judged on the candidate it selects: a selected member of another form than the "
        "truth's misses the truth's quantities";
  }
  return s;
}

void write_doc(const std::string& path, const std::string& chart, const SweepArgs& args,
               const std::vector<Condition>& conds, const std::vector<Method>& meths,
               const std::vector<std::vector<Cell>>& cells) {
  std::ostringstream o;
  o << "# Stability map: where each fitting method fails\n\n"
    << "<!-- generated by `bash scripts/stability.sh` (anisofit stability); do not edit -->\n\n"
    << "Each hard condition below is synthesised with seeds 1 to " << args.seeds
    << " and fitted by every method through the public `fit()`. The question for each fit: "
       "did it reach the truth, and if not, did it say so?\n\n"
    << "Regenerate this page and its chart with `bash scripts/stability.sh` (it runs "
       "`anisofit stability --seeds "
    << args.seeds
    << " --doc docs/stability.md --chart docs/figures/stability.svg`). A "
       "single cell with every fit described: `anisofit stability --conditions 'NAME' "
       "--methods 'METHOD' --seeds N --verbose`.\n\n"
    << "## Outcomes\n\n"
    << kRules << "\n\n";
  if (!chart.empty()) {
    std::string rel = chart;
    if (rel.rfind("docs/", 0) == 0) rel = rel.substr(5);
    o << "![stability map](" << rel << ")\n\n";
  }
  // A table of conditions (rows) x methods (columns), a cell's text from `text`.
  auto table = [&](const std::function<std::string(const Cell&)>& text) {
    o << "| condition |";
    for (const Method& m : meths) o << " " << m.name << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < meths.size(); ++i) o << "---|";
    o << "\n";
    for (std::size_t ci = 0; ci < conds.size(); ++ci) {
      o << "| " << conds[ci].name << " |";
      for (std::size_t mi = 0; mi < meths.size(); ++mi) o << " " << text(cells[ci][mi]) << " |";
      o << "\n";
    }
  };
  o << "## The map\n\nEach cell: right · within errors · warned · error · **silent**, out of "
    << args.seeds << " fits.\n\n";
  table(cell_text);
  o << "\n## Share of fits with at least one warning, and median time per fit\n\n";
  table([](const Cell& cell) -> std::string {
    if (cell.n() == 0) return "n/a";
    return format_percent(static_cast<double>(cell.warned) / std::max(cell.n(), 1)) + ", " +
           format_sig(1e3 * median_of(cell.seconds), 3) + " ms";
  });
  o << "\nTimes are wall-clock per fit on one thread (robust losses include their pilot fit), "
       "with "
    << args.jobs << " fits running at once; they vary with the machine's load.\n\n";
  o << "## Silent failures\n\n";
  bool any = false;
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      const Cell& cell = cells[ci][mi];
      if (cell.silent_seeds.empty()) continue;
      any = true;
      o << "- " << conds[ci].name << ", " << meths[mi].name << ": seeds";
      for (std::uint64_t s : cell.silent_seeds) o << " " << s;
      o << " (`anisofit stability --conditions '" << conds[ci].name << "' --methods '"
        << meths[mi].name << "' --seeds " << cell.silent_seeds.back() << " --verbose`)\n";
    }
  }
  if (!any) o << "None.\n";
  o << "\n## Conditions\n\n| condition | what | fitted by |\n|---|---|---|\n";
  for (const Condition& c : conds) {
    o << "| " << c.name << " | " << c.what << " | " << member_name(c.fitted) << " |\n";
  }
  o << "\nUnless a condition says otherwise the truth is model T (gauge c = 1, psi 0), the "
       "design 2000 random samples (light and view uniform in solid angle) and the noise 1 % "
       "relative; the file has no sigma.\n\n## Methods\n\n| method | what |\n|---|---|\n";
  for (const Method& m : meths) o << "| " << m.name << " | " << method_words(m) << " |\n";
  o << "\nThe start of `start` is the condition's: a plausible guess 30 % off in the shape, "
       "ks and kd (and 3° off in psi when psi is free), unless the condition gives another. Robust "
       "losses take their scale from the data, as `--loss huber:auto` does (docs/fitting.md): a "
       "fit without a loss first, then fits at 1.345 (Huber) or 2.385 (Cauchy) times the robust "
       "noise level (1.4826 times the median absolute deviation) of the previous fit's "
       "residuals, until the scale settles.\n";
  const std::string text = o.str();
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

void run(const SweepArgs& args) {
  if (args.seeds < 1) throw Error("--seeds must be at least 1");
  if (args.jobs < 1) throw Error("--jobs must be at least 1");
  const auto conds = select(conditions(), args.only_conditions, "condition");
  const auto meths = select(methods(), args.only_methods, "method");
  const auto cells = sweep(conds, meths, args);
  if (!args.chart.empty()) {
    const std::string svg = draw_map(conds, meths, cells, args.seeds).document();
    write_file_atomically(args.chart, [&](std::ostream& out) { out << svg; });
  }
  if (!args.doc.empty()) write_doc(args.doc, args.chart, args, conds, meths, cells);
  const Json json = to_json(conds, meths, cells, args.seeds);
  if (args.json == "-") {
    std::cout << json.dump(2) << "\n";
  } else if (!args.json.empty()) {
    write_file_atomically(args.json, [&](std::ostream& out) { out << json.dump(2) << "\n"; });
  }
  // A one-line summary per condition on stderr.
  for (std::size_t ci = 0; ci < conds.size(); ++ci) {
    std::cerr << conds[ci].name << ":";
    for (std::size_t mi = 0; mi < meths.size(); ++mi) {
      std::cerr << "  " << meths[mi].name << " " << cell_text(cells[ci][mi]);
    }
    std::cerr << "\n";
  }
}

}  // namespace

void register_stability(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "stability",
      "Sweep hard conditions x fitting methods over many seeds and map where fits fail "
      "(docs/stability.md)");
  auto args = std::make_shared<SweepArgs>();
  cmd->add_option("--seeds", args->seeds, "seeds per cell (1 .. N)")
      ->check(kPositiveWholeNumber)
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "fits run at once (each on one thread)")
      ->check(kPositiveWholeNumber)
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--conditions", args->only_conditions, "only these conditions (by name)")
      ->delimiter(';');
  cmd->add_option("--methods", args->only_methods, "only these methods (by name)")->delimiter(';');
  cmd->add_option("--doc", args->doc, "write the map as Markdown to this file");
  cmd->add_option("--chart", args->chart, "write the map's chart (SVG) to this file");
  cmd->add_option("--json", args->json, "write the counts as JSON to this file ('-': stdout)");
  cmd->add_flag("--verbose", args->verbose, "describe every fit on stderr");
  cmd->callback([args] {
    check_outputs({{"--doc", args->doc}, {"--chart", args->chart}, {"--json", args->json}}, {});
    run(*args);
  });
}

}  // namespace anisofit::app
