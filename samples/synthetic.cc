#include "samples/synthetic.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <sstream>

#include "brdf/frame.h"
#include "brdf/units.h"
#include "core/error.h"
#include "core/format.h"
#include "core/interrupt.h"

namespace anisofit {
namespace {

constexpr double kGrazingLow = 70.0;            // deg, docs/models.md claim 2
constexpr double kGrazingHigh = 89.9;           // deg
constexpr double kGrazingAzimuthSpread = 60.0;  // deg, |phi_o - phi_i| <= this
constexpr double kMaxSamples = 1e8;
constexpr double kAngleSlack = 1e-9;  // tolerance when a step lands on a limit
// The caller's `interrupted` is asked once per this many samples made (a few milliseconds).
constexpr std::uint64_t kSamplesPerAsk = 16384;

// 0, step, 2 step, ... <= max, each clamped to the ceiling, without repeats.
std::vector<double> polar_values(double step, double max, double ceiling) {
  std::vector<double> out;
  for (int k = 0;; ++k) {
    double t = k * step;
    if (t > max + kAngleSlack) break;
    t = std::min(t, ceiling);
    if (out.empty() || t != out.back()) out.push_back(t);
  }
  return out;
}

// 0, step, 2 step, ... < 360.
std::vector<double> azimuth_values(double step) {
  std::vector<double> out;
  for (int k = 0; k * step < 360.0 - kAngleSlack; ++k) out.push_back(k * step);
  return out;
}

// All directions of a regular polar x azimuth grid, the normal once (at phi = 0).
std::vector<std::array<double, 2>> grid_directions(const std::vector<double>& thetas,
                                                   const std::vector<double>& phis) {
  std::vector<std::array<double, 2>> out;
  for (double t : thetas) {
    if (t == 0.0) {
      out.push_back({0.0, 0.0});
      continue;
    }
    for (double p : phis) out.push_back({t, p});
  }
  return out;
}

bool in_retro_cone(const SampleAngles& s, double cone) {
  if (cone <= 0.0) return false;
  const Vec3<double> l = direction_from_degrees(s.theta_i, s.phi_i);
  const Vec3<double> v = direction_from_degrees(s.theta_o, s.phi_o);
  return angle_between_degrees(l, v) < cone;
}

// Collects samples of a regular design: wraps azimuths, drops retro-cone samples and
// repeats of a physically identical geometry (the azimuth of theta = 0 does not matter).
class RegularCollector {
 public:
  RegularCollector(double retro_cone, std::vector<SampleAngles>* out, InterruptPoll* poll)
      : retro_cone_(retro_cone), out_(out), poll_(poll) {}
  void add(double ti, double pi, double to, double po) {
    poll_->done();
    SampleAngles s{ti, wrap_degrees_360(pi), to, wrap_degrees_360(po)};
    const std::array<double, 4> key{s.theta_i, s.theta_i == 0.0 ? 0.0 : s.phi_i, s.theta_o,
                                    s.theta_o == 0.0 ? 0.0 : s.phi_o};
    if (!seen_.insert(key).second) return;
    if (in_retro_cone(s, retro_cone_)) return;
    out_->push_back(s);
  }

 private:
  double retro_cone_;
  std::vector<SampleAngles>* out_;
  InterruptPoll* poll_;
  std::set<std::array<double, 4>> seen_;
};

// theta in degrees, uniform in solid angle over the cap theta <= max_deg.
double uniform_polar_in_cap(RandomStream& rng, double max_deg) {
  const double cos_max = std::cos(max_deg * kDegToRad);
  const double cos_t = 1.0 - rng.uniform() * (1.0 - cos_max);
  return std::acos(std::clamp(cos_t, -1.0, 1.0)) * kRadToDeg;
}

// Draws until `count` samples lie outside the retro cone.
template <typename Draw>
void draw_outside_retro_cone(std::size_t count, double cone, Draw draw,
                             std::vector<SampleAngles>* out, InterruptPoll* poll) {
  const std::size_t max_attempts = 1000 * count + 1000;
  std::size_t accepted = 0;
  for (std::size_t attempt = 0; accepted < count; ++attempt) {
    poll->done();
    if (attempt >= max_attempts) {
      throw Error("cannot draw " + std::to_string(count) +
                  " samples outside the retro-reflection cone of " + format_sig(cone, 10) + " deg");
    }
    const SampleAngles s = draw();
    if (in_retro_cone(s, cone)) continue;
    out->push_back(s);
    ++accepted;
  }
}

double expected_regular_count(const Design& d) {
  switch (d.kind) {
    case DesignKind::kGrid: {
      const double dirs = 1.0 + (d.theta_max / d.theta_step) * std::ceil(360.0 / d.phi_step);
      return dirs * dirs;
    }
    case DesignKind::kPlanes:
      return static_cast<double>(d.plane_phi_i.size()) * (d.theta_max / d.theta_step + 1.0) * 4.0 *
             (d.theta_max / d.scan_step + 1.0);
    case DesignKind::kUtia:
      return 241.0 * 241.0;
    case DesignKind::kRandom:
    case DesignKind::kLights:
      return static_cast<double>(d.count);
    case DesignKind::kHalfDiff:
      return static_cast<double>(d.rings) * std::ceil(360.0 / d.phi_step) *
             std::ceil(360.0 / d.phi_step) * (d.theta_max / d.theta_step + 1.0);
  }
  return 0.0;
}

void require_finite(double v, const std::string& what) {
  if (!std::isfinite(v)) throw Error(what + " must be finite, got " + format_sig(v, 10));
}

}  // namespace

std::string_view design_kind_name(DesignKind kind) {
  switch (kind) {
    case DesignKind::kGrid:
      return "grid";
    case DesignKind::kPlanes:
      return "planes";
    case DesignKind::kUtia:
      return "utia";
    case DesignKind::kRandom:
      return "random";
    case DesignKind::kHalfDiff:
      return "halfdiff";
    case DesignKind::kLights:
      return "lights";
  }
  return "grid";
}

DesignKind design_kind_from_name(std::string_view name) {
  for (DesignKind k : {DesignKind::kGrid, DesignKind::kPlanes, DesignKind::kUtia,
                       DesignKind::kRandom, DesignKind::kHalfDiff, DesignKind::kLights}) {
    if (design_kind_name(k) == name) return k;
  }
  throw Error("unknown design '" + std::string(name) +
              "' (expected grid, planes, utia, random, halfdiff or lights)");
}

bool design_uses(DesignKind kind, DesignOption option) {
  switch (option) {
    case DesignOption::kThetaStep:
      return kind == DesignKind::kGrid || kind == DesignKind::kPlanes ||
             kind == DesignKind::kHalfDiff;
    case DesignOption::kPhiStep:
      return kind == DesignKind::kGrid || kind == DesignKind::kHalfDiff;
    case DesignOption::kThetaMax:
      return kind != DesignKind::kUtia;
    case DesignOption::kRings:
      return kind == DesignKind::kHalfDiff;
    case DesignOption::kScanStep:
      return kind == DesignKind::kPlanes;
    case DesignOption::kPlanePhiI:
      return kind == DesignKind::kPlanes || kind == DesignKind::kLights;
    case DesignOption::kCount:
      return kind == DesignKind::kRandom || kind == DesignKind::kLights;
    case DesignOption::kLightTheta:
      return kind == DesignKind::kLights;
  }
  return false;
}

void validate(const Design& d) {
  for (auto [v, what] :
       {std::pair{d.theta_step, "design theta step"}, std::pair{d.phi_step, "design phi step"},
        std::pair{d.theta_max, "design theta max"}, std::pair{d.scan_step, "design scan step"},
        std::pair{d.retro_cone, "retro-reflection cone"},
        std::pair{d.theta_ceiling, "theta ceiling"}}) {
    require_finite(v, what);
  }
  if (!(d.theta_step > 0.0))
    throw Error("design theta step must be > 0, got " + format_sig(d.theta_step, 10));
  if (!(d.phi_step > 0.0))
    throw Error("design phi step must be > 0, got " + format_sig(d.phi_step, 10));
  if (!(d.scan_step > 0.0))
    throw Error("design scan step must be > 0, got " + format_sig(d.scan_step, 10));
  if (!(d.theta_max > 0.0 && d.theta_max <= 90.0)) {
    throw Error("design theta max must be in (0, 90] deg, got " + format_sig(d.theta_max, 10));
  }
  if (!(d.theta_ceiling > 0.0 && d.theta_ceiling < 90.0)) {
    throw Error("theta ceiling must be in (0, 90) deg (at 90 the model BRDF is undefined), got " +
                format_sig(d.theta_ceiling, 10));
  }
  if (!(d.retro_cone >= 0.0 && d.retro_cone < 90.0)) {
    throw Error("retro-reflection cone must be in [0, 90) deg, got " +
                format_sig(d.retro_cone, 10));
  }
  if (d.kind == DesignKind::kPlanes) {
    if (d.plane_phi_i.empty()) throw Error("planes design needs at least one light azimuth");
    for (double p : d.plane_phi_i) require_finite(p, "planes light azimuth");
  }
  if (d.kind == DesignKind::kHalfDiff && d.rings == 0) {
    throw Error("halfdiff design needs at least one theta_h ring");
  }
  if (d.kind == DesignKind::kRandom && d.count == 0) {
    throw Error("random design needs a sample count > 0");
  }
  if (d.kind == DesignKind::kLights) {
    if (d.plane_phi_i.empty() || d.light_theta.empty())
      throw Error("lights design needs at least one light polar angle and one light azimuth");
    for (double p : d.plane_phi_i) require_finite(p, "lights design light azimuth");
    for (double t : d.light_theta) {
      if (!(t >= 0.0 && t <= d.theta_ceiling)) {
        throw Error("lights design light polar angle must be in [0, theta ceiling " +
                    format_sig(d.theta_ceiling, 10) + "] deg, got " + format_sig(t, 10));
      }
    }
    if (d.count < d.plane_phi_i.size() * d.light_theta.size()) {
      throw Error("lights design needs a sample count of at least one per light (" +
                  std::to_string(d.plane_phi_i.size() * d.light_theta.size()) + "), got " +
                  std::to_string(d.count));
    }
  }
  if (d.grazing > 0 && d.theta_ceiling <= kGrazingLow) {
    throw Error("grazing samples need theta ceiling above " + format_sig(kGrazingLow, 10) +
                " deg, got " + format_sig(d.theta_ceiling, 10));
  }
  if (expected_regular_count(d) + static_cast<double>(d.grazing) > kMaxSamples) {
    throw Error("design would have more than 1e8 samples; use coarser steps");
  }
}

std::vector<SampleAngles> design_samples(const Design& d, std::uint64_t seed,
                                         const std::function<bool()>& interrupted) {
  validate(d);
  std::vector<SampleAngles> out;
  InterruptPoll poll(interrupted, kSamplesPerAsk);
  RegularCollector regular(d.retro_cone, &out, &poll);
  switch (d.kind) {
    case DesignKind::kGrid: {
      const auto dirs = grid_directions(polar_values(d.theta_step, d.theta_max, d.theta_ceiling),
                                        azimuth_values(d.phi_step));
      for (const auto& l : dirs) {
        for (const auto& v : dirs) regular.add(l[0], l[1], v[0], v[1]);
      }
      break;
    }
    case DesignKind::kPlanes: {
      const auto incidence = polar_values(d.theta_step, d.theta_max, d.theta_ceiling);
      const auto scan = polar_values(d.scan_step, d.theta_max, d.theta_ceiling);
      for (double pi : d.plane_phi_i) {
        for (double ti : incidence) {
          for (double offset : {180.0, 0.0, 90.0, -90.0}) {
            for (double to : scan) regular.add(ti, pi, to, pi + offset);
          }
        }
      }
      break;
    }
    case DesignKind::kUtia: {
      const auto dirs =
          grid_directions(polar_values(15.0, 75.0, d.theta_ceiling), azimuth_values(7.5));
      for (const auto& l : dirs) {
        for (const auto& v : dirs) regular.add(l[0], l[1], v[0], v[1]);
      }
      break;
    }
    case DesignKind::kHalfDiff: {
      const auto phis = azimuth_values(d.phi_step);
      const auto theta_d = polar_values(d.theta_step, d.theta_max, 90.0);
      for (std::size_t k = 0; k < d.rings; ++k) {
        const double th = 90.0 * (k / double(d.rings)) * (k / double(d.rings));
        for (double ph : (th == 0.0 ? std::vector<double>{0.0} : phis)) {
          const Vec3<double> h = direction_from_degrees(th, ph);
          const double ct = std::cos(th * kDegToRad), st = std::sin(th * kDegToRad);
          const double cp = std::cos(ph * kDegToRad), sp = std::sin(ph * kDegToRad);
          for (double td : theta_d) {
            for (double pd : (td == 0.0 ? std::vector<double>{0.0} : phis)) {
              poll.done();  // most geometries may be dropped below
              // L = Rz(phi_h) Ry(theta_h) D, with D the difference direction about H.
              const Vec3<double> dd = direction_from_degrees(td, pd);
              const Vec3<double> ry(ct * dd.x() + st * dd.z(), dd.y(), -st * dd.x() + ct * dd.z());
              const Vec3<double> l(cp * ry.x() - sp * ry.y(), sp * ry.x() + cp * ry.y(), ry.z());
              const Vec3<double> v = 2.0 * h.dot(l) * h - l;
              if (l.z() <= 0.0 || v.z() <= 0.0) continue;
              const double ti = std::acos(std::min(l.z(), 1.0)) * kRadToDeg;
              const double to = std::acos(std::min(v.z(), 1.0)) * kRadToDeg;
              if (ti > d.theta_ceiling || to > d.theta_ceiling) continue;
              regular.add(ti, std::atan2(l.y(), l.x()) * kRadToDeg, to,
                          std::atan2(v.y(), v.x()) * kRadToDeg);
            }
          }
        }
      }
      break;
    }
    case DesignKind::kRandom: {
      RandomStream rng(derived_seed(seed, 1));
      const double cap = std::min(d.theta_max, d.theta_ceiling);
      draw_outside_retro_cone(
          d.count, d.retro_cone,
          [&] {
            SampleAngles s;
            s.theta_i = uniform_polar_in_cap(rng, cap);
            s.phi_i = rng.uniform(0.0, 360.0);
            s.theta_o = uniform_polar_in_cap(rng, cap);
            s.phi_o = rng.uniform(0.0, 360.0);
            return s;
          },
          &out, &poll);
      break;
    }
    case DesignKind::kLights: {
      RandomStream rng(derived_seed(seed, 1));
      const double cap = std::min(d.theta_max, d.theta_ceiling);
      const std::size_t lights = d.light_theta.size() * d.plane_phi_i.size();
      std::size_t k = 0;
      for (double ti : d.light_theta) {
        for (double pi : d.plane_phi_i) {
          const std::size_t share = d.count / lights + (k++ < d.count % lights ? 1 : 0);
          draw_outside_retro_cone(
              share, d.retro_cone,
              [&] {
                SampleAngles s;
                s.theta_i = ti, s.phi_i = pi;
                s.theta_o = uniform_polar_in_cap(rng, cap);
                s.phi_o = rng.uniform(0.0, 360.0);
                return s;
              },
              &out, &poll);
        }
      }
      break;
    }
  }
  if (d.grazing > 0) {
    RandomStream rng(derived_seed(seed, 2));
    const double high = std::min(kGrazingHigh, d.theta_ceiling);
    draw_outside_retro_cone(
        d.grazing, d.retro_cone,
        [&] {
          SampleAngles s;
          s.theta_i = rng.uniform(kGrazingLow, high);
          s.theta_o = rng.uniform(kGrazingLow, high);
          s.phi_i = rng.uniform(0.0, 360.0);
          s.phi_o = wrap_degrees_360(s.phi_i +
                                     rng.uniform(-kGrazingAzimuthSpread, kGrazingAzimuthSpread));
          return s;
        },
        &out, &poll);
  }
  return out;
}

std::string_view outlier_mode_name(OutlierMode mode) {
  return mode == OutlierMode::kMultiply ? "multiply" : "replace";
}

OutlierMode outlier_mode_from_name(std::string_view name) {
  if (name == "multiply") return OutlierMode::kMultiply;
  if (name == "replace") return OutlierMode::kReplace;
  throw Error("unknown outlier mode '" + std::string(name) + "' (expected multiply or replace)");
}

void validate(const Noise& n) {
  for (auto [v, what] :
       {std::pair{n.relative, "relative noise"}, std::pair{n.floor, "noise floor"},
        std::pair{n.photon_gain, "photon gain"}, std::pair{n.outlier_fraction, "outlier fraction"},
        std::pair{n.outlier_factor, "outlier factor"}}) {
    require_finite(v, what);
  }
  if (n.relative < 0.0)
    throw Error("relative noise must be >= 0, got " + format_sig(n.relative, 10));
  if (n.floor < 0.0) throw Error("noise floor must be >= 0, got " + format_sig(n.floor, 10));
  if (n.photon_gain < 0.0)
    throw Error("photon gain must be >= 0, got " + format_sig(n.photon_gain, 10));
  if (!(n.outlier_fraction >= 0.0 && n.outlier_fraction <= 1.0)) {
    throw Error("outlier fraction must be in [0, 1], got " + format_sig(n.outlier_fraction, 10));
  }
  if (!(n.outlier_factor > 0.0)) {
    throw Error("outlier factor must be > 0, got " + format_sig(n.outlier_factor, 10));
  }
}

double noise_sigma(const Noise& n, double f) {
  const double rel = n.relative * f;
  return std::sqrt(rel * rel + n.floor * n.floor + n.photon_gain * std::max(f, 0.0));
}

double RandomStream::uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double RandomStream::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double RandomStream::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1], so the log is finite
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

std::uint64_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  // splitmix64 of the seed offset by the stream number.
  std::uint64_t z = seed + (stream + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Dataset synthesize(const ModelParams& params, const Design& design, const Noise& noise,
                   std::uint64_t seed, SynthesisLog* log,
                   const std::function<bool()>& interrupted) {
  validate(params);
  const BrdfOfDirections brdf = [&params](const Vec3<double>& l, const Vec3<double>& v) {
    std::array<double, kMaxChannels> f = intensity(params, l, v);
    for (int ch = 0; ch < params.channels; ++ch) f[ch] = brdf_from_intensity(f[ch], l.z());
    return f;
  };
  return synthesize(brdf, params.channels, std::string(lobe_name(params.lobe)), design, noise, seed,
                    log, interrupted);
}

Dataset synthesize(const BrdfOfDirections& brdf, int channels, const std::string& model_name,
                   const Design& design, const Noise& noise, std::uint64_t seed, SynthesisLog* log,
                   const std::function<bool()>& interrupted) {
  if (channels != 1 && channels != 3) {
    throw Error("synthetic samples have 1 or 3 channels, not " + std::to_string(channels));
  }
  validate(noise);
  const std::vector<SampleAngles> samples = design_samples(design, seed, interrupted);
  InterruptPoll poll(interrupted, kSamplesPerAsk);

  // True BRDF values first: kReplace outliers need the largest of each channel.
  std::vector<double> truth(samples.size() * channels);
  std::array<double, kMaxChannels> max_truth{0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    poll.done();
    const SampleAngles& s = samples[i];
    const Vec3<double> l = direction_from_degrees(s.theta_i, s.phi_i);
    const Vec3<double> v = direction_from_degrees(s.theta_o, s.phi_o);
    const std::array<double, kMaxChannels> f_all = brdf(l, v);
    for (int ch = 0; ch < channels; ++ch) {
      const double f = f_all[ch];
      truth[i * channels + ch] = f;
      max_truth[ch] = std::max(max_truth[ch], f);
    }
  }

  Dataset data;
  data.channels = channels;
  data.has_sigma = noise.record_sigma;
  data.source = "synthetic " + model_name + " samples, " +
                std::string(design_kind_name(design.kind)) + " design, seed " +
                std::to_string(seed);
  data.reserve(samples.size());
  SynthesisLog local_log;
  RandomStream rng(derived_seed(seed, 3));
  std::array<double, kMaxChannels> values{}, sigmas{};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    poll.done();
    const SampleAngles& s = samples[i];
    for (int ch = 0; ch < channels; ++ch) {
      const double f = truth[i * channels + ch];
      sigmas[ch] = noise_sigma(noise, f);
      values[ch] = f + sigmas[ch] * rng.gaussian();
      if (noise.record_sigma && !(sigmas[ch] > 0.0)) {
        throw Error("sample " + std::to_string(i) + " (theta_i " + format_sig(s.theta_i, 10) +
                    ", phi_i " + format_sig(s.phi_i, 10) + ", theta_o " +
                    format_sig(s.theta_o, 10) + ", phi_o " + format_sig(s.phi_o, 10) +
                    ") has true BRDF " + format_sig(f, 10) +
                    " and noise sigma 0, which a sample file cannot record; add a noise floor");
      }
    }
    if (rng.uniform() < noise.outlier_fraction) {
      local_log.outlier_rows.push_back(i);
      for (int ch = 0; ch < channels; ++ch) {
        values[ch] = noise.outlier_mode == OutlierMode::kMultiply
                         ? values[ch] * noise.outlier_factor
                         : rng.uniform(0.0, max_truth[ch]);
      }
    }
    for (int ch = 0; ch < channels; ++ch) {
      if (values[ch] < 0.0) ++local_log.negative_values;
    }
    data.add_sample(s.theta_i, s.phi_i, s.theta_o, s.phi_o, values.data(), sigmas.data());
  }
  if (log != nullptr) *log = std::move(local_log);
  return data;
}

}  // namespace anisofit
