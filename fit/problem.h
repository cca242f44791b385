// The least-squares problem behind a fit, independent of Ceres: how the solver's variables
// map to model parameters (gauge, domain, psi), and the batched evaluation of residuals and
// their Jacobian over a range of samples with the analytic gradients of brdf/.
//
// Solver variables y (size n()), by shape mode:
//   iso       y = [b/c]                         a = b = S*y0
//   ordered   y = [b/c, a/b], both in (0, 1]    b = S*y0, a = S*y0*y1   (paper: a <= b <= c)
//   ratios    y = [s1/s3, s2/s3]                s1 = S*y0, s2 = S*y1  (psi free, or ohira)
// then [S] when the gauge holds ks (S = s3 free; otherwise S is the gauge value), [psi] when
// free, then ks (every channel except the first under a ks gauge), kd, [ka] per channel.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "brdf/family.h"
#include "brdf/params.h"
#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace ceres {
class LossFunction;
}

namespace anisofit {

enum class ShapeMode { kNone, kIso, kOrdered, kRatios };

inline constexpr double kRatioLowerBound = 1e-4;

// The most solver variables a member has: two shape ratios, the scale s3 (under a ks gauge)
// and psi, then ks, kd and ka of every channel, less the one the gauge holds (s3 or ks of the
// first channel). Every full parameter but the held one, so arrays of this size hold a row.
inline constexpr int kMaxSolverVariables = 2 + 1 + 1 + 3 * kMaxChannels - 1;
static_assert(kMaxSolverVariables == num_full_params(kMaxChannels) - 1,
              "the gauge holds one full parameter and every other may be a solver variable");

class Parametrization {
 public:
  Parametrization(FamilyMember model, int channels, const FitOptions& options, double fixed_psi);

  int n() const { return static_cast<int>(names.size()); }
  void to_full(const double* y, double* x) const;
  // d(s1, s2, s3, psi)/dy, row-major 4 x n().
  void shape_jacobian(const double* y, double* g) const;
  // d x / d y, row-major num_full_params(channels) x n().
  Eigen::MatrixXd full_jacobian(const double* y) const;
  // Solver variables for a full parameter vector (clamped into the bounds).
  std::vector<double> from_full(const double* x) const;

  FamilyMember model;
  Lobe lobe;
  int channels;
  ShapeMode mode;
  Gauge gauge;
  double fixed_psi;
  int i_r1 = -1, i_r2 = -1, i_scale = -1, i_psi = -1;
  std::array<int, kMaxChannels> i_ks{-1, -1, -1}, i_kd{-1, -1, -1}, i_ka{-1, -1, -1};
  std::vector<double> lower, upper;  // +-infinity where unbounded
  std::vector<std::string> names;    // solver variable names, e.g. "b/c", "ks[1]"
};

// Where each solver variable is at y: -1 at its lower bound, +1 at its upper, 0 inside (within
// kAtBoundTolerance of the bound, relative to max(1, |y|)).
inline constexpr double kAtBoundTolerance = 1e-7;
std::vector<int> bound_sides(const Parametrization& p, const std::vector<double>& y);
// The solver variables inside their bounds (bound_sides 0), in order: those a test's
// projection fits (a variable at a bound is held there).
std::vector<int> inside_bounds(const Parametrization& p, const std::vector<double>& y);

// The data as the residuals see it: target, weight per residual, and the loss.
struct ResidualData {
  const Dataset* data = nullptr;
  int channels = 1;
  bool has_lobe = true;
  Lobe lobe = Lobe::kTakagi;
  ResidualSpace space = ResidualSpace::kLinear;
  const ceres::LossFunction* loss = nullptr;  // not owned; null for plain least squares
  // Per channel, per sample: target_at() and weight_at(). weight 0 leaves the sample out
  // (theta_i = 90 deg). Linear residuals of a file without sigma (direct) have weight 1 and
  // target I / intensity_scale, computed from the dataset where they are read: no arrays are
  // made (a pass reads the file's values where it would read the targets, and no fresh memory
  // is touched). Otherwise the arrays live in `storage`, shared by copies of this struct (a
  // refit of the same data reads them without making them again).
  bool direct = false;
  double inv_intensity_scale = 1.0;  // 1 / intensity_scale, for direct targets
  std::array<std::span<const double>, kMaxChannels> target, weight;  // empty when direct
  std::shared_ptr<const std::array<std::vector<double>, 2 * kMaxChannels>> storage;
  double target_at(int c, std::size_t i) const {
    return direct ? intensity_from_brdf(data->brdf[c][i], data->lz[i]) * inv_intensity_scale
                  : target[c][i];
  }
  double weight_at(int c, std::size_t i) const {
    return direct ? (data->usable(i) ? 1.0 : 0.0) : weight[c][i];
  }
  std::size_t n_used = 0;  // residuals with weight > 0
  // Intensities are in units of this scale: target and model are I / intensity_scale.
  double intensity_scale = 1.0;
  // With a loss, the rows accumulate() gives: false, those of the robustified residuals
  // (what the solver sees); true, the unrobustified rows times sqrt(psi'(r)), so that J^T J is
  // the M-estimator's curvature (robust_curvature below).
  bool curvature_rows = false;
  // Samples censored at the instrument's ceiling (fit/saturation.h): residual (c, i) of a
  // value at or above censor.from[c] has the target of min(value, censor.ceiling[c]) where the
  // model is below it, and is 0 (no cost, no derivative) where the model reaches it.
  Censoring censor;
  bool censored_at(int c, std::size_t i) const { return data->brdf[c][i] >= censor.from[c]; }
  // The target of a censored residual.
  double censored_target(int c, std::size_t i) const {
    const double ceiling = intensity_from_brdf(censor.ceiling[c], data->lz[i]);
    const double t =
        space == ResidualSpace::kLinear ? ceiling * inv_intensity_scale : std::log1p(ceiling);
    return std::min(target_at(c, i), t);
  }
};

// linear: target = I_data / F, weight = F/sigma_I (or 1, and then direct: target_at() gives
// I_data * (1/F)); log: target = log(1 + I_data), weight = (1 + I_data)/sigma_I (or 1), with
// F = intensity_scale (1 for log residuals, which are not scale-free). With sigma the weighted
// residuals do not depend on F; without, they are those of the data divided by F. Throws Error when
// a log residual cannot be formed, and when a value, a sigma or a weighted residual would not be
// finite (naming the sample). The work is split over `threads` threads (the same result whatever
// their number).
ResidualData make_residual_data(const Dataset& data, FamilyMember model, ResidualSpace space,
                                const ceres::LossFunction* loss, std::size_t* excluded,
                                double intensity_scale = 1.0, int threads = 1);

// The scale that makes a fit's internal intensities of order 1: the root mean square of the
// usable intensities (1 when they are all zero, and for log residuals). Throws Error naming
// the first sample whose value or sigma is not finite.
double intensity_scale(const Dataset& data, ResidualSpace space, int threads = 1);

// Sums over samples [begin, end) of the (robustified) residuals r_k and their rows j_k:
// jtj = sum j j^T, jtr = sum j r, rtr = sum r^2, and, when asked, meat = sum r^2 j j^T.
struct Accumulation {
  Eigen::MatrixXd jtj, meat;
  Eigen::MatrixXd curvature;  // set by the fit when a robust loss is used (robust_curvature)
  Eigen::VectorXd jtr;
  double rtr = 0.0;
};
// Models T and O with at most kMaxFixedSize free variables take the vector pass
// (fit/vector_pass.h); every other case, the general loop, accumulate_general().
void accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                Accumulation* acc);
void accumulate_general(const ResidualData& rd, const Parametrization& p, const double* y,
                        std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                        Accumulation* acc);

// One residual of visit_residuals: its sample and channel, its row (p.n() values, those
// accumulate() sums), the residual, and its derivatives with respect to the model's intensity
// (internal units) and to log cos theta_i of the measured intensity (the target I = f cos
// theta_i, and a censored sample's ceiling, scale with it). Both are times the loss's factor,
// as the row is, and 0 where a censored sample's model reaches the ceiling.
struct ResidualRow {
  std::size_t sample = 0;
  int channel = 0;
  const double* row = nullptr;
  double residual = 0.0, d_model = 0.0, d_log_cos = 0.0;
};
using ResidualVisitor = std::function<void(const ResidualRow&)>;
// Calls `visitor` with every used residual of samples [begin, end), in order (the general
// loop's rows, accumulate_general's to rounding): for sums over rows with columns appended.
void visit_residuals(const ResidualData& rd, const Parametrization& p, const double* y,
                     std::size_t begin, std::size_t end, const ResidualVisitor& visitor);

// The same over every sample, split across `threads` threads and summed.
void accumulate_all(const ResidualData& rd, const Parametrization& p, const double* y,
                    bool with_jacobian, bool with_meat, int threads, Accumulation* acc);

// The same sums split by groups of samples (group[i] in [0, groups), -1 for a sample left
// out), each over rows of k + 1 entries: the k of the solver variables, then u = f * I_model,
// the residual's derivative with respect to a scale of the model's value on that sample
// (d r / d s of r(s I_model) at s = 1: w I_model for linear residuals). The column of a
// scale held per group (fit/light_scale.h), summed in the same pass, with the same analytic
// rows as accumulate_general. Every entry of `out` has jtj, jtr and meat of size k + 1 and the
// group's rtr (zero where the group has no residual).
void accumulate_by_group(const ResidualData& rd, const Parametrization& p, const double* y,
                         const std::vector<int>& group, int groups, int threads,
                         std::vector<Accumulation>* out);

// With a robust loss rho (cost 1/2 sum rho(r^2)): the curvature H = sum psi'(r) j j^T of the
// M-estimator, psi(r) = rho'(r^2) r, psi'(r) = rho' + 2 r^2 rho'' (clamped at 0), j the row of
// the plain residual. With the meat M = sum psi(r)^2 j j^T (accumulate's, robustified), the
// estimator's covariance is H^-1 M H^-1: the robustified J^T J alone (sum rho'^2 r^2/rho j j^T)
// overstates the information that samples beyond the loss's scale carry.
Eigen::MatrixXd robust_curvature(const ResidualData& rd, const Parametrization& p, const double* y,
                                 int threads);

// The meat of the HC4 sandwich (Cribari-Neto 2004): sum r_k^2 / (1 - h_k)^d_k j_k j_k^T over
// the residuals, with h_k = j_k^T B j_k the leverage of residual k under `bread` B = (J^T J)^-1
// (k x k, zero rows for variables held out) and d_k = min(4, h_k / mean h). A high-leverage
// residual is pulled towards the fit, so its r^2 understates its noise; the exponent undoes
// that, more strongly the higher the leverage (1 - h_k is clamped at 1e-3).
Eigen::MatrixXd leverage_meat(const ResidualData& rd, const Parametrization& p, const double* y,
                              const Eigen::MatrixXd& bread, int threads);

// Model intensities of every sample and channel for full parameters x (member's lobe).
std::array<std::vector<double>, kMaxChannels> predict(const Dataset& data, FamilyMember model,
                                                      const ModelParams& params);

}  // namespace anisofit
