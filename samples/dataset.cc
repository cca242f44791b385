#include "samples/dataset.h"

#include <cassert>
#include <string>

#include "core/memory.h"

namespace anisofit {

void Dataset::reserve(std::size_t n) {
  const int arrays = 13 + channels * (has_sigma ? 2 : 1);
  const std::string what =
      "one of the " + std::to_string(arrays) + " arrays of " + std::to_string(n) + " samples (" +
      byte_size_text(static_cast<double>(n) * arrays * sizeof(double)) + " in all)";
  for (auto* v :
       {&theta_i, &phi_i, &theta_o, &phi_o, &lx, &ly, &lz, &vx, &vy, &vz, &hx, &hy, &hz}) {
    reserve_huge(*v, n, what);
  }
  for (int ch = 0; ch < channels; ++ch) {
    reserve_huge(brdf[ch], n, what);
    if (has_sigma) reserve_huge(sigma[ch], n, what);
  }
}

void Dataset::add_sample(double ti, double pi, double to, double po, const double* values,
                         const double* sigmas) {
  for (auto* v :
       {&theta_i, &phi_i, &theta_o, &phi_o, &lx, &ly, &lz, &vx, &vy, &vz, &hx, &hy, &hz}) {
    v->emplace_back();
  }
  for (int ch = 0; ch < channels; ++ch) {
    brdf[ch].emplace_back();
    if (has_sigma) sigma[ch].emplace_back();
  }
  set_sample(size() - 1, ti, pi, to, po, values, sigmas);
}

void Dataset::set_sample(std::size_t i, double ti, double pi, double to, double po,
                         const double* values, const double* sigmas) {
  assert(i < size());
  assert(values != nullptr);
  assert(!has_sigma || sigmas != nullptr);
  const Vec3<double> l = direction_from_degrees(ti, pi);
  const Vec3<double> v = direction_from_degrees(to, po);
  const Vec3<double> h = half_vector(l, v);
  theta_i[i] = ti, phi_i[i] = pi, theta_o[i] = to, phi_o[i] = po;
  lx[i] = l.x(), ly[i] = l.y(), lz[i] = l.z();
  vx[i] = v.x(), vy[i] = v.y(), vz[i] = v.z();
  hx[i] = h.x(), hy[i] = h.y(), hz[i] = h.z();
  for (int ch = 0; ch < channels; ++ch) {
    brdf[ch][i] = values[ch];
    if (has_sigma) sigma[ch][i] = sigmas[ch];
  }
}

Dataset Dataset::subset(const std::vector<std::size_t>& indices) const {
  Dataset out;
  out.channels = channels;
  out.has_sigma = has_sigma;
  out.sigma_estimated = sigma_estimated;
  out.source = source;
  out.isotropic = isotropic;
  out.reserve(indices.size());
  // A gather into arrays sized once: no capacity check per element, as push_back has.
  const std::size_t n = indices.size();
  const std::size_t* const index = indices.data();
  auto copy = [&](const std::vector<double>& from, std::vector<double>& to) {
    to.resize(n);
    const double* const values = from.data();
    double* const target = to.data();
    for (std::size_t k = 0; k < n; ++k) target[k] = values[index[k]];
  };
  copy(theta_i, out.theta_i), copy(phi_i, out.phi_i), copy(theta_o, out.theta_o);
  copy(phi_o, out.phi_o);
  copy(lx, out.lx), copy(ly, out.ly), copy(lz, out.lz);
  copy(vx, out.vx), copy(vy, out.vy), copy(vz, out.vz);
  copy(hx, out.hx), copy(hy, out.hy), copy(hz, out.hz);
  for (int ch = 0; ch < channels; ++ch) {
    copy(brdf[ch], out.brdf[ch]);
    if (has_sigma) copy(sigma[ch], out.sigma[ch]);
  }
  return out;
}

}  // namespace anisofit
