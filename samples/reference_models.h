// Reference reflection models other than T and O, as small sample generators: data made by a
// model the fitter does not have, to see what T and O do with it (docs/stability.md).
//
// Both are anisotropic microfacet-style lobes in the half vector H, in the local frame of
// brdf/frame.h, with the scratch direction turned by psi about N: hu = H.M, hv = H.(N x M),
// hw = H.N, M = (cos psi, sin psi, 0). Values are BRDFs f in 1/sr, zero unless the light and
// the view are both above the surface (l.z > 0 and v.z > 0). One channel.
//
// Ward anisotropic (G. J. Ward, "Measuring and modeling anisotropic reflection",
// SIGGRAPH 1992, eq. 5; alpha_x along the scratches M, alpha_y across):
//   f = rho_d / pi + rho_s exp(-tan^2 theta_h (cos^2 phi_h / alpha_x^2 + sin^2 phi_h / alpha_y^2))
//                    / (4 pi alpha_x alpha_y sqrt(cos theta_i cos theta_o))
//   with tan^2 theta_h (cos^2 phi_h/ax^2 + sin^2 phi_h/ay^2) = (hu^2/ax^2 + hv^2/ay^2) / hw^2.
//   Its specular lobe reflects about rho_s of a normal beam for small alphas (the
//   normalisation is exact to first order in alpha^2).
//
// Anisotropic GGX (Trowbridge and Reitz, J. Opt. Soc. Am. 65(5), 1975; B. Walter et al.,
// "Microfacet models for refraction through rough surfaces", EGSR 2007; the anisotropic
// form and Smith's height-correlated masking-shadowing from E. Heitz, "Understanding the
// masking-shadowing function in microfacet-based BRDFs", JCGT 3(2), 2014):
//   D(h)   = 1 / (pi ax ay (hu^2/ax^2 + hv^2/ay^2 + hw^2)^2)        (integral of D cos theta_h = 1)
//   Lambda(w) = (-1 + sqrt(1 + (ax^2 wu^2 + ay^2 wv^2) / ww^2)) / 2
//   G2(l, v)  = 1 / (1 + Lambda(l) + Lambda(v))
//   f = kd / pi + ks D(h) G2(l, v) / (4 cos theta_i cos theta_o)     (Fresnel taken as 1: ks
//                                                                      is the reflectance)
//
// The lobes' half widths at half maximum, in the half vector, are where a model T fit of such
// data should put a/c and b/c (docs/models.md: a/c and b/c are the tangents of T's half
// widths): Ward's exponent falls to 1/2 at tan theta_h = alpha sqrt(ln 2); GGX's D (without
// its cos^4 theta_h factor, as T's chord) at tan theta_h = alpha sqrt(sqrt(2) - 1).
#pragma once

#include <cstdint>

#include "brdf/frame.h"
#include "samples/dataset.h"
#include "samples/synthetic.h"

namespace anisofit {

struct WardParams {
  double rho_d = 0.1;     // diffuse reflectance, >= 0
  double rho_s = 0.2;     // specular reflectance, >= 0
  double alpha_x = 0.05;  // slope spread along the scratches, > 0
  double alpha_y = 0.15;  // slope spread across the scratches, > 0
  double psi = 0.0;       // scratch direction, radians
};

struct GgxParams {
  double kd = 0.1;        // diffuse reflectance, >= 0
  double ks = 0.5;        // specular reflectance (Fresnel 1), >= 0
  double alpha_x = 0.05;  // roughness along the scratches, > 0
  double alpha_y = 0.15;  // roughness across the scratches, > 0
  double psi = 0.0;       // radians
};

// Refuse NaN, infinite or out-of-range parameters, naming the parameter. Throw Error.
void validate(const WardParams& p);
void validate(const GgxParams& p);

// BRDF (1/sr) for unit local directions l and v.
double ward_brdf(const WardParams& p, const Vec3<double>& l, const Vec3<double>& v);
double ggx_brdf(const GgxParams& p, const Vec3<double>& l, const Vec3<double>& v);

// The GGX pieces, for tests: the distribution of facet normals (1/sr) and Smith's
// Lambda for a unit direction w, in the local frame, scratch direction psi.
double ggx_ndf(const GgxParams& p, const Vec3<double>& h);
double ggx_lambda(const GgxParams& p, const Vec3<double>& w);

// Tangent of the half width at half maximum of the lobe in the half vector, along (x) or
// across (y) the scratches: the model T shape ratios a/c and b/c that match it.
double ward_half_width_tangent(double alpha);
double ggx_half_width_tangent(double alpha);

// Samples of the model under a design and noise model, exactly as synthesize() makes them
// for T and O (same designs, noise, seeds and log). Validates the parameters.
Dataset synthesize_ward(const WardParams& p, const Design& design, const Noise& noise,
                        std::uint64_t seed, SynthesisLog* log = nullptr);
Dataset synthesize_ggx(const GgxParams& p, const Design& design, const Noise& noise,
                       std::uint64_t seed, SynthesisLog* log = nullptr);

}  // namespace anisofit
