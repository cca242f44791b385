#include "fit/uncertainty.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "brdf/family.h"
#include "brdf/params.h"
#include "core/angles.h"
#include "core/error.h"

namespace anisofit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Named parameters of the member, with their index in the full vector and a factor for
// display (psi in degrees).
struct NamedIndex {
  std::string name;
  std::vector<int> full;  // per channel for ks/kd/ka
  double factor = 1.0;
  bool free = true;
};

std::vector<NamedIndex> named_indices(const Parametrization& p, const FitOptions& o) {
  const int ch = p.channels;
  std::vector<NamedIndex> out;
  const bool specular_gauge = p.gauge.kind == Gauge::Kind::kSpecular;
  auto per_channel = [&](int (*idx)(int, int)) {
    std::vector<int> v;
    for (int c = 0; c < ch; ++c) v.push_back(idx(ch, c));
    return v;
  };
  if (p.mode != ShapeMode::kNone) {
    auto axis = [&](int i) { return std::string(shape_param_name(p.lobe, i)); };
    out.push_back({axis(0), {kIndexS1}, 1.0, true});
    if (p.model != FamilyMember::kTakagiIso) out.push_back({axis(1), {kIndexS2}, 1.0, true});
    out.push_back({axis(2), {kIndexS3}, 1.0, specular_gauge});
    out.push_back({"ks", per_channel(index_ks), 1.0, true});
  }
  out.push_back({"kd", per_channel(index_kd), 1.0, true});
  if (o.free_ka) out.push_back({"ka", per_channel(index_ka), 1.0, true});
  if (p.model == FamilyMember::kTakagi || p.model == FamilyMember::kOhira) {
    out.push_back({"psi", {kIndexPsi}, kRadToDeg, o.free_psi});
  }
  return out;
}

}  // namespace

Eigen::MatrixXd covariance_from_normal(const Eigen::MatrixXd& jtj, bool* ok) {
  const int k = static_cast<int>(jtj.rows());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(k, k, kNaN);
  *ok = jtj.allFinite();
  if (!*ok) return cov;
  // No variable (every one held at a bound): nothing to invert, and nothing has a variance.
  if (k == 0) return cov;
  // Correlation scaling D = diag(1 / sqrt(jtj_jj)) makes the matrix unit-free, so the cutoff
  // below judges directions by what the data determine, not by the units of the variables.
  Eigen::VectorXd d(k);
  for (int j = 0; j < k; ++j) d[j] = jtj(j, j) > 0.0 ? 1.0 / std::sqrt(jtj(j, j)) : 0.0;
  const Eigen::MatrixXd scaled = d.asDiagonal() * jtj * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  if (es.info() != Eigen::Success) {
    *ok = false;
    return cov;
  }
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const double cutoff = kRankRatio * std::max(lambda.maxCoeff(), 0.0);
  Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) {
    if (!(lambda[i] > cutoff)) continue;  // judged by check_rank, reported there
    inverse.noalias() +=
        es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose() / lambda[i];
  }
  cov = d.asDiagonal() * inverse * d.asDiagonal();
  *ok = cov.allFinite();
  return cov;
}

RankCheck check_rank(const Eigen::MatrixXd& jtj, const std::vector<double>& y) {
  const int k = static_cast<int>(jtj.rows());
  RankCheck rc;
  rc.undetermined.assign(k, false);
  if (k == 0) return rc;
  // A parameter the data does not feel: the change of the residuals for a relative change
  // of the parameter (|column| * max(|y|, 0.01)) is negligible against the largest one.
  Eigen::VectorXd dscale(k), sensitivity(k);
  for (int j = 0; j < k; ++j) {
    sensitivity[j] = std::sqrt(std::max(jtj(j, j), 0.0)) * std::max(std::fabs(y[j]), 0.01);
  }
  std::vector<bool> unfelt(k, false);
  bool zero_column = false;
  for (int j = 0; j < k; ++j) {
    unfelt[j] = !(sensitivity[j] > 1e-9 * sensitivity.maxCoeff());
    zero_column = zero_column || unfelt[j];
    dscale[j] = !unfelt[j] ? 1.0 / std::sqrt(jtj(j, j)) : 0.0;
  }
  Eigen::MatrixXd scaled = dscale.asDiagonal() * jtj * dscale.asDiagonal();
  for (int j = 0; j < k; ++j) {
    if (unfelt[j]) scaled(j, j) = 1.0;  // judged above; keep it out of the collinearity test
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
  rc.ratio = es.eigenvalues()[0] / std::max(es.eigenvalues()[k - 1], 1e-300);
  if (zero_column || rc.ratio < kRankRatio) {
    rc.deficient = true;
    const Eigen::VectorXd v = es.eigenvectors().col(0);
    for (int j = 0; j < k; ++j) {
      rc.undetermined[j] = (rc.ratio < kRankRatio && std::fabs(v[j]) > 0.2) || unfelt[j];
    }
  }
  return rc;
}

namespace {

// The solver variables that are not at a bound, and matrices over them. A variable at a
// bound has no symmetric error: the others' covariance is the conditional one, with it held
// where it is (its rows and columns left out).
struct Inside {
  std::vector<int> side;   // of each variable, as bound_sides: -1 lower, +1 upper, 0 inside
  std::vector<int> index;  // the variables inside, in order

  Inside(const Parametrization& p, const std::vector<double>& y) : side(bound_sides(p, y)) {
    for (int j = 0; j < static_cast<int>(side.size()); ++j) {
      if (side[j] == 0) index.push_back(j);
    }
  }
  // The rows and columns of a (over every variable) of the variables inside.
  Eigen::MatrixXd reduce(const Eigen::MatrixXd& a) const {
    const int m = static_cast<int>(index.size());
    Eigen::MatrixXd r(m, m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) r(i, j) = a(index[i], index[j]);
    }
    return r;
  }
  // r (over the variables inside) over every variable, zero for those at a bound.
  Eigen::MatrixXd expand(const Eigen::MatrixXd& r) const {
    const int k = static_cast<int>(side.size()), m = static_cast<int>(index.size());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(k, k);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) a(index[i], index[j]) = r(i, j);
    }
    return a;
  }
};

// The covariance of the solver variables (zero rows and columns for those at a bound), and
// result->covariance_kind saying what it assumes: the robust loss's sandwich, the sigma of
// the file (with a warning when the residuals disagree with it), or without sigma the HC4 or
// HC1 sandwich. Throws Error when it is not finite.
Eigen::MatrixXd solver_covariance(const Dataset& data, const FitOptions& options,
                                  const Accumulation& acc, const Inside& inside,
                                  const LeverageMeatFn& leverage_meat, FitResult* result) {
  const int k = static_cast<int>(inside.side.size());
  const double n = static_cast<double>(result->n_residuals);
  const Eigen::MatrixXd jtj = inside.reduce(acc.jtj);
  // With a robust loss the curvature of the M-estimator takes the place of J^T J.
  const bool robust = acc.curvature.size() > 0;
  bool ok = false;
  Eigen::MatrixXd cov_y = covariance_from_normal(robust ? inside.reduce(acc.curvature) : jtj, &ok);
  if (!ok) {
    throw Error(
        "the fit failed: the covariance of the parameters is not finite at the solution; "
        "the values (or sigmas) in the file may span too many orders of magnitude");
  }

  const double dof = std::max(n - k, 1.0);
  const bool estimated = data.sigma_estimated;
  if (robust) {
    // H^-1 M H^-1 n/(n-k): the weights of the loss decide what each sample tells.
    cov_y = cov_y * inside.reduce(acc.meat) * cov_y * (n / dof);
    if (!cov_y.allFinite()) {
      throw Error("the fit failed: the robust covariance of the parameters is not finite");
    }
    result->covariance_kind =
        "M-estimator sandwich of the robust loss, H^-1 M H^-1 n/(n-k) with H = sum psi'(r) j j^T "
        "and M = sum psi(r)^2 j j^T: samples beyond the loss's scale count as the loss weighs "
        "them";
  } else if (data.has_sigma) {
    result->covariance_kind =
        estimated ? "from the noise model estimated from the residuals (see the comparison's "
                    "noise model), not rescaled"
                  : "from the sigma in the file: (J^T W J)^-1, not rescaled";
    const double reduced_chi2 = 2.0 * result->cost / dof;
    if (reduced_chi2 > 2.0 || reduced_chi2 < 0.5) {
      result->warnings.push_back(Warning(WarningCode::kSigmaInconsistent,
                                         {{"ratio", std::sqrt(reduced_chi2)},
                                          {"reduced_chi2", reduced_chi2},
                                          {"sigma_source", estimated ? "estimated" : "file"}}));
    }
  } else if (options.essentials_only) {
    result->covariance_kind = "not computed: the caller reads only the parameters and criteria";
  } else {
    // Heteroscedasticity-robust sandwich B M B, B = (J^T J)^-1: HC4 for small samples (each
    // r^2 over a power of 1 - leverage), HC1 (M = sum r^2 j j^T, times n/(n-k)) for large
    // ones, where the two agree.
    const bool hc4 = leverage_meat && result->n_residuals <= kLeverageResiduals;
    if (hc4) {
      cov_y = cov_y * inside.reduce(leverage_meat(inside.expand(cov_y))) * cov_y;
    } else {
      cov_y = cov_y * inside.reduce(acc.meat) * cov_y * (n / dof);
    }
    if (!cov_y.allFinite()) {
      throw Error("the fit failed: the sandwich covariance of the parameters is not finite");
    }
    result->covariance_kind =
        std::string("heteroscedasticity-robust sandwich (") + (hc4 ? "HC4" : "HC1") +
        "): the file gives no sigma, so the errors make no assumption about how the noise "
        "varies between samples";
  }
  return inside.expand(cov_y);
}

// Judges what the data determine, on every variable, at a bound or not: the rows and columns
// of *cov_y of the variables they do not become NaN, and the result says which
// (rank_deficient, a warning).
void mark_undetermined(const Parametrization& p, const std::vector<double>& y,
                       const Accumulation& acc, Eigen::MatrixXd* cov_y, FitResult* result) {
  const RankCheck rank = check_rank(acc.jtj, y);
  if (!rank.deficient) return;
  result->rank_deficient = true;
  std::vector<std::string> involved;
  for (int j = 0; j < p.n(); ++j) {
    if (!rank.undetermined[j]) continue;
    involved.push_back(p.names[j]);
    cov_y->row(j).setConstant(kNaN);
    cov_y->col(j).setConstant(kNaN);
  }
  result->warnings.push_back(
      Warning(WarningCode::kRankDeficient, {{"parameters", involved}, {"ratio", rank.ratio}}));
}

// Lists the variables at a bound in result->at_bound, and says in covariance_kind that the
// errors are conditional on them (or that there are none, every variable being at a bound).
void note_bounds(const Parametrization& p, const Inside& inside, FitResult* result) {
  const std::vector<int>& side = inside.side;
  for (int j = 0; j < p.n(); ++j) {
    if (side[j] == 0) continue;
    result->at_bound.push_back(
        {p.names[j], side[j] < 0 ? "lower" : "upper", side[j] < 0 ? p.lower[j] : p.upper[j]});
  }
  const std::size_t m = inside.index.size();
  if (m == 0) {
    // Nothing is left to move: no covariance to condition on the bounds, no error to give.
    std::string held;
    for (const BoundAt& b : result->at_bound) held += (held.empty() ? "" : ", ") + b.parameter;
    result->covariance_kind = "none: every variable is at a bound of its domain (" + held +
                              "), so no parameter has a standard error";
  } else if (m < side.size()) {
    std::string held;
    for (const BoundAt& b : result->at_bound) held += (held.empty() ? "" : ", ") + b.parameter;
    result->covariance_kind += "; conditional on " + held + " held at " +
                               (result->at_bound.size() > 1 ? "their bounds" : "its bound");
  }
}

// The covariance carried to the full parameter vector, and what it cannot speak for.
struct FullCovariance {
  std::vector<double> x;  // the full parameters at the solution
  Eigen::MatrixXd dx_dy;  // their Jacobian in the solver variables
  Eigen::MatrixXd cov;    // dx_dy cov_y dx_dy^T
  std::vector<int> side;  // of each solver variable, as bound_sides

  // A quantity that moves with a variable at its bound (gradient g in the full parameters)
  // can move only one way from its value: no symmetric error means anything for it.
  bool on_bound(const Eigen::VectorXd& g) const {
    const Eigen::VectorXd along = dx_dy.transpose() * g;
    for (int j = 0; j < static_cast<int>(side.size()); ++j) {
      if (side[j] != 0 && along[j] != 0.0) return true;
    }
    return false;
  }
};

// Fills values, stderrs, free_names and correlation of *result for the named parameters
// (0 error for a held one, NaN for one the data or a bound leave without an error).
void named_parameters(const Parametrization& p, const FitOptions& options,
                      const FullCovariance& full, FitResult* result) {
  const std::vector<double>& x = full.x;
  const Eigen::MatrixXd& cov_x = full.cov;
  std::vector<int> free_rows;
  for (const NamedIndex& ni : named_indices(p, options)) {
    NamedValue value{ni.name, {}}, err{ni.name, {}};
    for (std::size_t c = 0; c < ni.full.size(); ++c) {
      const int idx = ni.full[c];
      value.values.push_back(x[idx] * ni.factor);
      bool held = !ni.free || (ni.name == "ks" && c == 0 && p.gauge.kind == Gauge::Kind::kSpecular);
      err.values.push_back(held ? 0.0 : std::sqrt(std::max(cov_x(idx, idx), 0.0)) * ni.factor);
      if (std::isnan(cov_x(idx, idx))) err.values.back() = kNaN;
      if (full.on_bound(Eigen::VectorXd::Unit(full.dx_dy.rows(), idx))) err.values.back() = kNaN;
      const std::string name =
          ni.full.size() > 1 ? ni.name + "[" + std::to_string(c) + "]" : ni.name;
      if (!held) {
        free_rows.push_back(idx);
        result->free_names.push_back(name);
      }
    }
    result->values.push_back(value);
    if (ni.free) result->stderrs.push_back(err);
  }
  const int nf = static_cast<int>(free_rows.size());
  result->correlation.assign(nf, std::vector<double>(nf));
  for (int i = 0; i < nf; ++i) {
    for (int j = 0; j < nf; ++j) {
      const double cij = cov_x(free_rows[i], free_rows[j]);
      result->correlation[i][j] =
          cij / std::sqrt(cov_x(free_rows[i], free_rows[i]) * cov_x(free_rows[j], free_rows[j]));
    }
  }
}

// Fills invariants and invariant_stderrs of *result: the quantities the gauge does not change
// (a/c, b/c, ks*c; p/r, q/r, ks*r for model O), for a member with a lobe.
void gauge_invariants(const Parametrization& p, const FullCovariance& full, FitResult* result) {
  const std::vector<double>& x = full.x;
  const int nx = num_full_params(p.channels);
  auto invariant = [&](const std::string& name, const std::vector<Eigen::VectorXd>& grads,
                       const std::vector<double>& values) {
    NamedValue v{name, values}, e{name, {}};
    for (const Eigen::VectorXd& g : grads) {
      const double var = g.dot(full.cov * g);
      e.values.push_back(std::isnan(var) || full.on_bound(g) ? kNaN
                                                             : std::sqrt(std::max(var, 0.0)));
    }
    result->invariants.push_back(v);
    result->invariant_stderrs.push_back(e);
  };
  const double s3 = x[kIndexS3];
  auto ratio_grad = [&](int idx) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nx);
    g[idx] = 1.0 / s3;
    g[kIndexS3] = -x[idx] / (s3 * s3);
    return g;
  };
  invariant(shape_ratio_name(p.lobe, 0), {ratio_grad(kIndexS1)}, {x[kIndexS1] / s3});
  if (p.model != FamilyMember::kTakagiIso) {
    invariant(shape_ratio_name(p.lobe, 1), {ratio_grad(kIndexS2)}, {x[kIndexS2] / s3});
  }
  std::vector<Eigen::VectorXd> g;
  std::vector<double> v;
  for (int c = 0; c < p.channels; ++c) {
    Eigen::VectorXd gc = Eigen::VectorXd::Zero(nx);
    gc[index_ks(p.channels, c)] = s3;
    gc[kIndexS3] = x[index_ks(p.channels, c)];
    g.push_back(gc);
    v.push_back(x[index_ks(p.channels, c)] * s3);
  }
  invariant(lobe_scale_name(p.lobe), g, v);
}

}  // namespace

void estimate_uncertainty(const Dataset& data, const Parametrization& p, const FitOptions& options,
                          const std::vector<double>& y, const Accumulation& acc, FitResult* result,
                          const LeverageMeatFn& leverage_meat, const Eigen::MatrixXd* added) {
  const Inside inside(p, y);
  Eigen::MatrixXd cov_y = solver_covariance(data, options, acc, inside, leverage_meat, result);
  if (added != nullptr && added->rows() == cov_y.rows() && added->cols() == cov_y.cols()) {
    cov_y += *added;
    result->covariance_kind += "; with the uncertainty of the lights' scales fitted beside them";
  }
  mark_undetermined(p, y, acc, &cov_y, result);
  note_bounds(p, inside, result);

  // Named parameters, standard errors, correlation, gauge-invariant quantities.
  FullCovariance full;
  full.x.resize(num_full_params(p.channels));
  p.to_full(y.data(), full.x.data());
  full.dx_dy = p.full_jacobian(y.data());
  full.cov = full.dx_dy * cov_y * full.dx_dy.transpose();
  full.side = inside.side;
  named_parameters(p, options, full, result);
  if (p.mode == ShapeMode::kNone) return;
  gauge_invariants(p, full, result);
}

}  // namespace anisofit
