// A model as measured-data tables: the UTIA .bin grid and the MERL binary grid (io/utia.h,
// io/merl.h), so viewers and renderers that load measured data show the model.
//
// The BRDF tabulated is the model's intensity / cos theta_i (1/sr, docs/models.md); a
// one-channel model fills R, G and B alike.
#pragma once

#include <string>

#include "brdf/params.h"
#include "io/merl.h"
#include "io/utia.h"

namespace anisofit {

// BRDF of `params` at light (theta_i, phi_i) and view (theta_o, phi_o), degrees; 0 where
// either direction is at or below the surface.
BrdfTable model_brdf_table(const ModelParams& params);

// Write the tables atomically; throw Error (nothing written) as the writers do. A UTIA path
// ending in .exr (any case) gets the OpenEXR image of the table, any other the .bin.
bool is_exr_path(const std::string& path);
void tabulate_utia(const std::string& path, const ModelParams& params);
void tabulate_merl(const std::string& path, const ModelParams& params, const MerlGrid& grid = {});

}  // namespace anisofit
