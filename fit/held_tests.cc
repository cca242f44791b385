#include "fit/held_tests.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/warning.h"
#include "fit/robust.h"

namespace anisofit {

HeldScores held_scores(const ResidualData& rd, const Parametrization& p, const FitOptions& internal,
                       const std::vector<double>& y, int threads) {
  HeldScores out;
  const bool anisotropic =
      internal.model == FamilyMember::kTakagi || internal.model == FamilyMember::kOhira;
  out.ka_tested = !internal.free_ka && (internal.test_alternatives || internal.test_held_ka);
  out.psi_tested = anisotropic && !internal.free_psi && internal.test_alternatives;
  if (!out.ka_tested && !out.psi_tested) return out;
  // The same model with the held parameters free, at the held solution (ka = 0, psi held).
  FitOptions freed = internal;
  freed.free_ka = true;
  freed.free_psi = freed.free_psi || out.psi_tested;
  const Parametrization q(p.model, p.channels, freed, p.fixed_psi);
  std::vector<double> x(num_full_params(p.channels));
  p.to_full(y.data(), x.data());
  const std::vector<double> z = q.from_full(x.data());
  Accumulation acc;
  accumulate_all(rd, q, z.data(), true, true, threads, &acc);
  // The fit's variables as combinations of q's: d x/d y = (d x/d z) T (q's shape variables
  // may differ from p's, e.g. ordered against free ratios, but span the same directions).
  const Eigen::MatrixXd dq = q.full_jacobian(z.data());
  const Eigen::MatrixXd t = dq.colPivHouseholderQr().solve(p.full_jacobian(y.data()));
  const std::vector<int> inside = inside_bounds(p, y);
  const int nf = static_cast<int>(inside.size());
  auto test = [&](const std::vector<int>& held) {
    // Rows [fitted variables inside their bounds, held parameters] as combinations of q's.
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(q.n(), nf + static_cast<int>(held.size()));
    for (int j = 0; j < nf; ++j) m.col(j) = t.col(inside[j]);
    for (std::size_t j = 0; j < held.size(); ++j) m(held[j], nf + static_cast<int>(j)) = 1.0;
    std::vector<int> fitted(nf), tested(held.size());
    for (int j = 0; j < nf; ++j) fitted[j] = j;
    for (std::size_t j = 0; j < held.size(); ++j) tested[j] = nf + static_cast<int>(j);
    return score_test(m.transpose() * acc.jtj * m, m.transpose() * acc.jtr,
                      m.transpose() * acc.meat * m, fitted, tested, rd.n_used);
  };
  if (out.ka_tested) {
    std::vector<int> held;
    for (int c = 0; c < p.channels; ++c) held.push_back(q.i_ka[c]);
    out.ka = test(held);
  }
  if (out.psi_tested) out.psi = test({q.i_psi});
  return out;
}

namespace {

// The value of `name` (channel c) among a result's invariants, values and their errors.
struct Quantity {
  double value = NAN, error = NAN;
};
Quantity quantity(const FitResult& r, const std::string& name, std::size_t c) {
  Quantity q;
  auto find = [&](const std::vector<NamedValue>& values, const std::vector<NamedValue>& errors) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (values[i].name != name || c >= values[i].values.size()) continue;
      q.value = values[i].values[c];
      for (const NamedValue& e : errors) {
        if (e.name == name && c < e.values.size()) q.error = e.values[c];
      }
      return true;
    }
    return false;
  };
  if (!find(r.invariants, r.invariant_stderrs)) find(r.values, r.stderrs);
  return q;
}

}  // namespace

void held_ka_test(const FitOptions& options, const HeldScores& scores, const RefitFn& refit,
                  FitResult* result) {
  if (!scores.ka_tested || !(scores.ka.p_value < kHeldTestAlpha)) return;
  FitOptions o = options;
  o.free_ka = true;
  o.test_alternatives = o.test_held_ka = false;
  o.essentials_only = false;  // its errors and invariants are read
  o.init = start_at(*result, options);
  const std::optional<FitResult> fitted = refit_alternative(refit, o);
  if (!fitted) return;
  const FitResult& freed = *fitted;
  // The quantity freeing ka moves most, in the held fit's errors.
  std::vector<std::string> names{"kd"};
  for (const NamedValue& v : result->invariants) names.push_back(v.name);
  double shift = 0.0;
  std::string moved;
  std::size_t moved_channel = 0;
  for (const std::string& name : names) {
    for (int c = 0; c < result->params.channels; ++c) {
      const Quantity held = quantity(*result, name, c), free = quantity(freed, name, c);
      if (!(held.error > 0.0) || !std::isfinite(free.value)) continue;
      const double s = std::fabs(free.value - held.value) / held.error;
      if (s > shift) shift = s, moved = name, moved_channel = c;
    }
  }
  if (!(shift > kOffsetMaterial)) return;
  std::size_t channel = 0;  // the channel of the largest offset in its errors
  double best = -1.0;
  for (int c = 0; c < result->params.channels; ++c) {
    const Quantity ka = quantity(freed, "ka", c);
    const double z = ka.error > 0.0 ? std::fabs(ka.value) / ka.error : 0.0;
    if (z > best) best = z, channel = c;
  }
  const Quantity ka = quantity(freed, "ka", channel);
  const Quantity before = quantity(*result, moved, moved_channel);
  const Quantity after = quantity(freed, moved, moved_channel);
  const bool rgb = result->params.channels > 1;
  auto named = [&](const std::string& n, std::size_t c) {
    return rgb ? n + "[" + std::to_string(c) + "]" : n;
  };
  result->warnings.push_back(
      Warning(WarningCode::kKaHeldMisfits, {{"ka", ka.value},
                                            {"ka_error", ka.error},
                                            {"channel", static_cast<double>(channel)},
                                            {"p_value", scores.ka.p_value},
                                            {"threshold", kHeldTestAlpha},
                                            {"moved", named(moved, moved_channel)},
                                            {"held_value", before.value},
                                            {"free_value", after.value},
                                            {"shift", shift}}));
}

}  // namespace anisofit
