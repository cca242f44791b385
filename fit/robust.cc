#include "fit/robust.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "brdf/params.h"
#include "fit/problem.h"
#include "fit/starts.h"
#include "samples/regions.h"

namespace anisofit {
namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// 1.4826 times the median absolute deviation from the median.
double mad_sigma(const std::vector<double>& r) {
  const double m = median_of(r);
  std::vector<double> dev(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) dev[i] = std::fabs(r[i] - m);
  return kMadToSigma * median_of(std::move(dev));
}

}  // namespace

std::vector<double> fit_residuals(const Dataset& data, FamilyMember model,
                                  const ModelParams& params_in, ResidualSpace space,
                                  const std::vector<std::size_t>& rows, std::vector<double>* levels,
                                  const Censoring* censoring) {
  ModelParams params = params_in;
  params.channels = data.channels;
  params = member_params(model, params);  // intensity() is in the unit gauge
  std::vector<double> r;
  r.reserve(rows.size() * data.channels);
  for (std::size_t i : rows) {
    if (!data.usable(i)) continue;
    const auto m = intensity(params, data.light(i), data.view(i));
    for (int c = 0; c < data.channels; ++c) {
      if (levels != nullptr) levels->push_back(m[c]);
      const double measured = data.intensity(i, c);
      const double sigma = data.has_sigma ? data.sigma_intensity(i, c) : 1.0;
      const bool censored = censoring != nullptr && data.brdf[c][i] >= censoring->from[c];
      const double target =
          censored ? std::min(measured, intensity_from_brdf(censoring->ceiling[c], data.lz[i]))
                   : measured;
      if (space == ResidualSpace::kLinear) {
        r.push_back((m[c] - target) / sigma);
      } else {
        const double w = data.has_sigma ? (1.0 + measured) / sigma : 1.0;
        r.push_back(w * (std::log1p(std::max(m[c], -1.0 + 1e-300)) - std::log1p(target)));
      }
      if (censored) r.back() = std::min(r.back(), 0.0);  // the model reaches the ceiling
    }
  }
  return r;
}

namespace {

// Residuals grouped by the model intensity they belong to: bins of at least 100 residuals, at
// most 16, each with its median intensity, median residual and robust noise level.
struct Bin {
  std::vector<double> r;
  std::vector<std::size_t> index;  // of each residual in the input
  double level = 0.0, centre = 0.0, sigma = 0.0;
};

std::vector<Bin> intensity_bins(const std::vector<double>& r, const std::vector<double>& level) {
  std::vector<std::size_t> order(r.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return level[a] < level[b] || (level[a] == level[b] && a < b);
  });
  const std::size_t count = std::clamp<std::size_t>(r.size() / 100, 1, 16);
  std::vector<Bin> bins(r.empty() ? 0 : count);
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const std::size_t begin = b * r.size() / count, end = (b + 1) * r.size() / count;
    std::vector<double> levels;
    for (std::size_t k = begin; k < end; ++k) {
      bins[b].r.push_back(r[order[k]]);
      bins[b].index.push_back(order[k]);
      levels.push_back(level[order[k]]);
    }
    bins[b].level = median_of(std::move(levels));
    bins[b].centre = median_of(bins[b].r);
    bins[b].sigma = mad_sigma(bins[b].r);
  }
  return bins;
}

// The noise level at model intensity I: piecewise linear between the bins' levels, flat
// beyond; bins without noise (an exact fit there) take their neighbours'.
double noise_at(const std::vector<Bin>& bins, double intensity, double fallback) {
  std::vector<std::pair<double, double>> knots;
  for (const Bin& b : bins) {
    if (b.sigma > 0.0) knots.emplace_back(b.level, b.sigma);
  }
  if (knots.empty()) return fallback;
  if (intensity <= knots.front().first) return knots.front().second;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    if (intensity <= knots[k].first) {
      const auto [x0, y0] = knots[k - 1];
      const auto [x1, y1] = knots[k];
      const double t = x1 > x0 ? (intensity - x0) / (x1 - x0) : 1.0;
      return y0 + t * (y1 - y0);
    }
  }
  return knots.back().second;
}

}  // namespace

namespace {

// E[min(z^2, c^2)] for a standard normal z at the cap c = kNoiseCap: the consistency factor of
// the capped scale estimate below.
double capped_second_moment(double c) {
  const double tail = std::erfc(c / std::sqrt(2.0));  // P(|z| > c)
  const double density = std::exp(-0.5 * c * c) / std::sqrt(2.0 * kPi);
  return 1.0 - 2.0 * c * density - tail + c * c * tail;
}

// For a shape g_i (the noise's form at each residual), the scale s with mean(min((r_i /
// (s g_i))^2, c^2)) = E[min(z^2, c^2)] (Huber's proposal 2: outliers count as c noise levels at
// most), and the capped negative log-likelihood of the residuals at it.
double capped_scale(const std::vector<double>& r, const std::vector<double>& g, double* nll,
                    double* centre_out) {
  const double c = kNoiseCap, beta = capped_second_moment(kNoiseCap);
  std::vector<double> u(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) u[i] = r[i] / g[i];
  // The centre in the shape's units: a bias that scales with the noise.
  const double centre = median_of(u);
  for (double& x : u) x -= centre;
  double s = mad_sigma(u);
  if (!(s > 0.0)) {
    *nll = -std::numeric_limits<double>::infinity();
    return 0.0;
  }
  for (int it = 0; it < 50; ++it) {
    double m = 0.0;
    for (double x : u) m += std::min(x * x / (s * s), c * c);
    m /= static_cast<double>(u.size());
    const double next = s * std::sqrt(m / beta);
    const bool settled = std::fabs(next - s) <= 1e-5 * s;
    s = next;
    if (settled) break;
  }
  *centre_out = s > 0.0 ? centre / s : 0.0;
  double total = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double z = std::fabs(u[i]) / s;
    total += std::log(s * g[i]) + (z <= c ? 0.5 * z * z : c * z - 0.5 * c * c);
  }
  *nll = total;
  return s;
}

}  // namespace

NoiseCurve robust_noise_curve(const std::vector<double>& all_r,
                              const std::vector<double>& all_level) {
  NoiseCurve best;
  if (all_r.empty()) return best;
  // Two parameters need few residuals: an evenly spaced subsample of at most kNoiseCurveFit.
  std::vector<double> r, level;
  for (std::size_t k : subsample_indices(all_r.size(), kNoiseCurveFit)) {
    r.push_back(all_r[k]);
    level.push_back(all_level[k]);
  }
  // The intensity scale of the relative term: the 90th percentile of |I|, so that the shapes
  // searched span a floor alone to relative noise alone over the data's own range.
  std::vector<double> mag(level.size());
  for (std::size_t i = 0; i < level.size(); ++i) mag[i] = std::fabs(level[i]);
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(0.9 * (mag.size() - 1)),
                   mag.end());
  const double scale = mag[static_cast<std::size_t>(0.9 * (mag.size() - 1))];
  std::vector<double> g(r.size());
  const double inv_scale = scale > 0.0 ? 1.0 / scale : 1.0;
  // The curve's likelihood at share t of the relative term, t in [0, pi/2]: sigma(I) =
  // s sqrt(cos^2 t + sin^2 t (I / scale)^2); +infinity where a sample would get no noise.
  const auto at_share = [&](double t, NoiseCurve* curve) {
    const double a = std::cos(t), b = std::sin(t) * inv_scale;
    for (std::size_t i = 0; i < r.size(); ++i) {
      g[i] = std::sqrt(a * a + b * b * level[i] * level[i]);
      if (!(g[i] > 0.0)) return std::numeric_limits<double>::infinity();
    }
    double nll = 0.0, centre = 0.0;
    const double s = capped_scale(r, g, &nll, &centre);
    curve->floor = s * a, curve->relative = s * b, curve->centre = centre;
    return nll;
  };
  if (!(scale > 0.0)) {  // no intensity scale: a floor alone
    at_share(0.0, &best);
    return best;
  }
  // A grid of shares, then a golden-section search between the best one's neighbours.
  const double step = 0.5 * kPi / (kNoiseShapes - 1);
  double best_nll = std::numeric_limits<double>::infinity(), best_t = 0.0;
  for (int k = 0; k < kNoiseShapes; ++k) {
    NoiseCurve c;
    const double nll = at_share(k * step, &c);
    if (nll < best_nll) best_nll = nll, best_t = k * step, best = c;
  }
  double lo = std::max(0.0, best_t - step), hi = std::min(0.5 * kPi, best_t + step);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double t1 = hi - phi * (hi - lo), t2 = lo + phi * (hi - lo);
  NoiseCurve c1, c2;
  double f1 = at_share(t1, &c1), f2 = at_share(t2, &c2);
  for (int it = 0; it < 20 && hi - lo > 1e-4; ++it) {
    if (f1 <= f2) {
      hi = t2, t2 = t1, f2 = f1, c2 = c1;
      t1 = hi - phi * (hi - lo);
      f1 = at_share(t1, &c1);
    } else {
      lo = t1, t1 = t2, f1 = f2, c1 = c2;
      t2 = lo + phi * (hi - lo);
      f2 = at_share(t2, &c2);
    }
  }
  if (f1 < best_nll) best_nll = f1, best = c1;
  if (f2 < best_nll) best_nll = f2, best = c2;
  return best;
}

ResidualTails residual_tails(const Dataset& data, const FitResult& fit, ResidualSpace space) {
  const std::vector<std::size_t> rows = subsample_indices(data.size(), kTailSubsample);
  // With the model intensity of each residual, to follow a noise that grows with the signal.
  std::vector<double> level;
  const std::vector<double> r =
      fit_residuals(data, fit.model, fit.params, space, rows, &level, &fit.censoring);
  // The region of each residual (fit_residuals: usable rows, every channel).
  std::vector<int> region;
  region.reserve(r.size());
  for (std::size_t i : rows) {
    if (!data.usable(i)) continue;
    const int g = static_cast<int>(classify_sample(data, i));
    for (int c = 0; c < data.channels; ++c) region.push_back(g);
  }
  ResidualTails t;
  t.count = r.size();
  t.noise = mad_sigma(r);
  // Residuals in noise units (the file's sigma) have a noise of 1 everywhere: a floor alone.
  std::vector<double> shape_level = level;
  if (data.has_sigma) shape_level.assign(level.size(), 0.0);
  if (space == ResidualSpace::kLog) {
    // Log residuals keep the intensity bins: from them the curve took a relative misfit (data
    // of another lobe fitted in log residuals, docs/stability.md's GGX data) for noise.
    for (const Bin& bin : intensity_bins(r, level)) {
      if (!(bin.sigma > 0.0)) continue;  // an exact fit here: no noise to compare with
      for (std::size_t k = 0; k < bin.r.size(); ++k) {
        const double z = (bin.r[k] - bin.centre) / bin.sigma;
        t.beyond += std::fabs(z) > kTailZ;
        t.z2[region[bin.index[k]]] += z * z;
        ++t.in_region[region[bin.index[k]]];
      }
    }
    return t;
  }
  t.curve = robust_noise_curve(r, shape_level);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double sigma = t.curve.at(shape_level[k]);
    if (!(sigma > 0.0)) continue;  // an exact fit: no noise to compare with
    const double z = r[k] / sigma - t.curve.centre;
    t.beyond += std::fabs(z) > kTailZ;
    t.z2[region[k]] += z * z;
    ++t.in_region[region[k]];
  }
  return t;
}

double chi_square_upper_tail(double x, double n) {
  if (!(n > 0.0)) return 1.0;
  if (!(x > 0.0)) return 1.0;
  // Wilson and Hilferty (1931): (X / n)^(1/3) is nearly normal, mean 1 - 2 / (9 n) and
  // variance 2 / (9 n).
  const double v = 2.0 / (9.0 * n);
  const double z = (std::cbrt(x / n) - (1.0 - v)) / std::sqrt(v);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

int concentrated_region(const ResidualTails& t, double* sample_share, double* error_share,
                        double* ratio) {
  double z2_all = 0.0;
  std::size_t n_all = 0;
  for (int g = 0; g < kNumRegions; ++g) z2_all += t.z2[g], n_all += t.in_region[g];
  if (!(z2_all > 0.0)) return -1;
  int found = -1;
  double best = 0.0;
  for (int g = 0; g < kNumRegions; ++g) {
    const std::size_t n_rest = n_all - t.in_region[g];
    if (t.in_region[g] < kConcentrationMinCount || n_rest == 0) continue;
    // A region of most of the residuals is where the misfit is spread, not concentrated.
    if (static_cast<double>(t.in_region[g]) > kConcentrationMaxSamples * n_all) continue;
    const double mean = t.z2[g] / t.in_region[g];
    const double mean_rest = (z2_all - t.z2[g]) / n_rest;
    const double r = mean_rest > 0.0 ? mean / mean_rest : std::numeric_limits<double>::infinity();
    const double share = t.z2[g] / z2_all;
    // Under the null (noise alike everywhere) the region's sum of squares over the rest's
    // mean is about chi-square with as many degrees of freedom as residuals.
    const double p = mean_rest > 0.0 ? chi_square_upper_tail(t.z2[g] / mean_rest,
                                                             static_cast<double>(t.in_region[g]))
                                     : 0.0;
    if (r >= kConcentrationRatio && share >= kConcentrationShare &&
        p < kConcentrationAlpha / kNumRegions && r > best) {
      best = r, found = g;
      *sample_share = static_cast<double>(t.in_region[g]) / n_all;
      *error_share = share;
      *ratio = r;
    }
  }
  return found;
}

void heavy_tail_test(const Dataset& data, const FitOptions& options, FitResult* result) {
  const ResidualTails t = residual_tails(data, *result, options.residual);
  result->tail_share = t.share();
  result->noise_level = t.noise;
  double sample_share = 0.0, error_share = 0.0, ratio = 0.0;
  const int g = concentrated_region(t, &sample_share, &error_share, &ratio);
  if (g >= 0) {
    result->warnings.push_back(
        Warning(WarningCode::kResidualsConcentrated,
                {{"region", std::string(region_name(static_cast<Region>(g)))},
                 {"sample_share", sample_share},
                 {"error_share", error_share},
                 {"ratio", ratio}}));
  }
  if (options.loss.kind != LossSpec::Kind::kNone || !t.heavy()) return;
  result->warnings.push_back(Warning(
      WarningCode::kHeavyTails,
      {{"share", t.share()}, {"z", kTailZ}, {"threshold", kHeavyTailShare}, {"noise", t.noise}}));
}

std::map<std::string, std::vector<double>> start_at(const FitResult& result,
                                                    const FitOptions& options) {
  std::map<std::string, std::vector<double>> init;
  const std::string held(member_scale_name(options.model));
  for (const NamedValue& v : result.values) {
    if (v.name == held && options.gauge.kind == Gauge::Kind::kShapeScale) continue;
    if (v.name == "ks" && options.gauge.kind == Gauge::Kind::kSpecular) continue;
    if (v.name == "ka" && !options.free_ka) continue;
    init[v.name] = v.values;  // psi in degrees, as --init takes it
  }
  return init;
}

namespace {

// The data with sigma from the local noise levels of `fit`'s residuals (a file without sigma,
// whose noise may follow the signal): sigma_I = noise(I_model) for linear residuals,
// noise(I_model) (1 + I) for log ones, so that each weighted residual is in noise levels.
Dataset with_local_sigma(const Dataset& data, const FitResult& fit, ResidualSpace space) {
  const std::vector<std::size_t> rows = subsample_indices(data.size(), kTailSubsample);
  std::vector<double> level;
  const std::vector<double> r =
      fit_residuals(data, fit.model, fit.params, space, rows, &level, &fit.censoring);
  const std::vector<Bin> bins = intensity_bins(r, level);
  const double overall = mad_sigma(r);
  const auto model = predict(data, fit.model, fit.params);
  Dataset out = data;
  out.has_sigma = true;
  out.sigma_estimated = true;  // so every output says where the weights came from
  for (int c = 0; c < data.channels; ++c) {
    out.sigma[c].assign(data.size(), 1.0);  // unused at theta_i = 90
    for (std::size_t i = 0; i < data.size(); ++i) {
      if (!data.usable(i)) continue;
      double sigma = noise_at(bins, model[c][i], overall);
      if (!(sigma > 0.0)) sigma = 1.0;  // an exact fit: any weight
      if (space == ResidualSpace::kLog) sigma *= 1.0 + data.intensity(i, c);
      out.sigma[c][i] = sigma / data.cos_theta_i(i);
    }
  }
  return out;
}

}  // namespace

FitResult fit_auto_scale(const Dataset& data, const FitOptions& options, const FitFn& fit_once) {
  const LossSpec::Kind kind = options.loss.kind;
  const double factor = kind == LossSpec::Kind::kCauchy ? kCauchyFactor : kHuberFactor;
  const std::vector<std::size_t> rows = subsample_indices(data.size(), kTailSubsample);
  FitOptions step = options;
  step.loss = LossSpec{};
  step.test_alternatives = false;
  step.essentials_only = true;
  FitResult r = fit_once(data, step);
  if (!data.has_sigma) {
    // Weights from the residuals' noise levels by intensity, re-estimated from each robust
    // fit (the first, from the least-squares fit, sees the outliers' pull); the loss's scale
    // is then `factor` noise levels for every sample.
    Dataset weighted;
    for (int round = 0; round < 3; ++round) {
      weighted = with_local_sigma(data, r, options.residual);
      step.loss = LossSpec{kind, factor, false};
      step.init = start_at(r, options);
      r = fit_once(weighted, step);
    }
    weighted = with_local_sigma(data, r, options.residual);
    FitOptions last = options;
    last.loss = LossSpec{kind, factor, false};
    last.init = start_at(r, options);
    FitResult out = fit_once(weighted, last);
    out.loss += " (auto: weights from the residuals' noise level by intensity)";
    return out;
  }
  auto noise_of = [&](const FitResult& fit) {
    return mad_sigma(fit_residuals(data, fit.model, fit.params, options.residual, rows, nullptr,
                                   &fit.censoring));
  };
  double scale = factor * noise_of(r);
  for (int round = 0; round < 4 && scale > 0.0; ++round) {
    step.loss = LossSpec{kind, scale, false};
    step.init = start_at(r, options);
    r = fit_once(data, step);
    const double next = factor * noise_of(r);
    const bool settled = std::fabs(next - scale) <= 0.05 * scale;
    scale = next;
    if (settled) break;
  }
  FitOptions last = options;
  if (scale > 0.0) {
    last.loss = LossSpec{kind, scale, false};
    last.init = start_at(r, options);
  } else {
    last.loss = LossSpec{};  // an exact fit: no noise, nothing to be robust against
  }
  FitResult out = fit_once(data, last);
  if (scale > 0.0) out.loss += " (auto)";
  return out;
}

}  // namespace anisofit
