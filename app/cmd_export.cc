// anisofit export FIT.json --to explorer --out MODEL.brdf: a fit for another tool
// (export/explorer.h: Disney BRDF Explorer).
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "core/error.h"
#include "export/explorer.h"
#include "export/fitted_model.h"
#include "io/atomic_file.h"

namespace anisofit::app {

void register_export(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "export",
      "Write a fitted model for another tool: --to explorer (Disney BRDF Explorer .brdf, "
      "the model in GLSL with its parameters as sliders)");
  struct Args {
    std::string fit, to, out;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("fit", a->fit, "fit file (anisofit fit --json, or a compare report.json)")
      ->required();
  cmd->add_option("--to", a->to, "explorer")->required();
  cmd->add_option("--out", a->out, "output file")->required();
  cmd->callback([a] {
    if (a->to != "explorer") {
      throw Error("--to '" + a->to + "' is not supported (supported: explorer)");
    }
    const FittedModel m = read_fitted_model(a->fit);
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
