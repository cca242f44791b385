// The renders of a comparison report and the model a scene needs.
//
// The scene (ReportOptions::scene: the brushed cylinder of the paper's figure 10 by default,
// or a disk or sphere, at a given distant light and eye) is rendered under every candidate,
// in the report's one order, with one exposure for every cell (the 99.8th percentile of the
// lit pixels is white, clamped), so brightness compares across models; a sphere brushed
// straight is rendered under the same candidates when the scene is not itself the sphere.
//
// The model the scene needs: every candidate simpler than the selected one (fewer free
// parameters; the selected one is the best-supported model, the reference) is compared with
// it on the scene
// (render/image_compare.h): relative luminance error and CIEDE2000, mean and 99th
// percentile over the lit pixels. A candidate is indistinguishable when
//   CIEDE2000 p99 <= kSceneDeltaE  and  mean relative luminance error <= kSceneLuminance,
// and the scene's model is the simplest indistinguishable candidate (fewest free
// parameters; the selected one itself when no simpler one is).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "render/highlight.h"
#include "render/image_compare.h"
#include "render/render.h"
#include "report/context.h"

namespace anisofit::report {

inline constexpr double kSceneDeltaE = 2.0;      // CIEDE2000, 99th percentile of lit pixels
inline constexpr double kSceneLuminance = 0.02;  // mean relative luminance error

struct SceneRow {
  int candidate = -1;
  ImageDifference difference;  // against the reference (zero for the reference itself)
  bool compared = false;       // simpler than the reference
  bool indistinguishable = false;
};

struct SceneChoice {
  int reference = -1;          // the selected candidate
  int chosen = -1;             // the simplest indistinguishable candidate
  std::vector<SceneRow> rows;  // one per render cell
  std::string sentence;        // why, in words
};

struct RenderSet {
  SceneSpec spec;
  std::vector<int> cells;  // candidate indices, the report's order
  Vec3<double> light, view;
  double white_point = 1.0;  // scene luminance shown as white
  // The renders' radiance is the models' times this: 1, unless the models' values are beyond
  // the range a 32-bit pixel holds well (kRenderRange), when a power of two brings them to
  // about 1. The page and the scene's comparisons depend on ratios only; the EXRs hold the
  // scaled values.
  double radiance_scale = 1.0;
  RgbImage scene;                         // every cell side by side (linear)
  std::vector<cv::Mat> scene_cells;       // tone mapped, one per cell (the page's only copy)
  std::vector<cv::Mat> difference_cells;  // one per cell
  bool has_sphere = false;
  RgbImage sphere;
  std::vector<cv::Mat> sphere_cells;
  double sphere_white_point = 1.0;
  // Cylinder and disk scenes: the highlights of each cell (docs/models.md claim 1).
  std::vector<CylinderHighlights> highlights;
  // The lobe is the same all over the top face (an isotropic lobe: a = b makes it depend on
  // the normal's angle to H alone), so the "highlights" measured there mean nothing.
  std::vector<bool> top_uniform;
  SceneChoice choice;
  // The scene's rays, traced once for every candidate and the renderer's material.
  std::shared_ptr<const TracedView> traced;
};

inline constexpr double kRenderRange = 1e30;
// The memory a report's view may take traced once (render/render.h TracedView), in bytes.
inline constexpr std::size_t kTracedViewBudget = std::size_t{64} << 20;

RenderSet make_renders(const Context& ctx, const ReportOptions& options,
                       const ProgressFn& progress);

// The report's scene under the selected model (its ambient term left out: no part of a BRDF)
// and under the renderer's material fitted to it (export/material_choice.h), tone mapped with
// the scene's exposure, and their CIEDE2000 difference (colours of delta_e_colour).
struct RendererCells {
  cv::Mat model, material, difference;
  ImageDifference stats;  // the material against the model
};
RendererCells make_renderer_cells(const Context& ctx, const ReportOptions& options,
                                  const RenderSet& set, const MicrofacetMaterial& material);

// The colour of a CIEDE2000 difference in the difference images: near black at 0, yellow at
// kSceneDeltaE, red at twice that and above (B, G, R).
cv::Vec3b delta_e_colour(double delta_e);

}  // namespace anisofit::report
