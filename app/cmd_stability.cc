// anisofit stability: the map of where each fitting method fails (docs/stability.md). The
// study itself (conditions, methods, verdicts, the map and the doc) is study/stability.h;
// this file parses its flags.
//
//   anisofit stability --seeds 10 --jobs 2 --doc docs/stability.md
//       --chart docs/figures/stability.svg --json stability.json
#include <memory>

#include "app/commands.h"
#include "app/conventions.h"
#include "app/options.h"
#include "study/stability.h"

namespace anisofit::app {

void register_stability(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "stability",
      "Sweep hard conditions x fitting methods over many seeds and map where fits fail "
      "(docs/stability.md)");
  struct Args {
    study::StabilityOptions study;
    JsonRequest json;
    bool quiet = false;
  };
  auto all = std::make_shared<Args>();
  study::StabilityOptions* args = &all->study;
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
  cmd->add_option("--false-alarms", args->alarm_seeds,
                  "also count the warnings that test the data on clean default fits over this "
                  "many seeds a design (docs/stability.md's false-alarm table)")
      ->check(kPositiveWholeNumber);
  cmd->add_option("--doc", args->doc, "write the map as Markdown to this file");
  cmd->add_option("--chart", args->chart, "write the map's chart (SVG) to this file");
  add_json_options(cmd, &all->json, "the counts", /*legacy_file=*/true);
  cmd->add_flag("--verbose", args->verbose, "describe every fit on stderr");
  add_quiet_flag(cmd, &all->quiet)->excludes("--verbose");
  cmd->callback([all, args] {
    settle_json_options(&all->json);
    args->json = all->json.file;
    args->print_json = all->json.print;
    check_output_format("--doc", args->doc, {".md"}, "Markdown");
    check_output_format("--chart", args->chart, {".svg"}, "SVG");
    check_output_format("--json-out", args->json, {".json"}, "JSON");
    check_outputs({{"--doc", args->doc}, {"--chart", args->chart}, {"--json-out", args->json}}, {});
    study::run_stability(*args);
  });
}

}  // namespace anisofit::app
