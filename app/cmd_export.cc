// anisofit export FIT.json --to explorer|mitsuba|pbrt --out FILE: a fit for another tool
// (export/explorer.h: Disney BRDF Explorer; export/renderer.h: Mitsuba 3 and pbrt-v4 materials
// with what the renderer loses).
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "core/error.h"
#include "core/format.h"
#include "export/explorer.h"
#include "export/fitted_model.h"
#include "export/renderer.h"
#include "io/atomic_file.h"

namespace anisofit::app {

namespace {

void export_renderer(const FittedModel& m, Renderer renderer, const std::string& out_path) {
  const std::string name = renderer == Renderer::kMitsuba ? "Mitsuba 3" : "pbrt-v4";
  std::vector<std::string> comments = {"anisofit " + std::string(member_name(m.member)) +
                                       " model from " + m.source};
  for (int c = 0; c < m.params.channels; ++c) {
    if (m.params.ka[c] != 0.0) {
      comments.push_back("ka (the ambient term) is not part of a BRDF and is not exported");
      std::cerr << "warning: ka is not exported (an ambient term is not part of a BRDF)\n";
      break;
    }
  }
  const RendererExport e = export_for_renderer(m.params, renderer, comments);
  write_file_atomically(out_path, [&](std::ostream& out) { out << e.text; });
  std::cout << "wrote " << out_path << " (" << name << " material for " << member_name(m.member)
            << ")\n";
  if (!e.exact) {
    std::cout << "GGX alpha_u " << format_sig(e.written.alpha_u) << ", alpha_v "
              << format_sig(e.written.alpha_v) << " (along and across the scratch direction, psi "
              << format_sig(m.params.psi * kRadToDeg) << " deg); what " << name
              << " loses against the model:\n";
    for (const std::string& line : approximation_table(e.errors)) std::cout << "  " << line << "\n";
  } else {
    std::cout << "the model has no lobe: the diffuse material is exact\n";
  }
  for (const std::string& n : e.notes) std::cerr << "warning: " << n << "\n";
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
    std::string fit, to, out;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("fit", a->fit, "fit file (anisofit fit --json, or a compare report.json)")
      ->required();
  cmd->add_option("--to", a->to, "explorer, mitsuba or pbrt")
      ->required()
      ->check(CLI::IsMember({"explorer", "mitsuba", "pbrt"}));
  cmd->add_option("--out", a->out, "output file")->required();
  cmd->callback([a] {
    const FittedModel m = read_fitted_model(a->fit);
    if (a->to != "explorer") {
      export_renderer(m, a->to == "mitsuba" ? Renderer::kMitsuba : Renderer::kPbrt, a->out);
      return;
    }
    if (!member_has_lobe(m.member)) {
      std::cerr << "warning: " << member_name(m.member)
                << " has no lobe: the shader is the diffuse term alone\n";
    }
    std::vector<std::string> comments = {
        "anisofit " + std::string(member_name(m.member)) + " model from " + m.source,
        "BRDF = kd + ks lobe / (N.L) (docs/models.md); psi in degrees turns the scratch "
        "direction from X towards Y"};
    for (int c = 0; c < m.params.channels; ++c) {
      if (m.params.ka[c] != 0.0) {
        comments.push_back("ka (the ambient term) is not part of a BRDF and is not exported");
        std::cerr << "warning: ka is not exported (an ambient term is not part of a BRDF)\n";
        break;
      }
    }
    const std::string text = explorer_brdf_file(m.params, comments);
    write_file_atomically(a->out, [&](std::ostream& out) { out << text; });
    std::cout << "wrote " << a->out << " (BRDF Explorer, " << member_name(m.member) << ")\n";
  });
}

}  // namespace anisofit::app
