// anisofit tabulate FIT.json --utia OUT.bin --utia OUT.exr --merl OUT.binary: a fitted (or given)
// model as measured-data tables (export/tabulate.h), for viewers and renderers that load them.
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/conventions.h"
#include "app/model_choice.h"
#include "app/options.h"
#include "app/progress.h"
#include "brdf/params.h"
#include "core/error.h"
#include "export/outputs.h"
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
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("fit", a->fit, "fit file (anisofit fit --json, or a compare report.json)");
  cmd->add_option("--model", a->model, "instead of the fit file: " + model_option_help());
  cmd->add_option("--param", a->params, "with --model: name=value (repeatable, as eval takes)")
      ->expected(1)
      ->take_all();
  cmd->add_option("--utia", a->utia,
                  "write the UTIA table (6 x 48 x 6 x 48, RGB): FILE.bin float64, FILE.exr the "
                  "288 x 288 OpenEXR image (float); repeatable")
      ->expected(1)
      ->take_all();
  cmd->add_option("--merl", a->merl, "write the MERL binary (90 x 90 x 180, RGB float64)");
  add_quiet_flag(cmd, &a->quiet);
  cmd->callback([a] {
    if (a->fit.empty() == a->model.empty()) {
      throw Error("give either a fit file or --model with --param, not both or neither");
    }
    if (!a->fit.empty() && !a->params.empty()) throw Error("--param needs --model");
    if (a->utia.empty() && a->merl.empty()) throw Error("give --utia FILE and/or --merl FILE");
    const std::vector<std::string> inputs =
        a->fit.empty() ? std::vector<std::string>{} : std::vector<std::string>{a->fit};
    TableOutputs outputs;
    for (const std::string& path : a->utia) {
      check_output_format("--utia", path, {".bin", ".exr"}, "a UTIA table");
      outputs.utia.push_back(path);
    }
    check_output_format("--merl", a->merl, {".binary", ".merl"}, "a MERL binary");
    outputs.merl = a->merl;
    const ModelChoice m = choose_model(a->fit.empty() ? a->model : a->fit, a->params,
                                       a->fit.empty() ? "--model" : "the fit file");
    StderrProgress say(a->quiet);
    tabulate_model(m.params, outputs, inputs, warn, [&](const std::string& path, TableKind kind) {
      if (kind == TableKind::kUtia) {
        say.line("wrote " + shown_path(path) + " (UTIA table of " + m.source +
                 (is_exr_path(path) ? ", OpenEXR image" : "") + ")");
      } else {
        say.line("wrote " + shown_path(path) + " (MERL binary of " + m.source +
                 "; MERL is isotropic: it holds the model with the half vector in the plane of "
                 "the scratch direction, phi_h = 0, and a renderer shows that at every azimuth)");
      }
    });
  });
}

}  // namespace anisofit::app
