// anisofit stability: the map of where each fitting method fails (docs/stability.md). The
// study itself (conditions, methods, verdicts, the map and the doc) is study/stability.h;
// this file parses its flags.
//
//   anisofit stability --seeds 10 --jobs 2 --doc docs/stability.md
//       --chart docs/figures/stability.svg --json stability.json
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "study/stability.h"

namespace anisofit::app {

void register_stability(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "stability",
      "Sweep hard conditions x fitting methods over many seeds and map where fits fail "
      "(docs/stability.md)");
  auto args = std::make_shared<study::StabilityOptions>();
  cmd->add_option("--seeds", args->seeds, "seeds per cell (1 .. N)")
      ->check(kPositiveWholeNumber)
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "fits run at once (each on one thread)")
      ->check(kPositiveWholeNumber)
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--conditions", args->only_conditions, "only these conditions (by name)")
      ->delimiter(';');
  cmd->add_option("--methods", args->only_methods, "only these methods (by name)")->delimiter(';');
  cmd->add_option("--doc", args->doc, "write the map as Markdown to this file");
  cmd->add_option("--chart", args->chart, "write the map's chart (SVG) to this file");
  cmd->add_option("--json", args->json, "write the counts as JSON to this file ('-': stdout)");
  cmd->add_flag("--verbose", args->verbose, "describe every fit on stderr");
  cmd->callback([args] {
    check_outputs({{"--doc", args->doc}, {"--chart", args->chart}, {"--json", args->json}}, {});
    study::run_stability(*args);
  });
}

}  // namespace anisofit::app
