#include "fit/problem.h"

#include <ceres/loss_function.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "brdf/params.h"
#include "core/check.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/parallel.h"
#include "fit/sums.h"
#include "fit/vector_pass.h"

namespace anisofit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRowsPerBlock = 256;

}  // namespace

Parametrization::Parametrization(FamilyMember m, int ch, const FitOptions& options, double psi0)
    : model(m), lobe(member_lobe(m)), channels(ch), gauge(options.gauge), fixed_psi(psi0) {
  const bool paper = options.paper_domain;
  auto add = [&](const std::string& name, double lo, double hi) {
    names.push_back(name);
    lower.push_back(lo);
    upper.push_back(hi);
    return n() - 1;
  };
  const std::string s1(shape_param_name(lobe, 0)), s2(shape_param_name(lobe, 1)),
      s3(shape_param_name(lobe, 2));
  const double ratio_hi = paper ? 1.0 : kInf;
  switch (m) {
    case FamilyMember::kLambert:
      mode = ShapeMode::kNone;
      break;
    case FamilyMember::kTakagiIso:
      mode = ShapeMode::kIso;
      i_r1 = add(shape_ratio_name(lobe, 0), kRatioLowerBound, ratio_hi);
      break;
    case FamilyMember::kTakagi:
      if (options.free_psi || !paper) {
        mode = ShapeMode::kRatios;
        i_r1 = add(shape_ratio_name(lobe, 0), kRatioLowerBound, ratio_hi);
        i_r2 = add(shape_ratio_name(lobe, 1), kRatioLowerBound, ratio_hi);
      } else {
        mode = ShapeMode::kOrdered;
        i_r1 = add(shape_ratio_name(lobe, 1), kRatioLowerBound, 1.0);
        i_r2 = add(shape_ratio_name(lobe, 0, 1), kRatioLowerBound, 1.0);
      }
      break;
    case FamilyMember::kOhira:
      mode = ShapeMode::kRatios;
      i_r1 = add(shape_ratio_name(lobe, 0), kRatioLowerBound, ratio_hi);
      i_r2 = add(shape_ratio_name(lobe, 1), kRatioLowerBound, ratio_hi);
      break;
  }
  if (mode != ShapeMode::kNone && gauge.kind == Gauge::Kind::kSpecular) {
    i_scale = add(s3, 1e-12, kInf);
  }
  if (options.free_psi && (m == FamilyMember::kTakagi || m == FamilyMember::kOhira)) {
    i_psi = add("psi", -kInf, kInf);
  }
  const std::array<std::string, 3> suffix = {"[0]", "[1]", "[2]"};
  for (int c = 0; c < channels; ++c) {
    if (mode == ShapeMode::kNone) continue;
    if (c == 0 && gauge.kind == Gauge::Kind::kSpecular) continue;
    i_ks[c] = add("ks" + (channels > 1 ? suffix[c] : ""), 0.0, kInf);
  }
  for (int c = 0; c < channels; ++c)
    i_kd[c] = add("kd" + (channels > 1 ? suffix[c] : ""), 0.0, kInf);
  if (options.free_ka) {
    for (int c = 0; c < channels; ++c)
      i_ka[c] = add("ka" + (channels > 1 ? suffix[c] : ""), -kInf, kInf);
  }
  if (n() > kMaxSolverVariables) throw std::logic_error("more solver variables than a row holds");
}

std::vector<int> bound_sides(const Parametrization& p, const std::vector<double>& y) {
  std::vector<int> side(p.n(), 0);
  for (int j = 0; j < p.n(); ++j) {
    const double tol = kAtBoundTolerance * std::max(1.0, std::fabs(y[j]));
    if (std::isfinite(p.upper[j]) && p.upper[j] - y[j] <= tol) side[j] = 1;
    if (std::isfinite(p.lower[j]) && y[j] - p.lower[j] <= tol) side[j] = -1;
  }
  return side;
}

std::vector<int> inside_bounds(const Parametrization& p, const std::vector<double>& y) {
  const std::vector<int> side = bound_sides(p, y);
  std::vector<int> out;
  for (int j = 0; j < p.n(); ++j) {
    if (side[j] == 0) out.push_back(j);
  }
  return out;
}

void Parametrization::to_full(const double* y, double* x) const {
  const double scale = i_scale >= 0 ? y[i_scale] : gauge.value;
  switch (mode) {
    case ShapeMode::kNone:
      x[0] = x[1] = x[2] = 1.0;
      break;
    case ShapeMode::kIso:
      x[0] = x[1] = scale * y[i_r1], x[2] = scale;
      break;
    case ShapeMode::kOrdered:
      x[1] = scale * y[i_r1], x[0] = scale * y[i_r1] * y[i_r2], x[2] = scale;
      break;
    case ShapeMode::kRatios:
      x[0] = scale * y[i_r1], x[1] = scale * y[i_r2], x[2] = scale;
      break;
  }
  x[kIndexPsi] = i_psi >= 0 ? y[i_psi] : fixed_psi;
  for (int c = 0; c < channels; ++c) {
    double ks = 0.0;
    if (i_ks[c] >= 0)
      ks = y[i_ks[c]];
    else if (mode != ShapeMode::kNone)
      ks = gauge.value;  // held by the ks gauge
    x[index_ks(channels, c)] = ks;
    x[index_kd(channels, c)] = y[i_kd[c]];
    x[index_ka(channels, c)] = i_ka[c] >= 0 ? y[i_ka[c]] : 0.0;
  }
}

void Parametrization::shape_jacobian(const double* y, double* g) const {
  const int k = n();
  std::fill(g, g + 4 * k, 0.0);
  const double scale = i_scale >= 0 ? y[i_scale] : gauge.value;
  switch (mode) {
    case ShapeMode::kNone:
      break;
    case ShapeMode::kIso:
      g[0 * k + i_r1] = scale, g[1 * k + i_r1] = scale;
      if (i_scale >= 0) g[0 * k + i_scale] = g[1 * k + i_scale] = y[i_r1], g[2 * k + i_scale] = 1.0;
      break;
    case ShapeMode::kOrdered:
      g[1 * k + i_r1] = scale;
      g[0 * k + i_r1] = scale * y[i_r2];
      g[0 * k + i_r2] = scale * y[i_r1];
      if (i_scale >= 0) {
        g[0 * k + i_scale] = y[i_r1] * y[i_r2], g[1 * k + i_scale] = y[i_r1];
        g[2 * k + i_scale] = 1.0;
      }
      break;
    case ShapeMode::kRatios:
      g[0 * k + i_r1] = scale, g[1 * k + i_r2] = scale;
      if (i_scale >= 0) {
        g[0 * k + i_scale] = y[i_r1], g[1 * k + i_scale] = y[i_r2], g[2 * k + i_scale] = 1.0;
      }
      break;
  }
  if (i_psi >= 0) g[3 * k + i_psi] = 1.0;
}

Eigen::MatrixXd Parametrization::full_jacobian(const double* y) const {
  const int k = n();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(num_full_params(channels), k);
  std::vector<double> g(4 * k);
  shape_jacobian(y, g.data());
  for (int r = 0; r < 4; ++r) {
    for (int j = 0; j < k; ++j) d(r, j) = g[r * k + j];
  }
  for (int c = 0; c < channels; ++c) {
    if (i_ks[c] >= 0) d(index_ks(channels, c), i_ks[c]) = 1.0;
    d(index_kd(channels, c), i_kd[c]) = 1.0;
    if (i_ka[c] >= 0) d(index_ka(channels, c), i_ka[c]) = 1.0;
  }
  return d;
}

std::vector<double> Parametrization::from_full(const double* x) const {
  std::vector<double> y(n(), 0.0);
  const double scale = i_scale >= 0 ? x[2] : gauge.value;
  switch (mode) {
    case ShapeMode::kNone:
      break;
    case ShapeMode::kIso:
      y[i_r1] = 0.5 * (x[0] + x[1]) / scale;
      break;
    case ShapeMode::kOrdered:
      y[i_r1] = x[1] / scale, y[i_r2] = x[0] / x[1];
      break;
    case ShapeMode::kRatios:
      y[i_r1] = x[0] / scale, y[i_r2] = x[1] / scale;
      break;
  }
  if (i_scale >= 0) y[i_scale] = x[2];
  if (i_psi >= 0) y[i_psi] = x[kIndexPsi];
  for (int c = 0; c < channels; ++c) {
    if (i_ks[c] >= 0) y[i_ks[c]] = x[index_ks(channels, c)];
    y[i_kd[c]] = x[index_kd(channels, c)];
    if (i_ka[c] >= 0) y[i_ka[c]] = x[index_ka(channels, c)];
  }
  for (int j = 0; j < n(); ++j) y[j] = std::clamp(y[j], lower[j], upper[j]);
  return y;
}

namespace {

std::string sample_name(const Dataset& data, std::size_t i) {
  return data.source + ": sample " + std::to_string(i + 1);
}

}  // namespace

namespace {

// The first sample whose value or sigma is not finite (or not positive): throws naming it.
void require_finite_samples(const Dataset& data, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    if (!data.usable(i)) continue;
    for (int c = 0; c < data.channels; ++c) {
      if (!std::isfinite(data.intensity(i, c))) {
        throw Error(sample_name(data, i) + " has a value that is not finite (" +
                    format_sig(data.brdf[c][i]) + ")");
      }
      if (data.has_sigma && !(std::isfinite(data.sigma[c][i]) && data.sigma[c][i] > 0.0)) {
        throw Error(sample_name(data, i) + " has a sigma that is not a finite positive number (" +
                    format_sig(data.sigma[c][i]) + ")");
      }
    }
  }
}

}  // namespace

double intensity_scale(const Dataset& data, ResidualSpace space, int threads) {
  const std::size_t n_samples = data.size();
  const int parts = range_parts(n_samples);
  std::vector<double> largest_of(parts, 0.0);
  std::vector<char> bad(parts, 0);
  parallel_ranges(n_samples, threads, [&](int part, std::size_t begin, std::size_t end) {
    double largest = 0.0;
    bool failed = false;
    for (std::size_t i = begin; i < end; ++i) {
      if (!data.usable(i)) continue;
      for (int c = 0; c < data.channels; ++c) {
        const double v = data.intensity(i, c);
        const bool sigma_ok =
            !data.has_sigma || (std::isfinite(data.sigma[c][i]) && data.sigma[c][i] > 0.0);
        if (!std::isfinite(v) || !sigma_ok) failed = true;
        largest = std::max(largest, std::fabs(v));
      }
    }
    largest_of[part] = largest, bad[part] = failed;
  });
  for (int part = 0; part < parts; ++part) {
    if (bad[part]) {
      require_finite_samples(data, part * kRangePart, std::min(n_samples, (part + 1) * kRangePart));
    }
  }
  double largest = 0.0;
  for (double v : largest_of) largest = std::max(largest, v);
  if (space == ResidualSpace::kLog || !(largest > 0.0)) return 1.0;
  // Root mean square, summed relative to the largest value so that it cannot overflow.
  std::vector<double> sum_of(parts, 0.0);
  std::vector<std::size_t> count_of(parts, 0);
  parallel_ranges(n_samples, threads, [&](int part, std::size_t begin, std::size_t end) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = begin; i < end; ++i) {
      if (!data.usable(i)) continue;
      for (int c = 0; c < data.channels; ++c, ++n) {
        const double r = data.intensity(i, c) / largest;
        sum += r * r;
      }
    }
    sum_of[part] = sum, count_of[part] = n;
  });
  double sum = 0.0;
  std::size_t n = 0;
  for (int part = 0; part < parts; ++part) sum += sum_of[part], n += count_of[part];
  return largest * std::sqrt(sum / static_cast<double>(std::max<std::size_t>(n, 1)));
}

ResidualData make_residual_data(const Dataset& data, FamilyMember model, ResidualSpace space,
                                const ceres::LossFunction* loss, std::size_t* excluded,
                                double scale, int threads) {
  ResidualData rd;
  rd.data = &data;
  rd.channels = data.channels;
  rd.has_lobe = member_has_lobe(model);
  rd.lobe = member_lobe(model);
  rd.space = space;
  rd.loss = loss;
  rd.intensity_scale = space == ResidualSpace::kLinear ? scale : 1.0;
  const double f = rd.intensity_scale;
  const std::size_t n = data.size();
  rd.inv_intensity_scale = 1.0 / f;
  // Direct where 1/F is a normal number (F itself of a normal size), so that I * (1/F) is
  // I / F to rounding.
  rd.direct = space == ResidualSpace::kLinear && !data.has_sigma &&
              std::isnormal(rd.inv_intensity_scale) && std::isnormal(f);
  auto storage = std::make_shared<std::array<std::vector<double>, 2 * kMaxChannels>>();
  const std::string what =
      "the residual targets and weights of " + std::to_string(n) + " samples (" +
      byte_size_text(2.0 * data.channels * static_cast<double>(n) * sizeof(double)) + " in all)";
  for (int c = 0; c < data.channels && !rd.direct; ++c) {
    resize_huge((*storage)[c], n, what);
    resize_huge((*storage)[kMaxChannels + c], n, what);
    rd.target[c] = (*storage)[c];
    rd.weight[c] = (*storage)[kMaxChannels + c];
  }
  const int parts = range_parts(n);
  // Per part: the samples left out, the residuals used, the sum of squares that guards
  // against overflow, and whether a sample failed (found again in order, below).
  std::vector<std::size_t> skipped_of(parts, 0), used_of(parts, 0), heaviest_of(parts, 0);
  std::vector<int> heaviest_channel_of(parts, 0);
  std::vector<double> squares_of(parts, 0.0), largest_of(parts, 0.0);
  std::vector<char> bad(parts, 0);
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    // Counted here and stored once (the parts' counters share cache lines).
    double sum_squares = 0.0;  // of weight * (|target| + 1): the residuals' size near a start
    double largest = 0.0;      // the largest of those sizes, at sample `heaviest`
    std::size_t skipped = 0, used = 0, heaviest = 0;
    int heaviest_channel = 0;
    bool failed = false;
    for (int c = 0; c < data.channels; ++c) {
      double* target = rd.direct ? nullptr : (*storage)[c].data();
      double* weight = rd.direct ? nullptr : (*storage)[kMaxChannels + c].data();
      for (std::size_t i = begin; i < end; ++i) {
        if (!data.usable(i)) {
          if (!rd.direct) target[i] = 0.0, weight[i] = 0.0;
          if (c == 0) ++skipped;
          continue;
        }
        const double intensity = data.intensity(i, c);
        const double sigma = data.has_sigma ? data.sigma_intensity(i, c) : 1.0;
        double t, w;
        if (rd.direct) {
          t = rd.target_at(c, i), w = 1.0;
        } else if (space == ResidualSpace::kLinear) {
          t = intensity / f;
          w = data.has_sigma ? f / sigma : 1.0;
        } else {
          if (!(intensity > -1.0)) failed = true;
          t = std::log1p(intensity);
          w = data.has_sigma ? (1.0 + intensity) / sigma : 1.0;
        }
        if (!rd.direct) target[i] = t, weight[i] = w;
        const double size = w * (std::fabs(t) + 1.0);
        sum_squares += size * size;
        if (size > largest) largest = size, heaviest = i, heaviest_channel = c;
        if (!std::isfinite(t)) failed = true;
        ++used;
      }
    }
    if (!std::isfinite(sum_squares)) failed = true;
    squares_of[part] = sum_squares;
    largest_of[part] = largest, heaviest_of[part] = heaviest;
    heaviest_channel_of[part] = heaviest_channel;
    skipped_of[part] = skipped, used_of[part] = used, bad[part] = failed;
  });
  double sum_squares = 0.0, largest = 0.0;
  std::size_t heaviest = 0;
  int channel = 0;  // of the heaviest
  bool failed = false;
  for (int part = 0; part < parts; ++part) {
    sum_squares += squares_of[part];
    failed = failed || bad[part] || !std::isfinite(sum_squares);
    rd.n_used += used_of[part];
    if (largest_of[part] > largest) {
      largest = largest_of[part], heaviest = heaviest_of[part];
      channel = heaviest_channel_of[part];
    }
  }
  // The other way: sigmas so large against every value that even the heaviest weighted
  // residual's square is below the normal doubles. J^T J then underflows to (nearly) zero and
  // the fit would see no data at all.
  if (!failed && rd.n_used > 0 && !(largest * largest >= std::numeric_limits<double>::min())) {
    throw Error("the sigmas are too large for the values: even at the sample that weighs most, " +
                sample_name(data, heaviest) + " (brdf " + format_sig(data.brdf[channel][heaviest]) +
                ", sigma " + format_sig(data.sigma[channel][heaviest]) +
                "), the weighted residual's square underflows a double, so the fit would see no "
                "data; check the file's sigma (its unit)");
  }
  if (failed) {
    // Find the sample that fails first, in file order, and say why.
    double running = 0.0;
    for (int c = 0; c < data.channels; ++c) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!data.usable(i)) continue;
        const double intensity = data.intensity(i, c);
        if (space == ResidualSpace::kLog && !(intensity > -1.0)) {
          throw Error(sample_name(data, i) +
                      " has intensity <= -1, where the log residual log(1 + I) is undefined; "
                      "use --residual linear");
        }
        const double size = rd.weight_at(c, i) * (std::fabs(rd.target_at(c, i)) + 1.0);
        running += size * size;
        if (!std::isfinite(rd.target_at(c, i)) || !std::isfinite(running)) {
          throw Error(sample_name(data, i) + " (brdf " + format_sig(data.brdf[c][i]) +
                      (data.has_sigma ? ", sigma " + format_sig(data.sigma[c][i]) : "") +
                      ") makes the weighted residuals overflow: " +
                      (data.has_sigma ? "its sigma is too small for its value and the others'"
                                      : "its value is too far from the others'") +
                      "; check the file");
        }
      }
    }
  }
  rd.storage = std::move(storage);
  if (excluded != nullptr) {
    std::size_t skipped = 0;
    for (std::size_t v : skipped_of) skipped += v;
    *excluded = skipped;
  }
  return rd;
}

namespace {

// Where accumulate() puts each row j and residual r: J^T J (lower triangle), J^T r and the
// meat sum r^2 j j^T.
//   FixedSums<K, kMeat>: K known at compile time (every member up to 10 free parameters):
//     plain sums the compiler unrolls (TriangleSums, fit/sums.h, as the vector pass's).
//   DynamicSums: any K, rows buffered and added as a block (rank-k updates).
template <int K, bool kMeat>
struct FixedSums {
  double buffer[K];
  TriangleSums<double, K, kMeat> sums;

  FixedSums(int, bool) {}
  double* row() { return buffer; }
  void commit(double r) { sums.add(buffer, r); }
  void finish(Accumulation* acc) const {
    store_sums(K, sums.jtj, sums.jtr, kMeat ? sums.meat : nullptr, acc);
  }
};

struct DynamicSums {
  int k;
  bool with_meat;
  Eigen::MatrixXd rows, scaled, jtj, meat;
  Eigen::VectorXd res, jtr;
  int filled = 0;

  DynamicSums(int k_in, bool meat_in)
      : k(k_in),
        with_meat(meat_in),
        rows(k_in, kRowsPerBlock),
        jtj(Eigen::MatrixXd::Zero(k_in, k_in)),
        res(kRowsPerBlock),
        jtr(Eigen::VectorXd::Zero(k_in)) {
    if (with_meat) scaled.resize(k, kRowsPerBlock), meat = Eigen::MatrixXd::Zero(k, k);
  }
  double* row() { return rows.col(filled).data(); }
  void commit(double r) {
    res[filled] = r;
    if (++filled == kRowsPerBlock) flush();
  }
  void flush() {
    if (filled == 0) return;
    const auto jb = rows.leftCols(filled);
    const auto rb = res.head(filled);
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(jb);
    jtr.noalias() += jb * rb;
    if (with_meat) {
      scaled.leftCols(filled).noalias() = jb * rb.asDiagonal();
      meat.selfadjointView<Eigen::Lower>().rankUpdate(scaled.leftCols(filled));
    }
    filled = 0;
  }
  void finish(Accumulation* acc) {
    flush();
    jtj.triangularView<Eigen::StrictlyUpper>() = jtj.transpose();
    acc->jtj = jtj;
    acc->jtr = jtr;
    if (with_meat) {
      meat.triangularView<Eigen::StrictlyUpper>() = meat.transpose();
      acc->meat = meat;
    }
  }
};

// The HC4 meat: each row weighted by r^2 / (1 - h)^min(4, h / mean h), h its leverage under
// the bread; 1 - h is kept at kMinOneMinusLeverage or more (a sample of leverage 1 would
// otherwise weigh infinitely).
constexpr double kMinOneMinusLeverage = 1e-3;
struct LeverageSums {
  const Eigen::MatrixXd* bread;
  double mean_leverage = 1.0;
  Eigen::VectorXd buffer, bread_row;  // bread_row: B j, kept to allocate nothing a residual
  Eigen::MatrixXd meat;

  LeverageSums(int k, const Eigen::MatrixXd* b)
      : bread(b),
        buffer(Eigen::VectorXd::Zero(k)),
        bread_row(k),
        meat(Eigen::MatrixXd::Zero(k, k)) {}
  double* row() { return buffer.data(); }
  void commit(double r) {
    bread_row.noalias() = *bread * buffer;
    const double h = buffer.dot(bread_row);
    const double one_minus = std::max(1.0 - h, kMinOneMinusLeverage);
    const double delta = std::min(4.0, h / mean_leverage);
    meat.selfadjointView<Eigen::Lower>().rankUpdate(buffer, r * r / std::pow(one_minus, delta));
  }
};

// Rows [j, u] of each group of samples (accumulate_by_group), each group's sums made when its
// first residual comes.
struct GroupSums {
  const std::vector<int>* group;
  int k;
  std::vector<std::unique_ptr<DynamicSums>> sums;
  std::vector<double> rtr;
  double buffer[kMaxSolverVariables];

  GroupSums(const std::vector<int>* g, int groups, int k_in)
      : group(g), k(k_in), sums(groups), rtr(groups, 0.0) {}
  double* row() { return buffer; }
  void commit_sample(double r, std::size_t i, double u) {
    const int g = (*group)[i];
    if (g < 0) return;
    if (!sums[g]) sums[g] = std::make_unique<DynamicSums>(k + 1, true);
    double* to = sums[g]->row();
    std::copy(buffer, buffer + k, to);
    to[k] = u;
    sums[g]->commit(r);
    rtr[g] += r * r;
  }
};

// Lambert's members: no lobe, ks held at 0, no shape variables.
struct NoLobe {};

// The residuals of samples [begin, end) and, with `sums`, their rows, for full parameters x
// and the lobe value type `lobe` built from them (TakagiLobe, OhiraLobe or NoLobe).
template <class Sums, bool kJacobian, class LobeType>
double residual_loop(const ResidualData& rd, const Parametrization& p, const double* y,
                     const double* x, const LobeType& lobe_type, std::size_t begin, std::size_t end,
                     Sums* sums) {
  constexpr bool kHasLobe = !std::is_same_v<LobeType, NoLobe>;
  const Dataset& d = *rd.data;
  const int k = p.n();
  const int channels = rd.channels;
  // d (s1, s2, s3, psi) / d y, row-major kNumShapeParams x k.
  double g[kNumShapeParams * kMaxSolverVariables];
  if (kJacobian && kHasLobe) p.shape_jacobian(y, g);
  double rtr = 0.0;
  const bool censors = rd.censor.any();
  double shape_grad[kNumShapeParams];
  double dlobe[kMaxSolverVariables];  // d lobe / d y
  for (std::size_t i = begin; i < end; ++i) {
    double lobe = 0.0;
    if constexpr (kHasLobe) {
      const Vec3<double> l = d.light(i), v = d.view(i), h = d.half(i);
      if constexpr (kJacobian) {
        lobe = lobe_type.value_and_gradient(l, v, h, shape_grad);
        for (int j = 0; j < k; ++j) {
          dlobe[j] = shape_grad[0] * g[j] + shape_grad[1] * g[k + j] +
                     shape_grad[2] * g[2 * k + j] + shape_grad[3] * g[3 * k + j];
        }
      } else {
        lobe = lobe_type.value(l, v, h);
      }
    }
    const double cos_i = diffuse_cosine(d.lz[i]);
    for (int c = 0; c < channels; ++c) {
      const double w = rd.weight_at(c, i);
      if (w == 0.0) continue;
      const double ks = x[index_ks(channels, c)];
      const double model = channel_intensity(x, channels, c, cos_i, lobe);
      double target = rd.target_at(c, i);
      bool censored = false;
      if (censors) [[unlikely]] {  // kept off the path of every other fit
        censored = rd.censored_at(c, i);
        if (censored) target = rd.censored_target(c, i);
      }
      double r, dr_dmodel;
      if (rd.space == ResidualSpace::kLinear) {
        r = w * (model - target);
        dr_dmodel = w;
      } else {
        const double one_plus = std::max(1.0 + model, 1e-300);
        r = w * (std::log(one_plus) - target);
        dr_dmodel = w / one_plus;
      }
      const bool reached = censored && r > 0.0;
      if (reached) r = 0.0, dr_dmodel = 0.0;  // the model reaches the ceiling
      double scale = 1.0;
      if (rd.loss != nullptr) {
        // Robustified residual sign(r) sqrt(rho(r^2)): its square is exactly rho(r^2), so the
        // objective Ceres sees is the robust one, and its derivative is rho'(s) r / sqrt(rho(s)).
        const double s = r * r;
        double rho[3];
        rd.loss->Evaluate(s, rho);
        const double root = std::sqrt(rho[0]);
        if (rd.curvature_rows) {
          scale = std::sqrt(std::max(rho[1] + 2.0 * s * rho[2], 0.0));
        } else {
          scale = root > 1e-300 ? rho[1] * std::fabs(r) / root : 1.0;
        }
        r = std::copysign(root, r);
      }
      rtr += r * r;
      if constexpr (kJacobian) {
        const double f = dr_dmodel * scale;
        double* row = sums->row();
        if constexpr (kHasLobe) {
          for (int j = 0; j < k; ++j) row[j] = f * ks * dlobe[j];
        } else {
          for (int j = 0; j < k; ++j) row[j] = 0.0;
        }
        if (p.i_ks[c] >= 0) row[p.i_ks[c]] = f * lobe;
        row[p.i_kd[c]] = f * cos_i;
        if (p.i_ka[c] >= 0) row[p.i_ka[c]] = f;
        if constexpr (requires { sums->visit(i, c, f, f); }) {
          // d r / d log cos theta_i of the measured intensity (and of a censored one's ceiling,
          // which scales with it): -w d target / d log I, times the loss's factor.
          const double dlog = rd.space == ResidualSpace::kLinear ? target : -std::expm1(-target);
          sums->visit(i, c, f, reached ? 0.0 : -w * scale * dlog);
        }
        if constexpr (requires { sums->commit_sample(r, i, f * model); }) {
          sums->commit_sample(r, i, f * model);  // the rows of a scale per group of samples
        } else {
          sums->commit(r);
        }
      }
    }
  }
  return rtr;
}

// The same, the lobe chosen once for the whole range.
template <class Sums, bool kJacobian>
double residual_pass(const ResidualData& rd, const Parametrization& p, const double* y,
                     std::size_t begin, std::size_t end, Sums* sums) {
  double x[num_full_params(kMaxChannels)];
  p.to_full(y, x);
  if (p.mode == ShapeMode::kNone) {
    return residual_loop<Sums, kJacobian>(rd, p, y, x, NoLobe{}, begin, end, sums);
  }
  return with_lobe(
      rd.lobe, x[kIndexS1], x[kIndexS2], x[kIndexS3], x[kIndexPsi], [&](const auto& lobe_type) {
        return residual_loop<Sums, kJacobian>(rd, p, y, x, lobe_type, begin, end, sums);
      });
}

template <class Sums>
void accumulate_into(const ResidualData& rd, const Parametrization& p, const double* y,
                     std::size_t begin, std::size_t end, bool with_meat, Accumulation* acc) {
  Sums sums(p.n(), with_meat);
  acc->rtr = residual_pass<Sums, true>(rd, p, y, begin, end, &sums);
  sums.finish(acc);
}

template <int K>
void accumulate_fixed(const ResidualData& rd, const Parametrization& p, const double* y,
                      std::size_t begin, std::size_t end, bool with_meat, Accumulation* acc) {
  if (with_meat) {
    accumulate_into<FixedSums<K, true>>(rd, p, y, begin, end, true, acc);
  } else {
    accumulate_into<FixedSums<K, false>>(rd, p, y, begin, end, false, acc);
  }
}

// Hands each residual and its row to a visitor (visit_residuals).
struct VisitSums {
  const ResidualVisitor* visitor;
  double buffer[kMaxSolverVariables];
  ResidualRow current;
  double* row() { return buffer; }
  void visit(std::size_t i, int c, double d_model, double d_log_cos) {
    current.sample = i, current.channel = c;
    current.d_model = d_model, current.d_log_cos = d_log_cos;
  }
  void commit(double r) {
    current.row = buffer, current.residual = r;
    (*visitor)(current);
  }
};

}  // namespace

void visit_residuals(const ResidualData& rd, const Parametrization& p, const double* y,
                     std::size_t begin, std::size_t end, const ResidualVisitor& visitor) {
  ANISOFIT_DCHECK(rd.data != nullptr && begin <= end && end <= rd.data->size());
  VisitSums sums{&visitor, {}, {}};
  residual_pass<VisitSums, true>(rd, p, y, begin, end, &sums);
}

void accumulate(const ResidualData& rd, const Parametrization& p, const double* y,
                std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                Accumulation* acc) {
  ANISOFIT_DCHECK(rd.data != nullptr && begin <= end && end <= rd.data->size());
  ANISOFIT_DCHECK(p.n() >= 0 && p.n() <= kMaxSolverVariables);
  if (vector_pass_applies(rd, p)) {
    return vector_accumulate(rd, p, y, begin, end, with_jacobian, with_meat, acc);
  }
  accumulate_general(rd, p, y, begin, end, with_jacobian, with_meat, acc);
}

void accumulate_general(const ResidualData& rd, const Parametrization& p, const double* y,
                        std::size_t begin, std::size_t end, bool with_jacobian, bool with_meat,
                        Accumulation* acc) {
  if (!with_jacobian) {
    acc->rtr = residual_pass<DynamicSums, false>(rd, p, y, begin, end, nullptr);
    return;
  }
  const bool fixed = with_fixed_size(p.n(), [&](auto k) {
    accumulate_fixed<decltype(k)::value>(rd, p, y, begin, end, with_meat, acc);
  });
  if (!fixed) accumulate_into<DynamicSums>(rd, p, y, begin, end, with_meat, acc);
}

void accumulate_all(const ResidualData& rd, const Parametrization& p, const double* y,
                    bool with_jacobian, bool with_meat, int threads, Accumulation* acc) {
  // Parts of fixed size, summed in order: the same sums whatever the threads.
  const std::size_t n = rd.data->size();
  std::vector<Accumulation> partial(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    accumulate(rd, p, y, begin, end, with_jacobian, with_meat, &partial[part]);
  });
  *acc = std::move(partial[0]);
  for (std::size_t t = 1; t < partial.size(); ++t) {
    acc->rtr += partial[t].rtr;
    if (with_jacobian) {
      acc->jtj += partial[t].jtj;
      acc->jtr += partial[t].jtr;
      if (with_meat) acc->meat += partial[t].meat;
    }
  }
}

void accumulate_by_group(const ResidualData& rd, const Parametrization& p, const double* y,
                         const std::vector<int>& group, int groups, int threads,
                         std::vector<Accumulation>* out) {
  ANISOFIT_DCHECK(rd.data != nullptr && group.size() == rd.data->size());
  const std::size_t n = rd.data->size();
  const int k = p.n();
  std::vector<std::vector<Accumulation>> partial(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    GroupSums sums(&group, groups, k);
    residual_pass<GroupSums, true>(rd, p, y, begin, end, &sums);
    partial[part].resize(groups);
    for (int g = 0; g < groups; ++g) {
      if (!sums.sums[g]) continue;
      sums.sums[g]->finish(&partial[part][g]);
      partial[part][g].rtr = sums.rtr[g];
    }
  });
  out->assign(groups, Accumulation{});
  for (Accumulation& a : *out) {
    a.jtj = Eigen::MatrixXd::Zero(k + 1, k + 1);
    a.meat = Eigen::MatrixXd::Zero(k + 1, k + 1);
    a.jtr = Eigen::VectorXd::Zero(k + 1);
  }
  for (const std::vector<Accumulation>& part : partial) {  // in part order: thread-independent
    for (int g = 0; g < groups; ++g) {
      if (part[g].jtj.size() == 0) continue;
      Accumulation& a = (*out)[g];
      a.jtj += part[g].jtj, a.meat += part[g].meat, a.jtr += part[g].jtr;
      a.rtr += part[g].rtr;
    }
  }
}

Eigen::MatrixXd leverage_meat(const ResidualData& rd, const Parametrization& p, const double* y,
                              const Eigen::MatrixXd& bread, int threads) {
  const std::size_t n = rd.data->size();
  std::vector<Eigen::MatrixXd> partial(range_parts(n));
  parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
    LeverageSums sums(p.n(), &bread);
    sums.mean_leverage = static_cast<double>(p.n()) / std::max<std::size_t>(rd.n_used, 1);
    residual_pass<LeverageSums, true>(rd, p, y, begin, end, &sums);
    partial[part] = sums.meat;
  });
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(p.n(), p.n());
  for (const Eigen::MatrixXd& m : partial) meat += m;  // in part order: thread-independent
  meat.triangularView<Eigen::StrictlyUpper>() = meat.transpose();
  return meat;
}

Eigen::MatrixXd robust_curvature(const ResidualData& rd, const Parametrization& p, const double* y,
                                 int threads) {
  ResidualData curvature = rd;  // the arrays are shared, not copied
  curvature.curvature_rows = true;
  Accumulation acc;
  accumulate_all(curvature, p, y, true, false, threads, &acc);
  return acc.jtj;
}

}  // namespace anisofit
