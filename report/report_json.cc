#include "report/report_json.h"

#include <algorithm>
#include <cmath>

#include "io/fit_json.h"
#include "report/verdict.h"

namespace anisofit::report {
namespace {

nlohmann::json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json candidate_json(const Candidate& c) {
  nlohmann::json j = fit_result_json(c.fit);
  j["label"] = c.label;
  j["heldout_rmse"] = number(c.heldout_rmse);
  j["heldout_stderr"] = number(c.heldout_stderr);
  j["delta_bic"] = number(c.delta_bic);
  return j;
}

nlohmann::json range_json(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return {*lo, *hi};
}

nlohmann::json dataset_json(const Context& ctx) {
  const Dataset& d = ctx.data;
  nlohmann::json regions = nlohmann::json::object();
  for (Region r : kRegions)
    regions[std::string(region_name(r))] = ctx.region_count[static_cast<int>(r)];
  nlohmann::json j = {{"file", ctx.in.data_path},
                      {"n_samples", d.size()},
                      {"channels", d.channels},
                      {"has_sigma", d.has_sigma},
                      {"counts_by_region", regions},
                      {"theta_i_deg", range_json(d.theta_i)},
                      {"theta_o_deg", range_json(d.theta_o)},
                      {"phi_i_deg", range_json(d.phi_i)},
                      {"phi_o_deg", range_json(d.phi_o)},
                      {"warnings", ctx.data_notes()}};
  if (!ctx.in.data_sha256.empty()) {
    j["file_sha256"] = ctx.in.data_sha256;
    j["file_bytes"] = ctx.in.data_bytes;
  }
  return j;
}

nlohmann::json direction_json(const Vec3<double>& w, double theta, double phi) {
  return {{"theta_deg", theta}, {"phi_deg", phi}, {"world", {w.x(), w.y(), w.z()}}};
}

nlohmann::json scene_json(const Context& ctx, const RenderSet& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const SceneRow& row : r.choice.rows) {
    const ImageDifference& d = row.difference;
    rows.push_back(
        {{"label", ctx.sel.candidates[row.candidate].label},
         {"model", std::string(member_name(ctx.sel.candidates[row.candidate].options.model))},
         {"n_free", ctx.sel.candidates[row.candidate].fit.n_free},
         {"compared", row.compared},
         {"indistinguishable", row.indistinguishable},
         {"lit_pixels", d.lit_pixels},
         {"luminance_error_mean", d.luminance_error_mean},
         {"luminance_error_p99", d.luminance_error_p99},
         {"ciede2000_mean", d.delta_e_mean},
         {"ciede2000_p99", d.delta_e_p99}});
  }
  return {
      {"kind", std::string(scene_name(r.spec.kind))},
      {"light", direction_json(r.light, r.spec.light_theta, r.spec.light_phi)},
      {"view", direction_json(r.view, r.spec.view_theta, r.spec.view_phi)},
      {"reference_label", ctx.sel.candidates[r.choice.reference].label},
      {"selected_label", ctx.sel.candidates[r.choice.chosen].label},
      {"threshold", {{"ciede2000_p99", kSceneDeltaE}, {"luminance_error_mean", kSceneLuminance}}},
      {"white_point", r.white_point},
      {"radiance_scale", r.radiance_scale},
      {"sentence", r.choice.sentence},
      {"candidates", rows}};
}

}  // namespace

nlohmann::json renderer_json(const MaterialChoice* choice, const MaterialChoiceOptions& options,
                             const std::string& error) {
  nlohmann::json j;
  const MicrofacetFit* fit = choice ? &choice->best().fit : nullptr;
  if (!fit) {
    j["fitted"] = false;
    j["why"] = error.empty() ? "the selected model has no lobe" : error;
    return j;
  }
  const MicrofacetMaterial& m = fit->material;
  j["fitted"] = true;
  j["model"] = "anisotropic GGX, separable Smith masking (Mitsuba 3), Fresnel 1";
  j["alpha_u"] = m.alpha_u;
  j["alpha_v"] = m.alpha_v;
  j["ks"] = std::vector<double>(m.ks.begin(), m.ks.begin() + m.channels);
  j["kd"] = std::vector<double>(m.kd.begin(), m.kd.begin() + m.channels);
  j["converged"] = fit->converged;
  auto region = [](const ApproximationRegion& e) {
    return nlohmann::json{{"pairs", e.pairs},
                          {"share", e.share},
                          {"relative_rms", e.relative_rms},
                          {"relative_bias", e.relative_bias}};
  };
  for (int r = 0; r < kNumRegions; ++r) {
    j["errors"][std::string(region_name(static_cast<Region>(r)))] = region(fit->errors.region[r]);
  }
  j["errors"]["all"] = region(fit->errors.all);
  j["objective"] = std::string(objective_name(choice->best().objective));
  nlohmann::json scenes = nlohmann::json::array();
  for (std::size_t v = 0; v < options.views.size(); ++v) {
    const SceneLoss& l = choice->best().loss[v];
    scenes.push_back({{"view", options.views[v].name},
                      {"luminance_mean_error", l.mean},
                      {"luminance_peak_error", l.peak},
                      {"luminance_rms", l.rms},
                      {"ciede2000_mean", l.delta_e_mean},
                      {"ciede2000_p99", l.delta_e_p99}});
  }
  j["scenes"] = scenes;
  j["notes"] = choice->notes;
  return j;
}

nlohmann::json report_json(const Context& ctx, const ReportOptions& options,
                           const std::vector<std::string>& summary,
                           const std::vector<std::string>& verdict, const RenderSet& renders,
                           const std::vector<ReportFile>& images) {
  const Selection& sel = ctx.sel;
  const Dataset& d = ctx.data;
  nlohmann::json j;
  j["format"] = "anisofit comparison report 2";
  j["generator"] = options.generator;
  j["command_line"] = options.command_line;
  j["selected_model"] =
      sel.selected_model.empty() ? nlohmann::json(nullptr) : nlohmann::json(sel.selected_model);
  j["selected_label"] = sel.candidates[sel.selected].label;
  j["selected_index"] = sel.selected;
  j["main_rival_label"] =
      ctx.rival >= 0 ? nlohmann::json(sel.candidates[ctx.rival].label) : nlohmann::json();
  j["reason"] = report::selection_reason(sel);
  j["verdict"] = verdict;
  j["summary"] = summary;
  j["models"] = nlohmann::json::array();
  for (int k : ctx.order) j["models"].push_back(candidate_json(sel.candidates[k]));
  nlohmann::json merged = nlohmann::json::array();
  for (const MergedWarning& w : merged_warnings(sel)) {
    merged.push_back({{"text", merged_warning_text(w)},
                      {"sentence", w.sentence},
                      {"models", w.models},
                      {"channels", w.channels}});
  }
  j["warnings"] = merged;
  j["noise_model"] = sel.noise_model;
  j["noise"] = {{"from_file", d.has_sigma},
                {"floor", number(sel.noise_floor)},
                {"relative", number(sel.noise_relative)}};
  if (!sel.light_scales.empty()) {  // compare --free light-scale
    j["light_scales"] = {{"estimated_by", sel.light_scale_label},
                         {"rounds", sel.light_scale_rounds},
                         {"lights", light_scales_json(sel.light_scales)}};
  }
  j["dataset"] = dataset_json(ctx);
  nlohmann::json highlights = nlohmann::json::array();
  for (std::size_t i = 0; i < renders.highlights.size(); ++i) {
    const Candidate& c = sel.candidates[renders.cells[i]];
    highlights.push_back(
        {{"label", c.label},
         {"model", std::string(member_name(c.options.model))},
         {"cell", i},
         {"light", direction_json(renders.light, renders.spec.light_theta, renders.spec.light_phi)},
         {"view", direction_json(renders.view, renders.spec.view_theta, renders.spec.view_phi)},
         {"measurement", highlights_to_json(renders.highlights[i])},
         {"top_face_uniform", static_cast<bool>(renders.top_uniform[i])},
         {"text", format_highlights(renders.highlights[i])}});
  }
  j["highlights"] = highlights;
  j["scene"] = scene_json(ctx, renders);
  j["scene_selected_model"] =
      sel.selected_model.empty()
          ? nlohmann::json(nullptr)
          : nlohmann::json(
                std::string(member_name(sel.candidates[renders.choice.chosen].options.model)));
  j["scene_selected_label"] = sel.candidates[renders.choice.chosen].label;
  j["images"] = nlohmann::json::array();
  j["figures"] = nlohmann::json::array();
  for (const ReportFile& i : images) {
    j["images"].push_back(i.file);
    j["figures"].push_back({{"file", i.file}, {"what", i.what}});
  }
  j["residual_floor"] = ctx.residual_floor;
  j["options"] = {{"folds", ctx.in.compare.folds},
                  {"seed", ctx.in.compare.seed},
                  {"residual", residual_space_name(ctx.in.compare.residual)},
                  {"loss", loss_name(ctx.in.compare.loss)},
                  {"threads", ctx.in.compare.threads},
                  {"with_psi_free", ctx.in.compare.with_psi_free},
                  {"free_light_scale", ctx.in.compare.free_light_scale},
                  {"render_size", options.render_size},
                  {"render_samples", options.render_samples}};
  j["seconds"] = sel.seconds;
  return j;
}

}  // namespace anisofit::report
