#include "samples/reference_models.h"

#include <array>
#include <cmath>
#include <string>

#include "core/angles.h"
#include "core/error.h"
#include "core/format.h"

namespace anisofit {
namespace {

// Components of a unit local direction along the scratches M, across them N x M, and N.
struct ScratchFrame {
  double u, v, w;
};

ScratchFrame in_scratch_frame(const Vec3<double>& d, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
}

void check(bool ok, const char* model, const char* name, double value, const char* need) {
  if (!ok) {
    throw Error(std::string(model) + " parameter " + name + " = " + format_sig(value) +
                " is out of range (" + need + ")");
  }
}

void validate_common(const char* model, double diffuse, const char* diffuse_name, double specular,
                     const char* specular_name, double ax, double ay, double psi) {
  check(std::isfinite(diffuse) && diffuse >= 0.0, model, diffuse_name, diffuse, "finite, >= 0");
  check(std::isfinite(specular) && specular >= 0.0, model, specular_name, specular, "finite, >= 0");
  check(std::isfinite(ax) && ax > 0.0, model, "alpha_x", ax, "finite, > 0");
  check(std::isfinite(ay) && ay > 0.0, model, "alpha_y", ay, "finite, > 0");
  check(std::isfinite(psi), model, "psi", psi, "finite");
}

}  // namespace

void validate(const WardParams& p) {
  validate_common("ward", p.rho_d, "rho_d", p.rho_s, "rho_s", p.alpha_x, p.alpha_y, p.psi);
}

void validate(const GgxParams& p) {
  validate_common("ggx", p.kd, "kd", p.ks, "ks", p.alpha_x, p.alpha_y, p.psi);
}

double ward_brdf(const WardParams& p, const Vec3<double>& l, const Vec3<double>& v) {
  if (!(l.z() > 0.0) || !(v.z() > 0.0)) return 0.0;
  const ScratchFrame h = in_scratch_frame(half_vector(l, v), p.psi);
  if (!(h.w > 0.0)) return p.rho_d / kPi;
  const double exponent =
      (h.u * h.u / (p.alpha_x * p.alpha_x) + h.v * h.v / (p.alpha_y * p.alpha_y)) / (h.w * h.w);
  const double lobe =
      std::exp(-exponent) / (4.0 * kPi * p.alpha_x * p.alpha_y * std::sqrt(l.z() * v.z()));
  return p.rho_d / kPi + p.rho_s * lobe;
}

double ggx_ndf(const GgxParams& p, const Vec3<double>& h_local) {
  const ScratchFrame h = in_scratch_frame(h_local, p.psi);
  if (!(h.w > 0.0)) return 0.0;
  const double q =
      h.u * h.u / (p.alpha_x * p.alpha_x) + h.v * h.v / (p.alpha_y * p.alpha_y) + h.w * h.w;
  return 1.0 / (kPi * p.alpha_x * p.alpha_y * q * q);
}

double ggx_lambda(const GgxParams& p, const Vec3<double>& w_local) {
  const ScratchFrame w = in_scratch_frame(w_local, p.psi);
  const double t2 =
      (p.alpha_x * p.alpha_x * w.u * w.u + p.alpha_y * p.alpha_y * w.v * w.v) / (w.w * w.w);
  return 0.5 * (std::sqrt(1.0 + t2) - 1.0);
}

double ggx_brdf(const GgxParams& p, const Vec3<double>& l, const Vec3<double>& v) {
  if (!(l.z() > 0.0) || !(v.z() > 0.0)) return 0.0;
  const double g2 = 1.0 / (1.0 + ggx_lambda(p, l) + ggx_lambda(p, v));
  const double d = ggx_ndf(p, half_vector(l, v));
  return p.kd / kPi + p.ks * d * g2 / (4.0 * l.z() * v.z());
}

double ward_half_width_tangent(double alpha) { return alpha * std::sqrt(std::log(2.0)); }

double ggx_half_width_tangent(double alpha) { return alpha * std::sqrt(std::sqrt(2.0) - 1.0); }

Dataset synthesize_ward(const WardParams& p, const Design& design, const Noise& noise,
                        std::uint64_t seed, SynthesisLog* log) {
  validate(p);
  const BrdfOfDirections f = [&p](const Vec3<double>& l, const Vec3<double>& v) {
    return std::array<double, kMaxChannels>{ward_brdf(p, l, v), 0.0, 0.0};
  };
  return synthesize(f, 1, "ward", design, noise, seed, log);
}

Dataset synthesize_ggx(const GgxParams& p, const Design& design, const Noise& noise,
                       std::uint64_t seed, SynthesisLog* log) {
  validate(p);
  const BrdfOfDirections f = [&p](const Vec3<double>& l, const Vec3<double>& v) {
    return std::array<double, kMaxChannels>{ggx_brdf(p, l, v), 0.0, 0.0};
  };
  return synthesize(f, 1, "ggx", design, noise, seed, log);
}

}  // namespace anisofit
