// Internal units of a fit, so that its result does not depend on the data's units or on the
// gauge's value (docs/fitting.md, "Units").
//
// The solver works on intensities divided by F (the root mean square of the usable data,
// problem.h intensity_scale) and in the gauge value 1 (c = 1, or ks = 1 for a ks gauge). Both
// are exact reparametrisations: the lobe is homogeneous of degree 1 in its semi-axes
// (docs/models.md, "Gauge") and the model is linear in ks, kd, ka, so
//     s_user = shape * s,   ks_user = specular * ks,   kd_user = F kd,   ka_user = F ka,
// with shape * specular = F, give the same intensities times F. Tolerances, bounds, the rank
// test and the starting grid then see a problem of the same size whatever the units.
#pragma once

#include "fit/options.h"
#include "fit/result.h"
#include "samples/dataset.h"

namespace anisofit {

struct FitScaling {
  double intensity = 1.0;  // F
  double shape = 1.0;      // s_user / s_internal
  double specular = 1.0;   // ks_user / ks_internal
};

// F from the data (1 for log residuals, which depend on the units by their definition) and
// the factors of the gauge. Throws Error for a value or sigma that is not finite.
FitScaling fit_scaling(const Dataset& data, const FitOptions& options);

// The options in internal units: gauge value 1, --init values and (without sigma, where the
// residuals are in intensity units) the robust loss's scale divided by their factors.
FitOptions internal_options(const FitOptions& options, const FitScaling& scaling, bool has_sigma);

// Parameters, values, standard errors, invariants and cost of an internal result in the
// user's units.
void to_user_units(const FitScaling& scaling, bool has_sigma, FitResult* result);

}  // namespace anisofit
