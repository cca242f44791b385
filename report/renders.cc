#include "report/renders.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>

#include "core/format.h"
#include "core/parallel.h"

namespace anisofit::report {
namespace {

// The luminance shown as white: the 99.8th percentile of the lit pixels of every cell.
double white_point_of(std::vector<float>* lit) {
  if (lit->empty()) return 1.0;
  const std::size_t at = std::min(lit->size() - 1, static_cast<std::size_t>(0.998 * lit->size()));
  std::nth_element(lit->begin(), lit->begin() + at, lit->end());
  return (*lit)[at] > 0.0f ? (*lit)[at] : 1.0;
}

void collect_lit(const Render& r, std::vector<float>* lit) {
  for (int y = 0; y < r.height(); ++y) {
    for (int x = 0; x < r.width(); ++x) {
      if (r.face[r.index(x, y)] == Face::kBackground) continue;
      const float* p = r.image.at(x, y);
      lit->push_back((p[0] + p[1] + p[2]) / 3.0f);
    }
  }
}

const cv::Scalar kBackgroundGrey(48, 48, 48);

// Tone mapped with the shared exposure; the background one fixed dark grey whatever the
// exposure (so that unlit faces, black, stand out from it).
cv::Mat display(const Render& r, double white_point) {
  cv::Mat png = tone_map(r.image, ToneMap{1.0 / white_point, ToneCurve::kClamp});
  for (int y = 0; y < r.height(); ++y) {
    for (int x = 0; x < r.width(); ++x) {
      if (r.face[r.index(x, y)] == Face::kBackground)
        png.at<cv::Vec3b>(y, x) = cv::Vec3b(48, 48, 48);
    }
  }
  return png;
}

cv::Mat difference_image(const Render& reference, const ImageDifference& d) {
  cv::Mat m(reference.height(), reference.width(), CV_8UC3, kBackgroundGrey);
  for (int y = 0; y < reference.height(); ++y) {
    for (int x = 0; x < reference.width(); ++x) {
      const std::size_t i = reference.index(x, y);
      if (reference.face[i] == Face::kBackground) continue;
      m.at<cv::Vec3b>(y, x) = delta_e_colour(d.delta_e[i]);
    }
  }
  return m;
}

std::string pct(double v) { return format_percent(v, "n/a"); }

SceneChoice choose(const Context& ctx, const std::vector<int>& cells,
                   const std::vector<Render>& renders, double white_point, int threads) {
  SceneChoice choice;
  const Selection& sel = ctx.sel;
  choice.reference = sel.selected;
  const auto ref_at = std::find(cells.begin(), cells.end(), sel.selected) - cells.begin();
  const Render& ref = renders[ref_at];
  const int ref_free = sel.candidates[sel.selected].fit.n_free;
  choice.rows.resize(cells.size());
  parallel_for(static_cast<int>(cells.size()), threads, [&](int i) {
    SceneRow& row = choice.rows[i];
    row.candidate = cells[i];
    const Candidate& c = sel.candidates[cells[i]];
    row.compared = c.fit.n_free < ref_free;
    row.difference = compare_renders(ref, renders[i], white_point);
    row.indistinguishable = (row.compared || cells[i] == sel.selected) &&
                            row.difference.delta_e_p99 <= kSceneDeltaE &&
                            row.difference.luminance_error_mean <= kSceneLuminance;
  });
  // The simplest indistinguishable candidate: fewest free parameters, then the report order.
  for (const SceneRow& row : choice.rows) {
    if (!row.indistinguishable) continue;
    if (choice.chosen < 0 ||
        sel.candidates[row.candidate].fit.n_free < sel.candidates[choice.chosen].fit.n_free)
      choice.chosen = row.candidate;
  }
  if (choice.chosen < 0) choice.chosen = sel.selected;

  const Candidate& s = sel.candidates[sel.selected];
  if (sel.selected_model.empty()) {
    // Nothing selected: no scene can need a model the samples do not support.
    choice.chosen = sel.selected;
    choice.sentence =
        "No model is selected, so no model is needed for this scene; the renders "
        "show " +
        s.label + " for reference.";
  } else if (choice.chosen == sel.selected) {
    // The nearest simpler candidate, to say how far it is.
    const SceneRow* nearest = nullptr;
    for (const SceneRow& row : choice.rows) {
      if (!row.compared || row.candidate == sel.selected) continue;
      if (nearest == nullptr || row.difference.delta_e_p99 < nearest->difference.delta_e_p99)
        nearest = &row;
    }
    choice.sentence = "This scene needs " + s.label + ", the model the samples support";
    if (nearest != nullptr) {
      choice.sentence +=
          ": the closest simpler candidate, " + sel.candidates[nearest->candidate].label +
          ", differs visibly (CIEDE2000 " + format_sig(nearest->difference.delta_e_p99, 2) +
          " at the 99th percentile of the lit pixels, mean luminance error " +
          pct(nearest->difference.luminance_error_mean) + ")";
    } else {
      choice.sentence += "; no simpler candidate was fitted";
    }
    choice.sentence += ".";
  } else {
    const SceneRow& row =
        *std::find_if(choice.rows.begin(), choice.rows.end(),
                      [&](const SceneRow& r) { return r.candidate == choice.chosen; });
    choice.sentence = "This scene needs no more than " + sel.candidates[choice.chosen].label +
                      ": under this light and view its render cannot be told from " + s.label +
                      "'s (CIEDE2000 " + format_sig(row.difference.delta_e_p99, 2) +
                      " at the 99th percentile of the lit pixels, mean luminance error " +
                      pct(row.difference.luminance_error_mean) +
                      "), although the samples support " + s.label + ".";
  }
  return choice;
}

}  // namespace

cv::Vec3b delta_e_colour(double delta_e) {
  // NaN (no difference can be told) is drawn as the largest.
  const double t = std::isnan(delta_e) ? 2.0 : std::clamp(delta_e / kSceneDeltaE, 0.0, 2.0);
  // (R, G, B) stops at t = 0, 1, 2.
  static const double kStops[3][3] = {{20, 20, 24}, {240, 200, 40}, {220, 30, 30}};
  const int i = std::min(1, static_cast<int>(t));
  const double f = t - i;
  double c[3];
  for (int k = 0; k < 3; ++k) c[k] = kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k]);
  return cv::Vec3b(static_cast<unsigned char>(std::lround(c[2])),
                   static_cast<unsigned char>(std::lround(c[1])),
                   static_cast<unsigned char>(std::lround(c[0])));
}

RenderSet make_renders(const Context& ctx, const ReportOptions& options,
                       const ProgressFn& progress) {
  RenderSet set;
  set.spec = options.scene;
  set.cells = ctx.order;
  set.light = world_direction(set.spec.light_theta, set.spec.light_phi);
  set.view = world_direction(set.spec.view_theta, set.spec.view_phi);
  RenderOptions ro;
  ro.width = ro.height = options.render_size;
  ro.samples = options.render_samples;
  ro.background = {0.03f, 0.03f, 0.03f};
  ro.interrupted = ctx.in.compare.interrupted;  // a comparison's caller may stop its report too
  Scene scene;
  scene.kind = set.spec.kind;
  Scene sphere;
  sphere.kind = SceneKind::kSphere;
  set.has_sphere = scene.kind != SceneKind::kSphere;
  const bool cylinder_like = scene.kind != SceneKind::kSphere;

  // Every render, and every cell made from one, is independent of the others: made side by
  // side, each into its own place, so the result is the same whatever the thread count.
  const int threads = ctx.in.compare.threads;
  const int n = static_cast<int>(set.cells.size());
  // Data in units far from 1 (values of 1e50, or 1e-50) give radiances a 32-bit pixel cannot
  // hold (or holds as 0): every candidate is rendered times one power of two, exact, that
  // brings the largest intensity bound |ka| + kd + 2 ks c to [1, 2).
  std::vector<ModelParams> shown(n);
  double bound = 0.0;
  for (int i = 0; i < n; ++i) {
    shown[i] = evaluable(ctx.sel.candidates[set.cells[i]]);
    const ModelParams& p = shown[i];
    for (int c = 0; c < p.channels; ++c)
      bound = std::max(bound, std::fabs(p.ka[c]) + p.kd[c] + 2.0 * p.ks[c] * p.s3);
  }
  if (bound > kRenderRange || (bound > 0.0 && bound < 1.0 / kRenderRange)) {
    set.radiance_scale = std::ldexp(1.0, -std::ilogb(bound));
    for (ModelParams& p : shown) {
      for (int c = 0; c < kMaxChannels; ++c) {
        p.ks[c] *= set.radiance_scale, p.kd[c] *= set.radiance_scale;
        p.ka[c] *= set.radiance_scale;
      }
    }
  }
  // Each view's rays traced once, then shaded under every candidate (render/render.h
  // TracedView: the same pixels as tracing them for each), when they take little memory (the
  // default 256 x 256 pixels of 2 x 2 samples: 21 MB a view); a larger render traces its
  // rays as it shades them, in the memory of its image.
  const bool trace_once = traced_view_bytes(ro) <= kTracedViewBudget;
  std::array<TracedView, 2> traced;
  if (trace_once) {
    parallel_for(set.has_sphere ? 2 : 1, threads, [&](int k) {
      traced[k] = trace_view(k == 0 ? scene : sphere, set.light, set.view, ro);
    });
  }
  std::vector<Render> renders(n), spheres(set.has_sphere ? n : 0);
  std::mutex say;
  parallel_for(n + static_cast<int>(spheres.size()), threads, [&](int part) {
    const int i = part % n;
    const Candidate& c = ctx.sel.candidates[set.cells[i]];
    if (part >= n) {
      spheres[i] = trace_once ? render(shown[i], traced[1], ro)
                              : render(shown[i], sphere, set.light, set.view, ro);
      return;
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(say);
      progress("rendering the " + std::string(scene_name(scene.kind)) + " under " + c.label +
               "...");
    }
    renders[i] = trace_once ? render(shown[i], traced[0], ro)
                            : render(shown[i], scene, set.light, set.view, ro);
  });
  if (trace_once) set.traced = std::make_shared<const TracedView>(std::move(traced[0]));
  std::vector<float> lit, lit_sphere;
  for (const Render& r : renders) collect_lit(r, &lit);
  for (const Render& r : spheres) collect_lit(r, &lit_sphere);
  set.white_point = white_point_of(&lit);
  std::vector<RgbImage> linear;
  for (const Render& r : renders) linear.push_back(r.image);
  set.scene_cells.resize(n);
  if (cylinder_like) set.highlights.resize(n);
  std::vector<char> top_uniform(n, 0);  // not vector<bool>: written from several threads
  parallel_for(n, threads, [&](int i) {
    const Render& r = renders[i];
    cv::Mat cell = display(r, set.white_point);
    if (cylinder_like) {
      const CylinderHighlights h = measure_cylinder_highlights(r);
      draw_marks(cell, 0, alpha_marks(r, h));
      set.highlights[i] = h;
      double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
      for (std::size_t p = 0; p < r.lobe.size(); ++p) {
        if (r.face[p] != Face::kTop || !(r.lobe[p] > 0.0)) continue;
        lo = std::min(lo, r.lobe[p]), hi = std::max(hi, r.lobe[p]);
      }
      top_uniform[i] = hi > 0.0 && hi - lo <= 1e-9 * hi;
    }
    set.scene_cells[i] = cell;
  });
  if (cylinder_like) set.top_uniform.assign(top_uniform.begin(), top_uniform.end());
  set.scene = hstack(linear);

  set.choice = choose(ctx, set.cells, renders, set.white_point, threads);
  set.difference_cells.resize(n);
  parallel_for(n, threads, [&](int i) {
    set.difference_cells[i] = difference_image(renders[i], set.choice.rows[i].difference);
  });
  for (SceneRow& row : set.choice.rows) row.difference.delta_e.clear();

  if (set.has_sphere) {
    set.sphere_white_point = white_point_of(&lit_sphere);
    std::vector<RgbImage> sl;
    for (const Render& r : spheres) sl.push_back(r.image);
    set.sphere_cells.resize(n);
    parallel_for(n, threads,
                 [&](int i) { set.sphere_cells[i] = display(spheres[i], set.sphere_white_point); });
    set.sphere = hstack(sl);
  }
  return set;
}

RendererCells make_renderer_cells(const Context& ctx, const ReportOptions& options,
                                  const RenderSet& set, const MicrofacetMaterial& material) {
  RenderOptions ro;
  ro.width = ro.height = options.render_size;
  ro.samples = options.render_samples;
  ro.background = {0.03f, 0.03f, 0.03f};
  ro.interrupted = ctx.in.compare.interrupted;
  Scene scene;
  scene.kind = set.spec.kind;
  ModelParams model = evaluable(ctx.sel.candidates[ctx.sel.selected]);
  MicrofacetMaterial shown = material;
  for (int c = 0; c < kMaxChannels; ++c) {
    model.ka[c] = 0.0;
    model.ks[c] *= set.radiance_scale, model.kd[c] *= set.radiance_scale;
    shown.ks[c] *= set.radiance_scale, shown.kd[c] *= set.radiance_scale;
  }
  const Render a =
      set.traced ? render(model, *set.traced, ro) : render(model, scene, set.light, set.view, ro);
  const Render b =
      set.traced ? render(shown, *set.traced, ro) : render(shown, scene, set.light, set.view, ro);
  RendererCells out;
  out.model = display(a, set.white_point);
  out.material = display(b, set.white_point);
  out.stats = compare_renders(a, b, set.white_point);
  out.difference = difference_image(a, out.stats);
  out.stats.delta_e.clear();
  return out;
}

}  // namespace anisofit::report
