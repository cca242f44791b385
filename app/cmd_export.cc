// anisofit export FIT.json --to explorer|mitsuba|pbrt --out FILE: a fit for another tool
// (export/explorer.h: Disney BRDF Explorer; export/renderer.h: Mitsuba 3 and pbrt-v4 materials
// with what the renderer loses).
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/conventions.h"
#include "app/model_choice.h"
#include "app/options.h"
#include "app/progress.h"
#include "core/error.h"
#include "core/format.h"
#include "export/explorer.h"
#include "export/fitted_model.h"
#include "export/renderer.h"
#include "io/atomic_file.h"

namespace anisofit::app {

namespace {

bool has_ambient(const ModelParams& p) {
  for (int c = 0; c < p.channels; ++c) {
    if (p.ka[c] != 0.0) return true;
  }
  return false;
}

void export_renderer(const ModelChoice& m, Renderer renderer, const std::string& out_path,
                     StderrProgress& say) {
  const std::string name = renderer == Renderer::kMitsuba ? "Mitsuba 3" : "pbrt-v4";
  std::vector<std::string> comments = {"anisofit " + std::string(member_name(m.member)) +
                                       " model from " + m.source};
  if (has_ambient(m.params)) {
    comments.push_back("ka (the ambient term) is not part of a BRDF and is not exported");
    warn("ka is not exported (an ambient term is not part of a BRDF)");
  }
  const RendererExport e = export_for_renderer(m.params, renderer, comments);
  write_file_atomically(out_path, [&](std::ostream& out) { out << e.text; });
  say.line("wrote " + shown_path(out_path) + " (" + name + " material for " +
           std::string(member_name(m.member)) + ")");
  // The file itself on standard output (--out -): what it loses goes to standard error.
  std::ostream& result = out_path == "-" ? std::cerr : std::cout;
  if (!e.exact) {
    result << "GGX alpha_u " << format_sig(e.written.alpha_u) << ", alpha_v "
           << format_sig(e.written.alpha_v) << " (along and across the scratch direction, psi "
           << format_sig(m.params.psi * kRadToDeg) << " deg); what " << name
           << " loses against the model:\n";
    for (const std::string& line : approximation_table(e.errors)) result << "  " << line << "\n";
  } else {
    result << "the model has no lobe: the diffuse material is exact\n";
  }
  for (const std::string& n : e.notes) warn(n);
}

}  // namespace

void register_export(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "export",
      "Write a fitted model for another tool: --to explorer (Disney BRDF Explorer .brdf, "
      "the model in GLSL with its parameters as sliders), --to mitsuba (a Mitsuba 3 bsdf "
      "element) or --to pbrt (a pbrt-v4 material): the renderer's anisotropic GGX fitted to "
      "the model, with its error by region");
  struct Args {
    std::string fit, to, out, model;
    std::vector<std::string> params;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("fit", a->fit, "fit file (anisofit fit --json-out, or a compare report.json)");
  cmd->add_option("--model", a->model, "instead of the fit file: " + model_option_help());
  cmd->add_option("--param", a->params, "with --model: name=value (repeatable, as eval takes)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--to", a->to, "explorer, mitsuba or pbrt")
      ->required()
      ->check(CLI::IsMember({"explorer", "mitsuba", "pbrt"}));
  cmd->add_option("--out", a->out, "output file ('-': stdout)")->required();
  add_quiet_flag(cmd, &a->quiet);
  cmd->callback([a] {
    if (a->fit.empty() == a->model.empty()) {
      throw Error("give either a fit file or --model with --param, not both or neither");
    }
    if (!a->fit.empty() && !a->params.empty()) throw Error("--param needs --model");
    const std::string_view ext = a->to == "explorer"  ? ".brdf"
                                 : a->to == "mitsuba" ? ".xml"
                                                      : ".pbrt";
    check_output_format("--out", a->out, {ext}, "a " + a->to + " file");
    check_outputs({{"--out", a->out}}, {a->fit});
    const ModelChoice m = choose_model(a->fit.empty() ? a->model : a->fit, a->params,
                                       a->fit.empty() ? "--model" : "the fit file");
    StderrProgress say(a->quiet);
    if (a->to != "explorer") {
      export_renderer(m, a->to == "mitsuba" ? Renderer::kMitsuba : Renderer::kPbrt, a->out, say);
      return;
    }
    if (!member_has_lobe(m.member)) {
      warn(std::string(member_name(m.member)) +
           " has no lobe: the shader is the diffuse term alone");
    }
    std::vector<std::string> comments = {
        "anisofit " + std::string(member_name(m.member)) + " model from " + m.source,
        "BRDF = kd + ks lobe / (N.L) (docs/models.md); psi in degrees turns the scratch "
        "direction from X towards Y"};
    if (has_ambient(m.params)) {
      comments.push_back("ka (the ambient term) is not part of a BRDF and is not exported");
      warn("ka is not exported (an ambient term is not part of a BRDF)");
    }
    const std::string text = explorer_brdf_file(m.params, comments);
    write_file_atomically(a->out, [&](std::ostream& out) { out << text; });
    say.line("wrote " + shown_path(a->out) + " (BRDF Explorer, " +
             std::string(member_name(m.member)) + ")");
  });
}

}  // namespace anisofit::app
