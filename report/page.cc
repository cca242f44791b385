#include "report/page.h"

#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/parallel.h"
#include "report/density.h"
#include "report/page_template.h"
#include "report/verdict.h"

namespace anisofit {

namespace report {
namespace {

std::string esc(std::string_view s) { return html_escape(s); }

// The sample file's own name, without its folders ("-" for standard input as it is).
std::string data_file_name(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  return name.empty() ? path : name;
}

std::string sig(double v, int digits = 2) { return format_sig(v, digits, "n/a"); }
std::string deg(double v) { return format_sig(v, 3, "n/a") + "&deg;"; }

std::string legend_html(const std::vector<charts::LegendEntry>& entries) {
  if (entries.empty()) return {};
  std::string h = "<ul class=\"legend\">";
  for (const charts::LegendEntry& e : entries) {
    h += "<li>" + charts::legend_symbol(e).element(e.name, "symbol") + "<span>" + esc(e.name) +
         "</span></li>";
  }
  return h + "</ul>\n";
}

std::string figure_html(const PageFigure& f, const std::string& caption_html) {
  const charts::Figure& fig = f.figure;
  std::string h = "<figure id=\"" + f.id + "\">\n";
  if (!fig.title.empty()) h += "<p class=\"figtitle\">" + esc(fig.title) + "</p>\n";
  if (!fig.subtitle.empty()) h += "<p class=\"figsub\">" + esc(fig.subtitle) + "</p>\n";
  h += "<a class=\"open\" href=\"" + esc(f.file) + "\" title=\"open " + esc(f.file) +
       " at full size\"><div class=\"panels" + (fig.panels.size() == 1 ? " one" : "") + "\">";
  // With panels of its own for a narrow screen, the figure holds both sets; the stylesheet
  // shows one.
  const bool two = !fig.narrow_panels.empty();
  for (const svg::Canvas& panel : fig.panels)
    h += panel.element(fig.title.empty() ? f.file : fig.title, two ? "chart wide" : "chart");
  for (const svg::Canvas& panel : fig.narrow_panels)
    h += panel.element(fig.title.empty() ? f.file : fig.title, "chart narrow");
  if (fig.colour_bar.width() > 0) h += fig.colour_bar.element("colour scale", "chart bar");
  h += "</div></a>\n" + legend_html(fig.legend);
  h += "<figcaption>" + caption_html + " <span class=\"open-hint meta\">(<a href=\"" + esc(f.file) +
       "\">" + esc(f.file) + "</a>, full size)</span></figcaption>\n</figure>\n";
  return h;
}

// One cell per candidate, each image inline (its only copy: no PNG is written beside the
// page). A click on a cell enlarges it over the page (CSS :target, no script); a click
// anywhere on the enlarged view closes it.
std::string cells_html(const Context& ctx, const std::vector<int>& cells,
                       const std::vector<cv::Mat>& images, const std::string& id,
                       const std::string& what, int highlight) {
  // The PNGs encoded side by side (most of the page's time is theirs).
  const std::size_t n = std::min(cells.size(), images.size());
  std::vector<std::string> uris(n);
  parallel_for(static_cast<int>(n), ctx.in.compare.threads,
               [&](int i) { uris[i] = png_data_uri(images[i]); });
  std::string h = "<div class=\"cells\">";
  for (std::size_t i = 0; i < n; ++i) {
    const std::string label = ctx.display(cells[i]);
    const std::string cell_id = id + "-" + std::to_string(i + 1);
    h += std::string("<figure class=\"cell") + (cells[i] == highlight ? " chosen" : "") +
         "\" id=\"" + esc(cell_id) + "\"><a href=\"#" + esc(cell_id) +
         "\" title=\"enlarge\"><img alt=\"" + esc(what + ": " + label) + "\" src=\"" + uris[i] +
         "\" width=\"" + std::to_string(images[i].cols) + "\" height=\"" +
         std::to_string(images[i].rows) + "\"></a><a class=\"close\" href=\"#" + esc(id) +
         "\" title=\"close\">&times;</a><figcaption>" + esc(label) + "</figcaption></figure>";
  }
  return h + "</div>\n";
}

std::string table_open(const std::string& head) {
  return "<div class=\"scroll\"><table>\n<tr>" + head + "</tr>\n";
}
const char* kTableClose = "</table></div>\n";

std::string row_open(const Context& ctx, int k) {
  return k == ctx.sel.selected ? "<tr class=\"selected\">" : "<tr>";
}

const PageFigure& figure_by_id(const PageInput& in, const std::string& id) {
  for (const PageFigure& f : in.figures) {
    if (f.id == id) return f;
  }
  throw Error("internal: no figure " + id);
}

std::string face_cell(const FaceHighlight& f, bool alpha_defined) {
  if (!f.found) return "not found";
  std::string s = format_fixed(f.theta_deg, 1) + "&deg;";
  if (alpha_defined) {
    s += " (claim " + format_fixed(f.expected_deg, 1) + "&deg;, error " +
         (f.error_deg >= 0 ? "+" : "") + format_fixed(f.error_deg, 1) + "&deg;; pixel " +
         format_fixed(f.pixel_angle_deg, 1) + "&deg;)";
  }
  return s;
}

void verdict_box(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Selection& sel = ctx.sel;
  const SceneChoice& sc = in.renders->choice;
  h << "<section class=\"verdict\" id=\"verdict\">\n";
  h << "<p class=\"words\">";
  for (std::size_t i = 0; i < in.verdict.size(); ++i) h << (i ? " " : "") << esc(in.verdict[i]);
  h << "</p>\n<p class=\"scene\"><b>The scene:</b> " << esc(sc.sentence) << " <a href=\"#scene\">"
    << "Renders</a>.</p>\n";
  if (sel.selected_model.empty()) {
    h << "<p class=\"meta\">Selected by BIC: <b>none</b> ("
      << esc(sel.candidates[sel.selected].label)
      << " is shown for reference). <a href=\"#evidence\">The evidence</a>.</p>\n";
  } else {
    h << "<p class=\"meta\">Selected by BIC: <b>" << esc(sel.candidates[sel.selected].label)
      << "</b> (the lowest BIC, a simpler candidate preferred within &Delta;BIC "
      << format_sig(kBicIndifference, 2) << "). <a href=\"#evidence\">The evidence</a>.</p>\n";
  }
  h << "</section>\n";
}

void evidence_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Selection& sel = ctx.sel;
  h << "<h2 id=\"evidence\">The evidence</h2>\n<p>" << esc(report::selection_reason(sel))
    << "</p>\n<ul>\n";
  for (std::size_t i = 1; i < in.summary.size(); ++i) {
    std::string line = in.summary[i];
    for (std::size_t at = line.find(" +- "); at != std::string::npos; at = line.find(" +- ", at))
      line.replace(at, 4, " \u00b1 ");
    h << "<li>" << esc(line) << "</li>\n";
  }
  h << "</ul>\n";
  h << table_open(
      "<th>model</th><th>free</th><th>RMSE</th><th>held-out RMSE</th><th>AIC</th><th>BIC</th>"
      "<th>&Delta;BIC</th><th>converged</th><th>seconds</th>");
  for (int k : ctx.order) {
    const Candidate& c = sel.candidates[k];
    const char* mark = sel.selected_model.empty() ? " (shown)" : " (selected)";
    h << row_open(ctx, k) << "<td>" << esc(c.label) << (k == sel.selected ? mark : "")
      << (k == ctx.rival ? " (main rival)" : "") << "</td><td class=\"num\">" << c.fit.n_free
      << "</td><td class=\"num\">" << sig(c.fit.rmse) << "</td><td class=\"num\">"
      << (std::isfinite(c.heldout_rmse)
              ? sig(c.heldout_rmse) + " &plusmn; " + sig(c.heldout_stderr, 1)
              : std::string("n/a"))
      << "</td><td class=\"num\">" << format_rounded(c.fit.aic) << "</td><td class=\"num\">"
      << format_rounded(c.fit.bic) << "</td><td class=\"num\">" << format_rounded(c.delta_bic)
      << "</td><td>" << (c.fit.converged ? "yes" : "<span class=\"warn\">no</span>")
      << "</td><td class=\"num\">" << format_fixed(c.fit.seconds, 2) << "</td></tr>\n";
  }
  h << kTableClose
    << "<p class=\"meta\">RMSE in intensity units (I = f cos &theta;<sub>i</sub>), unweighted, "
       "over all channels, two significant digits. Held-out RMSE: refits on k&minus;1 folds "
       "predicting the remaining one, &plusmn; the standard error over folds. AIC, BIC and "
       "&Delta;BIC (BIC &minus; the lowest) to two significant digits; report.json has them in "
       "full.</p>\n";
}

void dataset_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Dataset& d = ctx.data;
  h << "<h2 id=\"data\">The dataset</h2>\n<div class=\"scroll\"><table>\n"
    << "<tr><th>file</th><td><code>" << esc(ctx.in.data_path) << "</code></td></tr>\n";
  if (!in.options->command_line.empty()) {
    h << "<tr><th>made by</th><td><code>" << esc(in.options->command_line) << "</code></td></tr>\n";
  }
  h << "<tr><th>samples</th><td class=\"num\">" << d.size() << "</td></tr>\n"
    << "<tr><th>channels</th><td>" << d.channels << (d.channels == 3 ? " (R, G, B)" : "")
    << "</td></tr>\n"
    << "<tr><th>sigma in the file</th><td>" << (d.has_sigma ? "yes" : "no") << "</td></tr>\n";
  auto range_row = [&](const char* name, const std::vector<double>& v) {
    if (v.empty()) return;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    h << "<tr><th>" << name << "</th><td>" << format_sig(*lo, 4) << "&deg; to "
      << format_sig(*hi, 4) << "&deg;</td></tr>\n";
  };
  range_row("&theta;<sub>i</sub>", d.theta_i);
  range_row("&theta;<sub>o</sub>", d.theta_o);
  range_row("&phi;<sub>i</sub>", d.phi_i);
  range_row("&phi;<sub>o</sub>", d.phi_o);
  for (Region r : kRegions) {
    h << "<tr><th>" << region_name(r) << "</th><td class=\"num\">"
      << ctx.region_count[static_cast<int>(r)] << "</td></tr>\n";
  }
  h << kTableClose;
  h << "<p>Regions: <b>grazing_same_side</b> &theta;<sub>i</sub>, &theta;<sub>o</sub> &ge; 70&deg; "
       "and |&phi;<sub>o</sub> &minus; &phi;<sub>i</sub>| &le; 60&deg; (light and eye low on the "
       "same side, where model O is exactly 0 and model T is not); <b>specular</b> eye within "
       "10&deg; of the mirror direction; <b>retro</b> eye within 10&deg; of the light; "
       "<b>other</b> the rest. &phi; = 0 is the nominal scratch direction.</p>\n";
  for (const std::string& w : ctx.data_notes()) h << "<p class=\"warn\">" << esc(w) << "</p>\n";
  h << figure_html(
      figure_by_id(in, "coverage"),
      "Where the samples are. Left: incidence against view polar angle. Right: view "
      "directions about the light&rsquo;s azimuth (radius &theta;<sub>o</sub>, angle "
      "&phi;<sub>o</sub> &minus; &phi;<sub>i</sub>). Shaded: the grazing_same_side "
      "region (on the left only the polar part of the condition; a dot&rsquo;s colour "
      "gives its region). " +
          std::string(aggregated(d.size()) ? "Over " + std::to_string(kAggregateAbove) +
                                                 " samples, binned: each pixel a cell of samples, "
                                                 "coloured as its rarest region, deeper for more."
                                           : "Hover a grazing sample for its angles."));
}

// compare --free light-scale: the scales every candidate's data were divided by.
void light_scales_table(std::ostringstream& h, const Selection& sel) {
  if (sel.light_scales.empty()) return;
  h << "<h3>Light scales</h3>\n<p>One scale per fixed light (measured / true, the brightest "
       "held at 1), estimated once by "
    << esc(sel.light_scale_label) << " with the scales free (" << sel.light_scale_rounds
    << (sel.light_scale_rounds == 1 ? " fit" : " fits")
    << "). Every candidate and fold was fitted to the data with each light divided by its "
       "scale; each candidate&rsquo;s standard errors include the scales&rsquo; uncertainty, "
       "and its BIC counts them.</p>\n"
    << table_open(
           "<th>&theta;<sub>i</sub></th><th>&phi;<sub>i</sub></th><th>samples</th>"
           "<th>scale</th>");
  for (const LightScale& l : sel.light_scales) {
    h << "<tr><td class=\"num\">" << deg(l.theta_i_deg) << "</td><td class=\"num\">"
      << deg(l.phi_i_deg) << "</td><td class=\"num\">" << l.samples << "</td><td class=\"num\">"
      << (l.held ? std::string("1 (held)")
                 : format_fixed(l.scale, 4) + " &plusmn; " + format_fixed(l.error, 4))
      << "</td></tr>\n";
  }
  h << kTableClose;
}

void models_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Selection& sel = ctx.sel;
  const Candidate& chosen = sel.candidates[sel.selected];
  h << "<h2 id=\"models\">The models</h2>\n";
  h << "<p>Every member of the family was fitted to the same data and weights. Standard errors: "
    << esc(chosen.fit.covariance_kind)
    << ". Gauge of each fit in the parameter table (one of c, ks is held; the gauge-invariant "
       "quantities do not depend on it). A parameter at an active bound has no standard error: "
       "it says &ldquo;at bound&rdquo;.</p>\n";
  h << "<h3>Parameters &plusmn; standard errors</h3>\n"
    << table_open("<th>model</th><th>gauge</th><th>parameters</th><th>gauge-invariant</th>");
  for (int k : ctx.order) {
    const Candidate& c = sel.candidates[k];
    h << row_open(ctx, k) << "<td>" << esc(c.label);
    const std::string note = parametrisation_note(sel, k);
    if (!note.empty()) h << "<br><span class=\"note\">" << esc(note) << "</span>";
    h << "</td><td>" << esc(c.fit.gauge) << "</td><td>";
    for (const NamedValue& v : c.fit.values) {
      const NamedValue* e = nullptr;
      for (const NamedValue& s : c.fit.stderrs) {
        if (s.name == v.name) e = &s;
      }
      std::string text = parameter_text(c.fit, v, e);
      const bool held = e == nullptr;
      if (held) text.resize(text.size() - std::string(" (held)").size());
      h << esc(v.name) << (v.name == "psi" ? " (&deg;)" : "") << " = " << esc(text)
        << (held ? " <span class=\"held\">(held)</span>" : "") << "<br>";
    }
    h << "</td><td>";
    for (std::size_t i = 0; i < c.fit.invariants.size(); ++i) {
      const NamedValue& v = c.fit.invariants[i];
      const NamedValue* e =
          i < c.fit.invariant_stderrs.size() ? &c.fit.invariant_stderrs[i] : nullptr;
      std::string text = parameter_text(c.fit, v, e);
      if (e == nullptr) text.resize(text.size() - std::string(" (held)").size());
      h << esc(v.name) << " = " << esc(text) << "<br>";
    }
    if (c.fit.invariants.empty()) h << "&mdash;";
    h << "</td></tr>\n";
  }
  h << kTableClose;
  light_scales_table(h, sel);

  h << "<h3>Error by region</h3>\n";
  std::string head = "<th>model</th>";
  for (Region r : kRegions) {
    head += "<th>" + std::string(region_name(r)) + " (" +
            std::to_string(ctx.region_count[static_cast<int>(r)]) + ")</th>";
  }
  h << table_open(head);
  for (int k : ctx.order) {
    const Candidate& c = sel.candidates[k];
    h << row_open(ctx, k) << "<td>" << esc(c.label) << "</td>";
    for (Region r : kRegions) {
      const RegionError& e = c.fit.by_region[static_cast<int>(r)];
      if (e.count == 0) {
        h << "<td>&mdash;</td>";
      } else {
        h << "<td class=\"num\">RMSE " << sig(e.rmse) << "; rel. "
          << format_percent(e.relative_error, "n/a") << "</td>";
      }
    }
    h << "</tr>\n";
  }
  h << kTableClose
    << "<p class=\"meta\">Relative error: &Vert;model &minus; data&Vert; / &Vert;data&Vert; "
       "over the region&rsquo;s samples.</p>\n";

  const std::vector<MergedWarning> warnings = merged_warnings(sel);
  h << "<h3 id=\"warnings\">Warnings</h3>\n";
  if (warnings.empty()) {
    h << "<p>No fit reported a warning.</p>\n";
  } else {
    h << "<ul>\n";
    for (const MergedWarning& w : warnings) h << "<li>" << esc(merged_warning_text(w)) << "</li>\n";
    h << "</ul>\n";
  }
}

void parting_section(std::ostringstream& h, const PageInput& in) {
  const bool binned = aggregated(in.ctx->data.size());
  h << "<h2 id=\"part\">Where the models part</h2>\n";
  h << figure_html(
      figure_by_id(in, "region_errors"),
      "Relative error of each candidate in each angular region (log scale; hover a bar for its "
      "value). Model O&rsquo;s lobe is exactly 0 in grazing_same_side: there it has only its "
      "diffuse term to offer.");
  h << figure_html(
      figure_by_id(in, "residuals"),
      std::string(binned ? "Mean signed relative residual (model &minus; data) / max(data, "
                           "floor) of the samples in each cell of "
                         : "Signed relative residual (model &minus; data) / max(data, floor) of "
                           "every sample, placed at ") +
          "the projection (h<sub>x</sub>, h<sub>y</sub>) of the half vector in the surface frame "
          "(x along the scratches; the rings are &theta;<sub>h</sub> = 30&deg;, 60&deg;, 90&deg;). "
          "Symmetric-log colours: linear within &plusmn;1%, saturated at &plusmn;100%. Outlined "
          "squares are grazing_same_side samples, near the rim" +
          (binned ? " (each the mean of a cell of them); hover one for its count and residuals."
                  : "; hover one for its residual."));
}

// Images with captions of their own, as cells_html lays out a candidate's.
std::string labelled_cells_html(const Context& ctx, const std::vector<cv::Mat>& images,
                                const std::vector<std::string>& labels, const std::string& id) {
  std::vector<std::string> uris(images.size());
  parallel_for(static_cast<int>(images.size()), ctx.in.compare.threads,
               [&](int i) { uris[i] = png_data_uri(images[i]); });
  std::string h = "<div class=\"cells\">";
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string cell_id = id + "-" + std::to_string(i + 1);
    h += "<figure class=\"cell\" id=\"" + esc(cell_id) + "\"><a href=\"#" + esc(cell_id) +
         "\" title=\"enlarge\"><img alt=\"" + esc(labels[i]) + "\" src=\"" + uris[i] +
         "\" width=\"" + std::to_string(images[i].cols) + "\" height=\"" +
         std::to_string(images[i].rows) + "\"></a><a class=\"close\" href=\"#" + esc(id) +
         "\" title=\"close\">&times;</a><figcaption>" + esc(labels[i]) + "</figcaption></figure>";
  }
  return h + "</div>\n";
}

void renderer_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Candidate& c = ctx.sel.candidates[ctx.sel.selected];
  h << "<h2 id=\"renderer\">In a renderer</h2>\n";
  if (!in.renderer) {
    h << "<p>" << esc(c.label) << ": "
      << esc(in.renderer_error.empty() ? "no lobe; a renderer's diffuse material is exact"
                                       : in.renderer_error)
      << ".</p>\n";
    return;
  }
  const ObjectiveTrial& t = in.renderer->best();
  const MicrofacetFit& f = t.fit;
  const std::string kind(scene_name(in.renders->spec.kind));
  h << "<p>Renderers have neither model T nor model O. The anisotropic GGX they have (Mitsuba "
       "3&rsquo;s and Cycles&rsquo; masking), fitted to <b>"
    << esc(c.label) << "</b> for how it is seen (objective <code>"
    << esc(objective_name(t.objective)) << "</code>: the pixels of this " << esc(kind)
    << (in.renders->spec.kind != SceneKind::kSphere ? " and of the sphere" : "")
    << "): &alpha;<sub>u</sub> = " << sig(f.material.alpha_u, 3)
    << " along the scratch direction, &alpha;<sub>v</sub> = " << sig(f.material.alpha_v, 3)
    << " across it, diffuse reflectance "
    << sig(kPi * *std::max_element(f.material.kd.begin(),
                                   f.material.kd.begin() + f.material.channels),
           3)
    << ".</p>\n";
  for (std::string note : in.renderer->notes) {
    if (!note.empty())
      note[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(note[0])));
    h << "<p class=\"meta\">" << esc(note) << ".</p>\n";
  }
  if (in.renderer_cells) {
    const RendererCells& rc = *in.renderer_cells;
    h << "<p>The " << esc(kind)
      << " under the model (its ambient term left out: no part of a BRDF), under the "
         "renderer&rsquo;s material, and their difference (CIEDE2000 per pixel, the colours "
         "above), at the scene&rsquo;s exposure:</p>\n";
    h << labelled_cells_html(ctx, {rc.model, rc.material, rc.difference},
                             {c.label, "the renderer's GGX", "difference"}, "renderer");
  }
  if (in.renderer_views != nullptr) {
    h << table_open(
        "<th>view</th><th>mean luminance</th><th>peak luminance</th><th>luminance RMS "
        "(of the mean)</th><th>CIEDE2000, mean</th><th>CIEDE2000, 99th pct.</th>");
    const auto signed_pct = [](double x) { return (x >= 0 ? "+" : "") + format_percent(x); };
    for (std::size_t v = 0; v < in.renderer_views->size() && v < t.loss.size(); ++v) {
      const SceneLoss& l = t.loss[v];
      h << "<tr><td>" << esc((*in.renderer_views)[v].name) << "</td><td class=\"num\">"
        << signed_pct(l.mean) << "</td><td class=\"num\">" << signed_pct(l.peak)
        << "</td><td class=\"num\">" << format_percent(l.rms) << "</td><td class=\"num\">"
        << sig(l.delta_e_mean) << "</td><td class=\"num\">" << sig(l.delta_e_p99) << "</td></tr>\n";
    }
    h << kTableClose
      << "<p class=\"meta\">The material&rsquo;s render against the model&rsquo;s, over the "
         "object&rsquo;s pixels of a 128 &times; 128 render (mean and peak: relative errors, "
         "negative is darker).</p>\n";
  }
  h << "<p>Over the hemisphere, by region (intensity, every pair of light and view directions "
       "alike; bias: the renderer&rsquo;s mean against the model&rsquo;s):</p>\n";
  h << "<div class=\"scroll\"><table><tr><th>region</th><th>share of the light</th>"
       "<th>relative RMS</th><th>relative bias</th></tr>\n";
  auto row = [&](std::string_view name, const ApproximationRegion& e) {
    h << "<tr><td>" << esc(name) << "</td><td class=\"num\">" << format_percent(e.share)
      << "</td><td class=\"num\">" << format_percent(e.relative_rms) << "</td><td class=\"num\">"
      << (e.relative_bias >= 0 ? "+" : "") << format_percent(e.relative_bias) << "</td></tr>\n";
  };
  for (int r = 0; r < kNumRegions; ++r)
    row(region_name(static_cast<Region>(r)), f.errors.region[r]);
  row("all", f.errors.all);
  h << "</table></div>\n<p class=\"note\"><code>anisofit export report.json --to mitsuba</code> "
       "(or <code>--to pbrt</code>, <code>--to blender</code>) writes the material, fitted with "
       "that renderer&rsquo;s own masking, and prints what each objective gives "
       "(docs/export.md).</p>\n";
}

void slices_section(std::ostringstream& h, const PageInput& in) {
  h << "<h2 id=\"slices\">Slices</h2>\n<p>Each candidate&rsquo;s BRDF along a slice of fixed "
       "light, evaluated densely (curves; hover for values every 10&deg;), and the measured "
       "samples that lie near the slice (dots). <b>In plane</b>: &phi;<sub>o</sub> = "
       "&phi;<sub>i</sub> + 180&deg; for positive &theta;<sub>o</sub> (the mirror side) and "
       "&phi;<sub>o</sub> = &phi;<sub>i</sub> for negative &theta;<sub>o</sub> (the light&rsquo;s "
       "side, where grazing_same_side lies). <b>Cross plane</b>: &phi;<sub>o</sub> = "
       "&phi;<sub>i</sub> &plusmn; 90&deg;. The polar angle of the light is the measured one "
       "nearest 30&deg;, 60&deg; and 80&deg; (shown in each title).</p>\n";
  h << figure_html(figure_by_id(in, "slices_phi0"),
                   "Light along the scratches (&phi;<sub>i</sub> = 0).");
  h << figure_html(figure_by_id(in, "slices_phi90"),
                   "Light across the scratches (&phi;<sub>i</sub> = 90&deg;).");
}

void scene_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Selection& sel = ctx.sel;
  const RenderSet& r = *in.renders;
  const std::string kind(scene_name(r.spec.kind));
  h << "<h2 id=\"scene\">The model the scene needs</h2>\n";
  h << "<p>The samples say which model they support; a scene may need less. The " << esc(kind)
    << (r.spec.kind == SceneKind::kCylinder
            ? " (the paper&rsquo;s figure 10: top face brushed in circles, side around the "
              "circumference)"
            : "")
    << " rendered under every candidate with the same light (&theta; = " << deg(r.spec.light_theta)
    << ", &phi; = " << deg(r.spec.light_phi) << ") and eye (&theta; = " << deg(r.spec.view_theta)
    << ", &phi; = " << deg(r.spec.view_phi)
    << ", world frame, &theta; from +y) and one exposure (the 99.8th percentile of the lit "
       "pixels is white, clamped; the EXR holds the linear values).</p>\n";
  if (r.radiance_scale != 1.0) {
    h << "<p class=\"meta\">The models&rsquo; values are beyond what a 32-bit pixel holds well: "
         "every render (and its EXR) shows the radiance times "
      << format_sig(r.radiance_scale) << ", the same for every candidate.</p>\n";
  }
  h << "<p><b>" << esc(r.choice.sentence) << "</b></p>\n";
  h << cells_html(ctx, r.cells, r.scene_cells, "render", "render", r.choice.chosen);
  if (r.spec.kind != SceneKind::kSphere) {
    h << "<p class=\"meta\">Orange triangles mark the rim points at &theta; = &alpha; and "
         "&alpha; + 180&deg;, where docs/models.md claim 1 puts model T&rsquo;s highlights.</p>\n";
  }
  h << "<p>Difference from " << esc(sel.candidates[r.choice.reference].label)
    << " (CIEDE2000 per pixel: black 0, yellow " << format_sig(kSceneDeltaE, 2)
    << ", red twice that or more):</p>\n";
  h << cells_html(ctx, r.cells, r.difference_cells, "difference", "difference", r.choice.chosen);
  h << table_open(
      "<th>model</th><th>free</th><th>luminance error, mean</th><th>luminance error, 99th "
      "pct.</th><th>CIEDE2000, mean</th><th>CIEDE2000, 99th pct.</th><th>indistinguishable</th>");
  for (const SceneRow& row : r.choice.rows) {
    const Candidate& c = sel.candidates[row.candidate];
    const ImageDifference& d = row.difference;
    h << row_open(ctx, row.candidate) << "<td>" << esc(c.label)
      << (row.candidate == r.choice.reference ? " (reference)" : "")
      << (row.candidate == r.choice.chosen ? " (the scene&rsquo;s model)" : "")
      << "</td><td class=\"num\">" << c.fit.n_free << "</td><td class=\"num\">"
      << format_percent(d.luminance_error_mean, "n/a") << "</td><td class=\"num\">"
      << format_percent(d.luminance_error_p99, "n/a") << "</td><td class=\"num\">"
      << sig(d.delta_e_mean) << "</td><td class=\"num\">" << sig(d.delta_e_p99) << "</td><td>"
      << (row.candidate == r.choice.reference
              ? "&mdash;"
              : (!row.compared ? "not compared (not simpler)"
                               : (row.indistinguishable ? "yes" : "no")))
      << "</td></tr>\n";
  }
  h << kTableClose << "<p class=\"meta\">Over the "
    << (r.choice.rows.empty() ? 0 : r.choice.rows[0].difference.lit_pixels)
    << " lit pixels of the reference (object pixels at least " << format_sig(kLitFraction, 2)
    << " of its white point). Indistinguishable: CIEDE2000 at the 99th percentile &le; "
    << format_sig(kSceneDeltaE, 2)
    << " (about one just-noticeable difference side by side) and "
       "mean relative luminance error &le; "
    << format_percent(kSceneLuminance)
    << ". The scene&rsquo;s model is the indistinguishable candidate with the fewest free "
       "parameters; only candidates simpler than the selected one are compared.</p>\n";

  if (!r.highlights.empty()) {
    h << "<h3>Highlights on the " << esc(kind) << "</h3>\n"
      << table_open(
             "<th>model</th><th>&alpha;</th><th>top</th><th>top, opposite</th>"
             "<th>side</th><th>side &minus; top</th><th>lined up</th>");
    for (std::size_t i = 0; i < r.cells.size() && i < r.highlights.size(); ++i) {
      const CylinderHighlights& hl = r.highlights[i];
      const bool flat = r.top_uniform[i];
      const Candidate& c = sel.candidates[r.cells[i]];
      const std::string flat_cell = "none: the top face is uniform (isotropic lobe)";
      if (!has_lobe(c)) {
        h << row_open(ctx, r.cells[i]) << "<td>" << esc(c.label)
          << "</td><td colspan=\"6\">no lobe: no highlight</td></tr>\n";
        continue;
      }
      h << row_open(ctx, r.cells[i]) << "<td>" << esc(c.label) << "</td><td class=\"num\">"
        << (hl.alpha_defined ? format_fixed(hl.alpha_deg, 1) + "&deg;" : std::string("undefined"))
        << "</td><td>" << (flat ? flat_cell : face_cell(hl.top, hl.alpha_defined)) << "</td><td>"
        << (flat ? flat_cell : face_cell(hl.top_opposite, hl.alpha_defined)) << "</td><td>"
        << face_cell(hl.side, hl.alpha_defined) << "</td><td class=\"num\">"
        << (hl.comparable && !flat ? (hl.side_minus_top_deg >= 0 ? "+" : "") +
                                         format_fixed(hl.side_minus_top_deg, 1) + "&deg;"
                                   : std::string("&mdash;"))
        << "</td><td>" << (hl.comparable && !flat ? (hl.aligned ? "yes" : "no") : "&mdash;")
        << "</td></tr>\n";
    }
    h << kTableClose
      << "<p class=\"meta\">Highlight angles are surface angles &theta; = atan2(z, x) of the "
         "brightest point on each face, refined by a parabola; &lsquo;claim&rsquo; is where "
         "claim 1 puts model T&rsquo;s highlight, &lsquo;pixel&rsquo; the angle one pixel "
         "subtends there. Model T&rsquo;s top and side highlights line up at &alpha;; model "
         "O&rsquo;s generally do not.</p>\n";
  }
  if (r.has_sphere) {
    h << "<h3>A sphere brushed straight</h3>\n<p>Brushed along the world x axis, same models, "
         "light and eye; one exposure for all cells.</p>\n";
    h << cells_html(ctx, r.cells, r.sphere_cells, "sphere", "sphere", r.choice.chosen);
  }
}

void noise_section(std::ostringstream& h, const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Selection& sel = ctx.sel;
  std::string noise = sel.noise_model;
  if (!noise.empty())
    noise[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(noise[0])));
  h << "<h2 id=\"noise\">How the noise was modelled</h2>\n<p>" << esc(noise) << ".</p>\n";
  if (!ctx.data.has_sigma) {
    h << "<p>Estimated noise: floor s<sub>0</sub> = " << sig(sel.noise_floor)
      << " (intensity units), relative s<sub>1</sub> = " << sig(sel.noise_relative)
      << " (a fraction of the intensity). Every candidate was fitted with the weights "
         "1/&sigma;<sub>I</sub>, so that its likelihood (and hence AIC and BIC) does not treat "
         "bright and dark samples as equally noisy.</p>\n";
  }
  h << "<p>Residual space: " << esc(residual_space_name(ctx.in.compare.residual))
    << "; loss: " << esc(loss_name(ctx.in.compare.loss)) << ".</p>\n";
}

void files_section(std::ostringstream& h, const PageInput& in) {
  h << "<h2 id=\"files\">Files</h2>\n<p>Beside this page (each link opens the file):</p>\n<ul>\n";
  for (const ReportFile& f : in.files) {
    h << "<li><a class=\"file\" href=\"" << esc(f.file) << "\"><code>" << esc(f.file)
      << "</code></a>: " << esc(f.what) << "</li>\n";
  }
  h << "</ul>\n";
}

}  // namespace

std::string make_page(const PageInput& in) {
  const Context& ctx = *in.ctx;
  const Dataset& d = ctx.data;
  const Selection& sel = ctx.sel;
  const ReportOptions& options = *in.options;
  std::ostringstream h;
  // The heading, the title and the line under the verdict name the file; its path as it was
  // given, and the command line, are in the dataset's table only.
  const std::string file_name = data_file_name(ctx.in.data_path);
  h << "<h1>Model comparison: <code>" << esc(file_name) << "</code></h1>\n";
  verdict_box(h, in);
  h << "<p class=\"meta\"><code>" << esc(file_name) << "</code>: " << d.size() << " samples, "
    << d.channels << (d.channels == 1 ? " channel" : " channels (R, G, B)") << ", "
    << (d.has_sigma ? "with sigma" : "without sigma") << "; " << sel.candidates.size()
    << " candidate models, "
    << (ctx.in.compare.folds >= 2 ? std::to_string(ctx.in.compare.folds) + "-fold held-out error"
                                  : std::string("no held-out error"))
    << ", residual " << esc(residual_space_name(ctx.in.compare.residual)) << "; fitted in "
    << format_fixed(sel.seconds, 1) << " s";
  if (!options.generator.empty()) h << "; " << esc(options.generator);
  h << ".</p>\n";
  h << "<nav><a href=\"#evidence\">Evidence</a><a href=\"#data\">Dataset</a>"
    << "<a href=\"#models\">Models</a><a href=\"#part\">Where the models part</a>"
    << "<a href=\"#slices\">Slices</a><a href=\"#scene\">The scene</a>"
    << "<a href=\"#renderer\">In a renderer</a><a href=\"#noise\">Noise model</a>"
    << "<a href=\"#files\">Files</a></nav>\n";
  evidence_section(h, in);
  dataset_section(h, in);
  models_section(h, in);
  parting_section(h, in);
  slices_section(h, in);
  scene_section(h, in);
  renderer_section(h, in);
  noise_section(h, in);
  files_section(h, in);

  std::string page = kPageTemplate;
  auto fill = [&](const std::string& key, const std::string& value) {
    const auto at = page.find(key);
    if (at == std::string::npos) throw Error("internal: the page template has no " + key);
    page.replace(at, key.size(), value);
  };
  // The body first: it follows the title in the template, so text inserted there cannot be
  // mistaken for the title's placeholder.
  fill("{{body}}", h.str());
  fill("{{title}}", "anisofit model comparison: " + esc(file_name));
  return page;
}

}  // namespace report
}  // namespace anisofit
