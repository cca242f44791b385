#include "fit/angle_offsets.h"

#include <ceres/jet.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "brdf/model.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/warning.h"
#include "fit/starts.h"

namespace anisofit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Dual = ceres::Jet<double, kAngleOffsetCount>;

// The true polar angle (degrees) of one recorded at `deg` under offset `off_deg`, and the
// azimuth turned by half a turn where it passes through the normal.
void corrected_polar(double deg, double off_deg, double* theta, double* phi) {
  if (deg < kNormalThetaDeg || deg >= 90.0) return;  // normal (no arm plane), or unusable
  double t = deg - off_deg;
  if (t < 0.0) t = -t, *phi += 180.0;
  *theta = std::min(t, 90.0);
}

// d (lobe, cos theta_i) / d offsets of sample i (corrected by `at`), and the lobe's value.
struct SampleDerivatives {
  double lobe[kAngleOffsetCount] = {}, lz[kAngleOffsetCount] = {};
};

// Direction d (unit, the corrected sample's) in dual numbers: its derivatives with respect to
// the offset of its polar angle (slot `theta_slot`) and to dphi, which turns its azimuth by
// `phi_sign` / 2, formed from d itself (no trig function: d dir / d theta = (cos theta cos phi,
// cos theta sin phi, -sin theta), d dir / d phi = (-d_y, d_x, 0)). The true polar angle is the
// recorded one less the offset, so its derivative is -d dir / d theta, turned where the
// correction took the direction through the normal; none where the polar angle is held
// (normal, or unusable: corrected_polar).
Vec3<Dual> dual_direction(const Vec3<double>& d, double recorded_deg, double corrected_phi_deg,
                          double off_deg, int theta_slot, double phi_sign) {
  Vec3<Dual> out(Dual(d.x()), Dual(d.y()), Dual(d.z()));
  const double rho = std::hypot(d.x(), d.y());
  if (!(recorded_deg < kNormalThetaDeg || recorded_deg >= 90.0)) {
    Vec3<double> dtheta;
    if (rho > 1e-12) {
      dtheta = {d.z() * d.x() / rho, d.z() * d.y() / rho, -rho};
    } else {  // at the normal: along the arm's azimuth
      const double phi = corrected_phi_deg * kDegToRad;
      dtheta = {std::cos(phi), std::sin(phi), 0.0};
    }
    const double sign = recorded_deg - off_deg < 0.0 ? 1.0 : -1.0;
    for (int a = 0; a < 3; ++a) out[a].v[theta_slot] = sign * dtheta[a];
  }
  out[0].v[2] = -0.5 * phi_sign * d.y(), out[1].v[2] = 0.5 * phi_sign * d.x();
  return out;
}

SampleDerivatives sample_derivatives(const Dataset& recorded, const Dataset& corrected,
                                     std::size_t i, const std::array<double, kAngleOffsetCount>& at,
                                     const Parametrization& p, const double* x) {
  const Vec3<Dual> l = dual_direction(corrected.light(i), recorded.theta_i[i], corrected.phi_i[i],
                                      at[0] * kRadToDeg, 0, 1.0);
  const Vec3<Dual> v = dual_direction(corrected.view(i), recorded.theta_o[i], corrected.phi_o[i],
                                      at[1] * kRadToDeg, 1, -1.0);
  SampleDerivatives out;
  const bool lit = l.z().a > 0.0;  // diffuse_cosine's derivative is 0 below the horizon
  for (int j = 0; j < kAngleOffsetCount; ++j) out.lz[j] = lit ? l.z().v[j] : 0.0;
  if (p.mode != ShapeMode::kNone) {
    const Vec3<Dual> h = half_vector(l, v);
    const Dual lobe =
        lobe_value<Dual>(p.lobe, l, v, h, Dual(x[kIndexS1]), Dual(x[kIndexS2]), Dual(x[kIndexS3]),
                         Dual(std::cos(x[kIndexPsi])), Dual(std::sin(x[kIndexPsi])));
    for (int j = 0; j < kAngleOffsetCount; ++j) out.lobe[j] = lobe.v[j];
  }
  return out;
}

OffsetSums zero_sums(int size) {
  return {Eigen::MatrixXd::Zero(size, size), Eigen::MatrixXd::Zero(size, size),
          Eigen::VectorXd::Zero(size)};
}

// Whether column `candidate` keeps more than kAngleOffsetIdentified of its size with the
// `fitted` columns projected out (its Schur complement against theirs).
bool identified(const Eigen::MatrixXd& jtj, const std::vector<int>& fitted, int candidate) {
  const double own = jtj(candidate, candidate);
  if (!(own > 0.0) || !std::isfinite(own)) return false;
  if (fitted.empty()) return true;
  const Eigen::MatrixXd a = jtj(fitted, fitted);
  const Eigen::VectorXd b = jtj(fitted, std::vector<int>{candidate});
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  if (ldlt.info() != Eigen::Success) return false;
  const double projected = own - b.dot(ldlt.solve(b));
  return projected > kAngleOffsetIdentified * own;
}

}  // namespace

Dataset with_angle_offsets(const Dataset& data, const std::array<double, kAngleOffsetCount>& at) {
  Dataset out = data;
  const double dti = at[0] * kRadToDeg, dto = at[1] * kRadToDeg, half = 0.5 * at[2] * kRadToDeg;
  for (std::size_t i = 0; i < out.size(); ++i) {
    double ti = data.theta_i[i], pi = data.phi_i[i] + half;
    double to = data.theta_o[i], po = data.phi_o[i] - half;
    corrected_polar(data.theta_i[i], dti, &ti, &pi);
    corrected_polar(data.theta_o[i], dto, &to, &po);
    const Vec3<double> l = direction_from_degrees(ti, pi), v = direction_from_degrees(to, po);
    const Vec3<double> h = half_vector(l, v);
    out.theta_i[i] = ti, out.phi_i[i] = pi, out.theta_o[i] = to, out.phi_o[i] = po;
    out.lx[i] = l.x(), out.ly[i] = l.y(), out.lz[i] = l.z();
    out.vx[i] = v.x(), out.vy[i] = v.y(), out.vz[i] = v.z();
    out.hx[i] = h.x(), out.hy[i] = h.y(), out.hz[i] = h.z();
  }
  return out;
}

namespace {

// Calls add(z, r) for every used residual of samples [begin, end) with its row z = [the fit's
// row, the offsets' columns].
template <class Add>
void offset_rows(const Dataset& recorded, const std::array<double, kAngleOffsetCount>& at,
                 const ResidualData& rd, const Parametrization& p, const std::vector<double>& y,
                 const double* x, std::size_t begin, std::size_t end, Add&& add) {
  const int k = p.n();
  const Dataset& data = *rd.data;
  const int channels = rd.channels;
  Eigen::VectorXd z(k + kAngleOffsetCount);
  std::size_t cached = std::numeric_limits<std::size_t>::max();
  SampleDerivatives d;
  visit_residuals(rd, p, y.data(), begin, end, [&](const ResidualRow& row) {
    const std::size_t i = row.sample;
    if (i != cached) d = sample_derivatives(recorded, data, i, at, p, x), cached = i;
    const int c = row.channel;
    const double ks = p.mode != ShapeMode::kNone ? x[index_ks(channels, c)] : 0.0;
    const double kd = x[index_kd(channels, c)];
    for (int j = 0; j < k; ++j) z[j] = row.row[j];
    for (int j = 0; j < kAngleOffsetCount; ++j) {
      z[k + j] =
          row.d_model * (ks * d.lobe[j] + kd * d.lz[j]) + row.d_log_cos * d.lz[j] / data.lz[i];
    }
    add(z, row.residual);
  });
}

}  // namespace

OffsetSums angle_offset_sums(const Dataset& recorded,
                             const std::array<double, kAngleOffsetCount>& at,
                             const ResidualData& rd, const Parametrization& p,
                             const std::vector<double>& y, int threads) {
  const int size = p.n() + kAngleOffsetCount;
  double x[num_full_params(kMaxChannels)];
  p.to_full(y.data(), x);
  const std::size_t n = rd.data->size();
  std::vector<OffsetSums> parts(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    OffsetSums s = zero_sums(size);
    // Rows buffered and added a block at a time (rank-k updates, as the fit's general sums).
    constexpr int kBlock = 256;
    Eigen::MatrixXd rows(size, kBlock), scaled(size, kBlock);
    Eigen::VectorXd res(kBlock);
    int filled = 0;
    auto flush = [&] {
      if (filled == 0) return;
      const auto zb = rows.leftCols(filled);
      const auto rb = res.head(filled);
      s.jtj.selfadjointView<Eigen::Lower>().rankUpdate(zb);
      s.jtr.noalias() += zb * rb;
      scaled.leftCols(filled).noalias() = zb * rb.asDiagonal();
      s.meat.selfadjointView<Eigen::Lower>().rankUpdate(scaled.leftCols(filled));
      filled = 0;
    };
    offset_rows(recorded, at, rd, p, y, x, begin, end, [&](const Eigen::VectorXd& z, double r) {
      rows.col(filled) = z;
      res[filled] = r;
      if (++filled == kBlock) flush();
    });
    flush();
    parts[part] = std::move(s);
  });
  OffsetSums out = zero_sums(size);
  for (const OffsetSums& s : parts) {  // in part order: the same whatever the threads
    out.jtj += s.jtj, out.meat += s.meat, out.jtr += s.jtr;
  }
  out.jtj.triangularView<Eigen::StrictlyUpper>() = out.jtj.transpose();
  out.meat.triangularView<Eigen::StrictlyUpper>() = out.meat.transpose();
  return out;
}

OffsetSums angle_offset_test_sums(const Dataset& recorded,
                                  const std::array<double, kAngleOffsetCount>& at,
                                  const ResidualData& rd, const Parametrization& p,
                                  const std::vector<double>& y, int threads,
                                  std::size_t* n_residuals) {
  if (rd.data->size() <= kAngleTestSubsample) {
    *n_residuals = rd.n_used;
    return angle_offset_sums(recorded, at, rd, p, y, threads);
  }
  // The subsample's own residual data: the same targets, weights, scale, loss and censoring.
  const std::vector<std::size_t> rows = subsample_indices(rd.data->size(), kAngleTestSubsample);
  const Dataset sub = rd.data->subset(rows), sub_recorded = recorded.subset(rows);
  ResidualData sub_rd =
      make_residual_data(sub, p.model, rd.space, rd.loss, nullptr, rd.intensity_scale, threads);
  sub_rd.censor = rd.censor;
  *n_residuals = sub_rd.n_used;
  return angle_offset_sums(sub_recorded, at, sub_rd, p, y, threads);
}

AngleOffsetTest angle_offset_test(const OffsetSums& sums, const Parametrization& p,
                                  const std::vector<double>& y, std::size_t n_residuals,
                                  const std::vector<int>& offsets, const AngleOffsets& angles) {
  AngleOffsetTest out;
  out.se_deg.fill(kNaN);
  const int k = p.n();
  std::vector<int> fitted = inside_bounds(p, y);
  for (int j = 0; j < kAngleOffsetCount; ++j) {
    if (angles.free[j]) fitted.push_back(k + j);  // fitted already: a regressor, not tested
  }
  // The offsets the samples determine, each given those kept before it.
  std::vector<int> tested, with = fitted;
  for (const int j : offsets) {
    if (angles.free[j] || !identified(sums.jtj, with, k + j)) continue;
    out.tested.push_back(j);
    tested.push_back(k + j);
    with.push_back(k + j);
  }
  if (tested.empty()) return out;
  out.score = score_test(sums.jtj, sums.jtr, sums.meat, fitted, tested, n_residuals);
  for (std::size_t t = 0; t < tested.size(); ++t) {
    out.deg[out.tested[t]] = out.score.step[t] * kRadToDeg;
    out.se_deg[out.tested[t]] = out.score.step_se[t] * kRadToDeg;
  }
  // The first-order shift of the fitted variables when the offsets take their step, against
  // the variables' own HC1 sandwich errors.
  const Eigen::MatrixXd a = sums.jtj(fitted, fitted);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
  if (ldlt.info() != Eigen::Success || fitted.empty()) return out;
  const Eigen::VectorXd shift = -ldlt.solve(sums.jtj(fitted, tested) * out.score.step);
  const Eigen::MatrixXd a_inv = ldlt.solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()));
  const std::size_t used = fitted.size() + tested.size();
  const double hc1 = n_residuals > used ? static_cast<double>(n_residuals) /
                                              static_cast<double>(n_residuals - used)
                                        : kNaN;
  const Eigen::VectorXd se =
      (hc1 * a_inv * sums.meat(fitted, fitted) * a_inv).diagonal().cwiseSqrt();
  for (std::size_t f = 0; f < fitted.size(); ++f) {
    if (fitted[f] >= k || !(se[f] > 0.0)) continue;  // a freed offset is not the model's
    const double b = std::fabs(shift[f]) / se[f];
    if (b > out.bias) out.bias = b, out.biased = fitted[f];
  }
  return out;
}

void angle_offset_warning(const AngleOffsetTest& test, const Parametrization& p,
                          FitResult* result) {
  if (test.tested.empty() || !(test.score.p_value < kAngleOffsetAlpha) ||
      !(test.bias >= kAngleOffsetMaterial) || test.biased < 0) {
    return;
  }
  Warning w(WarningCode::kAngleOffset);
  std::vector<std::string> tested, suggested;
  for (const int j : test.tested) {
    const std::string key(angle_offset_key(j));
    tested.emplace_back(angle_offset_name(j));
    w.set(key + "_deg", test.deg[j]);
    w.set(key + "_se_deg", test.se_deg[j]);
    // Suggested: the offsets estimated beyond three of their errors (all, if none alone is).
    if (std::fabs(test.deg[j]) > 3.0 * test.se_deg[j]) suggested.emplace_back(angle_offset_name(j));
  }
  if (suggested.empty()) suggested = tested;
  w.set("tested", tested);
  w.set("suggested", suggested);
  w.set("statistic", test.score.statistic);
  w.set("p_value", test.score.p_value);
  w.set("threshold", kAngleOffsetAlpha);
  w.set("parameter", p.names[test.biased]);
  w.set("bias", test.bias);
  result->warnings.push_back(std::move(w));
}

Eigen::MatrixXd angle_offset_leverage_meat(const Dataset& recorded,
                                           const std::array<double, kAngleOffsetCount>& at,
                                           const ResidualData& rd, const Parametrization& p,
                                           const std::vector<double>& y,
                                           const Eigen::MatrixXd& bread, int threads) {
  const int size = p.n() + kAngleOffsetCount;
  double x[num_full_params(kMaxChannels)];
  p.to_full(y.data(), x);
  const std::size_t n = rd.data->size();
  // The mean leverage: the trace of bread times the information, the number of columns the
  // bread inverts.
  int columns = 0;
  for (int j = 0; j < size; ++j) columns += bread(j, j) != 0.0;
  const double mean = static_cast<double>(columns) / std::max<std::size_t>(rd.n_used, 1);
  std::vector<Eigen::MatrixXd> parts(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(size, size);
    Eigen::VectorXd bz(size);
    offset_rows(recorded, at, rd, p, y, x, begin, end, [&](const Eigen::VectorXd& z, double r) {
      bz.noalias() = bread * z;
      const double h = z.dot(bz);
      const double one_minus = std::max(1.0 - h, 1e-3);  // as leverage_meat clamps it
      const double delta = std::min(4.0, h / mean);
      meat.selfadjointView<Eigen::Lower>().rankUpdate(z, r * r / std::pow(one_minus, delta));
    });
    parts[part] = std::move(meat);
  });
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(size, size);
  for (const Eigen::MatrixXd& m : parts) out += m;
  out.triangularView<Eigen::StrictlyUpper>() = out.transpose();
  return out;
}

void angle_offset_errors(const OffsetSums& sums, const ProfiledOffsets& profiled,
                         const Eigen::MatrixXd& joint_meat, double meat_factor, FitResult* result) {
  if (profiled.offsets.empty()) return;
  const Eigen::MatrixXd bread = profiled.joint_bread(sums);
  const Eigen::MatrixXd cov =
      joint_meat.size() == 0 ? bread : Eigen::MatrixXd(meat_factor * bread * joint_meat * bread);
  const int k = static_cast<int>(profiled.bc.rows());
  for (const int o : profiled.offsets) {
    const double v = cov(o, o);
    result->angle_offsets.se_deg[o - k] = v >= 0.0 ? std::sqrt(v) * kRadToDeg : kNaN;
  }
}

Eigen::MatrixXd ProfiledOffsets::profile(const Eigen::MatrixXd& joint_meat) const {
  const int k = static_cast<int>(bc.rows()), m = static_cast<int>(offsets.size());
  std::vector<int> all(k);
  for (int j = 0; j < k; ++j) all[j] = j;
  all.insert(all.end(), offsets.begin(), offsets.end());
  Eigen::MatrixXd l(k, k + m);
  l << Eigen::MatrixXd::Identity(k, k), -bc;
  return l * joint_meat(all, all) * l.transpose();
}

Eigen::MatrixXd ProfiledOffsets::joint_bread(const OffsetSums& sums) const {
  std::vector<int> all = inside;
  all.insert(all.end(), offsets.begin(), offsets.end());
  const Eigen::MatrixXd j = sums.jtj(all, all);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(j);
  const Eigen::MatrixXd inverse = ldlt.solve(Eigen::MatrixXd::Identity(j.rows(), j.cols()));
  const int size = static_cast<int>(sums.jtj.rows());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(size, size);
  for (std::size_t a = 0; a < all.size(); ++a) {
    for (std::size_t b = 0; b < all.size(); ++b) out(all[a], all[b]) = inverse(a, b);
  }
  return out;
}

ProfiledOffsets profile_angle_offsets(const OffsetSums& sums, const Parametrization& p,
                                      const std::vector<double>& y, std::size_t n_residuals,
                                      const AngleOffsets& angles, Accumulation* acc,
                                      FitResult* result) {
  const int k = p.n();
  ProfiledOffsets prof;
  const std::vector<int> fitted = inside_bounds(p, y);
  prof.inside = fitted;
  std::vector<int>& offsets = prof.offsets;
  std::vector<int> with = fitted;
  AngleOffsetFit& out = result->angle_offsets;
  for (int j = 0; j < kAngleOffsetCount; ++j) {
    out.free[j] = angles.free[j];
    out.deg[j] = angles.at[j] * kRadToDeg;
    if (!angles.free[j]) continue;
    if (!identified(sums.jtj, with, k + j)) {
      throw Error("--free " + std::string(angle_offset_name(j)) +
                  ": the samples do not determine this offset (the model's intensities do not "
                  "change with it, or change as the other free parameters' do); hold it");
    }
    offsets.push_back(k + j);
    with.push_back(k + j);
  }
  if (offsets.empty()) return prof;
  const ScoreTest st = score_test(sums.jtj, sums.jtr, sums.meat, fitted, offsets, n_residuals);
  for (std::size_t t = 0; t < offsets.size(); ++t) {
    const int j = offsets[t] - k;
    out.step_deg[j] = st.step[t] * kRadToDeg;
    out.se_deg[j] = out.step_se_deg[j] = st.step_se[t] * kRadToDeg;
  }
  // The model's estimating equations with the offsets profiled out, over every variable.
  std::vector<int> model(k);
  for (int j = 0; j < k; ++j) model[j] = j;
  const Eigen::MatrixXd b = sums.jtj(model, offsets);
  const Eigen::MatrixXd c = sums.jtj(offsets, offsets);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(c);
  prof.bc = ldlt.solve(b.transpose()).transpose();  // B C^-1
  acc->jtj = sums.jtj(model, model) - prof.bc * b.transpose();
  acc->meat = prof.profile(sums.meat);
  return prof;
}

}  // namespace anisofit
