// anisofit tabulate FIT.json --utia OUT.bin --utia OUT.exr --merl OUT.binary: a fitted (or given)
// model as measured-data tables (export/tabulate.h), for viewers and renderers that load them.
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "brdf/params.h"
#include "core/error.h"
#include "export/fitted_model.h"
#include "export/tabulate.h"

namespace anisofit::app {

void register_tabulate(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "tabulate",
      "Write a fitted (or given) model as a UTIA table (.bin or .exr) and/or a MERL binary, the "
      "layouts "
      "of docs/formats.md");
  struct Args {
    std::string fit, model, merl;
    std::vector<std::string> utia;
    std::vector<std::string> params;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("fit", a->fit, "fit file (anisofit fit --json, or a compare report.json)");
  cmd->add_option("--model", a->model, "instead of a fit file: takagi or ohira");
  cmd->add_option("--param", a->params, "with --model: name=value (repeatable, as eval takes)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--utia", a->utia,
                  "write the UTIA table (6 x 48 x 6 x 48, RGB): FILE.bin float64, FILE.exr the "
                  "288 x 288 OpenEXR image (float); repeatable")
      ->expected(1)
      ->take_all();
  cmd->add_option("--merl", a->merl, "write the MERL binary (90 x 90 x 180, RGB float64)");
  cmd->callback([a] {
    if (a->fit.empty() == a->model.empty()) {
      throw Error("give either a fit file or --model with --param, not both or neither");
    }
    if (!a->fit.empty() && !a->params.empty()) throw Error("--param needs --model");
    if (a->utia.empty() && a->merl.empty()) throw Error("give --utia FILE and/or --merl FILE");
    ModelParams params;
    std::string source;
    if (!a->fit.empty()) {
      const FittedModel m = read_fitted_model(a->fit);
      params = m.params;
      source = m.source + " (" + std::string(member_name(m.member)) + ")";
    } else {
      params = params_from_assignments(lobe_from_name(a->model), a->params);
      source = a->model;
    }
    for (const std::string& w : domain_warnings(params)) std::cerr << "warning: " << w << "\n";
    for (const std::string& path : a->utia) {
      tabulate_utia(path, params);
      std::cout << "wrote " << path << " (UTIA table of " << source
                << (is_exr_path(path) ? ", OpenEXR image" : "") << ")\n";
    }
    if (!a->merl.empty()) {
      tabulate_merl(a->merl, params);
      std::cout << "wrote " << a->merl << " (MERL binary of " << source
                << "; MERL is isotropic: it holds the model with the half vector in the plane "
                   "of the scratch direction, phi_h = 0, and a renderer shows that at every "
                   "azimuth)\n";
    }
  });
}

}  // namespace anisofit::app
