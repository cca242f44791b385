#include "fit/light_scale.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/angles.h"
#include "core/format.h"
#include "core/warning.h"

namespace anisofit {
namespace {

// The sums over rows [solver variables, one scale column per light] from the lights' own
// sums: a sample's row has its light's column alone, so the lights' columns are orthogonal.
struct JointSums {
  Eigen::MatrixXd jtj, meat;
  Eigen::VectorXd jtr;
};
JointSums joint_sums(const std::vector<Accumulation>& acc, int k) {
  const int groups = static_cast<int>(acc.size()), dim = k + groups;
  JointSums s{Eigen::MatrixXd::Zero(dim, dim), Eigen::MatrixXd::Zero(dim, dim),
              Eigen::VectorXd::Zero(dim)};
  for (int g = 0; g < groups; ++g) {
    const Accumulation& a = acc[g];
    for (auto [to, from] : {std::pair{&s.jtj, &a.jtj}, std::pair{&s.meat, &a.meat}}) {
      to->topLeftCorner(k, k) += from->topLeftCorner(k, k);
      to->block(0, k + g, k, 1) = from->block(0, k, k, 1);
      to->block(k + g, 0, 1, k) = from->block(k, 0, 1, k);
      (*to)(k + g, k + g) = (*from)(k, k);
    }
    s.jtr.head(k) += a.jtr.head(k);
    s.jtr(k + g) = a.jtr(k);
  }
  return s;
}

std::vector<int> all_but(int groups, int k, int reference) {
  std::vector<int> out;
  for (int g = 0; g < groups; ++g) {
    if (g != reference) out.push_back(k + g);
  }
  return out;
}

// The direction of a light in the file's angles: theta_i, phi_i in [0, 360) (0 at the pole).
void light_angles(const Dataset& data, std::size_t i, double* theta, double* phi) {
  *theta = data.theta_i[i];
  *phi = *theta == 0.0 ? 0.0 : std::fmod(std::fmod(data.phi_i[i], 360.0) + 360.0, 360.0);
}

}  // namespace

LightGroups light_groups(const Dataset& data, std::string* why) {
  LightGroups out;
  out.of_sample.assign(data.size(), -1);
  // Squared chord between unit vectors kSameLightDeg apart.
  const double chord = 2.0 * std::sin(0.5 * kSameLightDeg * kDegToRad);
  const double tol2 = chord * chord;
  std::vector<Vec3<double>> dirs;
  int last = -1;  // the light of the previous sample: a file lists a light's samples together
  std::size_t usable = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (!data.usable(i)) continue;
    ++usable;
    const Vec3<double> l = data.light(i);
    auto same = [&](int g) { return (l - dirs[g]).squaredNorm() < tol2; };
    int g = last >= 0 && same(last) ? last : -1;
    for (int h = 0; g < 0 && h < static_cast<int>(dirs.size()); ++h) {
      if (same(h)) g = h;
    }
    if (g < 0) {
      if (static_cast<int>(dirs.size()) == kMaxLightGroups) {
        if (why) {
          *why = "the samples have more than " + std::to_string(kMaxLightGroups) +
                 " light directions (a scan, not a few fixed lights)";
        }
        return LightGroups{};
      }
      g = static_cast<int>(dirs.size());
      dirs.push_back(l);
      double theta = 0.0, phi = 0.0;
      light_angles(data, i, &theta, &phi);
      out.theta_deg.push_back(theta);
      out.phi_deg.push_back(phi);
      out.samples.push_back(0);
    }
    out.of_sample[i] = g;
    ++out.samples[g];
    last = g;
  }
  if (dirs.size() < 2) {
    if (why)
      *why = usable == 0 ? "the samples have no usable sample" : "every sample has one light";
    return LightGroups{};
  }
  for (int g = 0; g < out.size(); ++g) {
    if (out.samples[g] < kMinLightGroupSamples) {
      if (why) {
        *why = "the light at theta_i " + format_sig(out.theta_deg[g], 4) + ", phi_i " +
               format_sig(out.phi_deg[g], 4) + " deg has " + std::to_string(out.samples[g]) +
               " usable samples, fewer than the " + std::to_string(kMinLightGroupSamples) +
               " a light's scale needs";
      }
      return LightGroups{};
    }
  }
  return out;
}

LightScaleTest light_scale_test(const ResidualData& rd, const Parametrization& p,
                                const std::vector<double>& y, const LightGroups& groups,
                                int threads, int reference, bool plain) {
  LightScaleTest out;
  const int k = p.n(), n_groups = groups.size();
  if (n_groups < 2) return out;
  std::vector<Accumulation> acc;
  accumulate_by_group(rd, p, y.data(), groups.of_sample, n_groups, threads, &acc);
  const JointSums s = joint_sums(acc, k);
  out.rtr.resize(n_groups);
  for (int g = 0; g < n_groups; ++g) out.rtr[g] = acc[g].rtr;
  const std::vector<int> fitted = inside_bounds(p, y);
  const std::size_t n = rd.n_used;
  if (reference < 0) {  // the brightest: the largest one-step scale with light 0 held
    const ScoreTest first = score_test(s.jtj, s.jtr, s.meat, fitted, all_but(n_groups, k, 0), n);
    reference = 0;
    double best = 0.0;
    for (int g = 1; g < n_groups; ++g) {
      if (first.step(g - 1) > best) best = first.step(g - 1), reference = g;
    }
  }
  const std::vector<int> tested = all_but(n_groups, k, reference);
  out.reference = reference;
  out.test = score_test(s.jtj, s.jtr, s.meat, fitted, tested, n);
  out.scale.assign(n_groups, 1.0);
  out.error.assign(n_groups, 0.0);
  for (std::size_t t = 0; t < tested.size(); ++t) {
    out.scale[tested[t] - k] = 1.0 + out.test.step(t);
    out.error[tested[t] - k] = out.test.step_se(t);
  }
  out.added_covariance = Eigen::MatrixXd::Zero(k, k);
  const int nf = static_cast<int>(fitted.size()), nt = static_cast<int>(tested.size());
  if (!(out.test.step_se.allFinite()) || n <= static_cast<std::size_t>(nf + nt)) return out;
  out.made = true;
  // The fitted variables' covariance with the scales held (A^-1, or A^-1 M A^-1 n/(n - kf))
  // and the bias the one-step scales put into them: A^-1 B step.
  const Eigen::MatrixXd a = s.jtj(fitted, fitted);
  const Eigen::LDLT<Eigen::MatrixXd> a_ldlt(a);
  if (a_ldlt.info() != Eigen::Success) return out;
  const Eigen::MatrixXd a_inv = a_ldlt.solve(Eigen::MatrixXd::Identity(nf, nf));
  const double dn = static_cast<double>(n);
  const Eigen::MatrixXd held =
      plain ? a_inv : Eigen::MatrixXd(a_inv * s.meat(fitted, fitted) * a_inv * (dn / (dn - nf)));
  const Eigen::VectorXd bias = a_inv * s.jtj(fitted, tested) * out.test.step;
  for (int f = 0; f < nf; ++f) {
    const int j = fitted[f];
    if (j != p.i_r1 && j != p.i_r2 && j != p.i_psi) continue;
    if (held(f, f) > 0.0)
      out.bias_se = std::max(out.bias_se, std::fabs(bias(f)) / std::sqrt(held(f, f)));
  }
  // With the scales fitted: the fitted block of the joint covariance.
  std::vector<int> both = fitted;
  both.insert(both.end(), tested.begin(), tested.end());
  const Eigen::MatrixXd h = s.jtj(both, both);
  const Eigen::LDLT<Eigen::MatrixXd> h_ldlt(h);
  if (h_ldlt.info() != Eigen::Success) return out;
  const Eigen::MatrixXd h_inv = h_ldlt.solve(Eigen::MatrixXd::Identity(nf + nt, nf + nt));
  const Eigen::MatrixXd joint =
      plain ? h_inv : Eigen::MatrixXd(h_inv * s.meat(both, both) * h_inv * (dn / (dn - nf - nt)));
  const Eigen::MatrixXd added = joint.topLeftCorner(nf, nf) - held;
  if (!added.allFinite()) return out;
  for (int f = 0; f < nf; ++f) {
    for (int g = 0; g < nf; ++g) out.added_covariance(fitted[f], fitted[g]) = added(f, g);
  }
  return out;
}

bool light_scale_warns(const LightScaleTest& t) {
  return t.made && t.test.p_value < kLightScaleAlpha && t.bias_se >= kLightScaleMaterial;
}

Warning light_scale_warning(const LightScaleTest& t, const LightGroups& groups) {
  std::vector<std::string> lights;
  double largest = 0.0;
  for (int g = 0; g < groups.size(); ++g) {
    std::string text = "theta_i " + format_sig(groups.theta_deg[g], 4) + ", phi_i " +
                       format_sig(groups.phi_deg[g], 4) + " deg: ";
    if (g == t.reference) {
      text += "1 (held: the brightest)";
    } else {
      text += format_fixed(t.scale[g], 4) + " +- " + format_fixed(t.error[g], 4);
      largest = std::max(largest, std::fabs(t.scale[g] - 1.0));
    }
    lights.push_back(text + " (" + std::to_string(groups.samples[g]) + " samples)");
  }
  return Warning(WarningCode::kLightScaleDiffers, {{"lights", lights},
                                                   {"count", static_cast<double>(groups.size())},
                                                   {"statistic", t.test.statistic},
                                                   {"df", static_cast<double>(t.test.df)},
                                                   {"p_value", t.test.p_value},
                                                   {"largest_deviation", largest},
                                                   {"bias_se", t.bias_se},
                                                   {"threshold", kLightScaleAlpha}});
}

void light_scale_diagnostic(const ResidualData& rd, const Parametrization& p,
                            const std::vector<double>& y, int threads, bool plain,
                            FitResult* result) {
  const LightGroups groups = light_groups(*rd.data);
  if (groups.empty()) return;
  const LightScaleTest t = light_scale_test(rd, p, y, groups, threads, -1, plain);
  if (light_scale_warns(t)) result->warnings.push_back(light_scale_warning(t, groups));
}

std::string light_scale_refusal(const Dataset& data, const FitOptions& options) {
  std::string why;
  const LightGroups groups = light_groups(data, &why);
  if (groups.empty()) {
    return "--free light-scale fits one scale per fixed light, but " + why +
           ", so the samples do not fall under a few fixed lights (2 to " +
           std::to_string(kMaxLightGroups) + ", each with at least " +
           std::to_string(kMinLightGroupSamples) + " usable samples); leave --free light-scale out";
  }
  if (options.light_scale_held >= groups.size()) {  // a caller's mistake, said all the same
    return "--free light-scale: the light held at 1 (" + std::to_string(options.light_scale_held) +
           ") is not one of the samples' " + std::to_string(groups.size()) + " lights";
  }
  if (options.loss.kind != LossSpec::Kind::kNone && options.loss.auto_scale) {
    return "--free light-scale does not combine with --loss " + loss_name(options.loss) +
           ": give the loss's scale (--loss huber:S) or fit without it";
  }
  return "";
}

Dataset scaled_by_light(const Dataset& data, const LightGroups& groups,
                        const std::vector<double>& scale) {
  Dataset out = data;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const int g = groups.of_sample[i];
    if (g < 0) continue;
    for (int c = 0; c < data.channels; ++c) {
      out.brdf[c][i] /= scale[g];
      if (data.has_sigma) out.sigma[c][i] /= scale[g];
    }
  }
  return out;
}

}  // namespace anisofit
