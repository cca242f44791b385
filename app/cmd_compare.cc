// anisofit compare DATA.csv --out DIR: fit every member of the model family, say which one the
// data supports and why, and write the comparison report (report/report.h) into DIR.
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/options.h"
#include "core/error.h"
#include "fit/options.h"
#include "io/manifest.h"
#include "io/staged_dir.h"
#include "report/report.h"

namespace anisofit::app {

void register_compare(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "compare",
      "Fit every model of the family (lambert, takagi-iso, takagi, ohira; psi held and free), "
      "select one by BIC with held-out error beside it, and write a report (HTML, JSON, charts, "
      "renders) into a directory");
  struct Args {
    std::string data, out, residual = "linear";
    int folds = 5, threads = 0;
    std::uint64_t seed = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("data", args->data, "sample file (CSV, see docs/sample-format.md)")->required();
  cmd->add_option("--out", args->out,
                  "report directory (created if missing; an existing one keeps its other files)")
      ->required();
  add_folds_option(cmd, &args->folds);
  add_seed_option(cmd, &args->seed, "seed of the fold assignment");
  cmd->add_option("--residual", args->residual, "linear | log")->capture_default_str();
  add_threads_option(cmd, &args->threads);
  cmd->add_flag("--json", args->json,
                "print report.json on stdout instead of the summary (paths go to stderr)");
  cmd->callback([args] {
    check_output_folder(args->out, "--out");
    const std::string mismatch = manifest_mismatch(args->data);
    if (!mismatch.empty()) std::cerr << "warning: " << mismatch << "\n";
    ComparisonRequest request;
    request.data_path = args->data;
    request.out_dir = args->out;
    request.compare.folds = args->folds;
    request.compare.seed = args->seed;
    request.compare.residual = parse_residual_space(args->residual);
    request.compare.threads = args->threads;
    request.report.generator = std::string("anisofit ") + ANISOFIT_VERSION;
    request.report.command_line = "anisofit compare " + args->data + " --out " + args->out +
                                  " --folds " + std::to_string(args->folds) + " --seed " +
                                  std::to_string(args->seed) + " --residual " + args->residual;
    const ComparisonOutcome outcome =
        run_comparison(request, [](const std::string& line) { std::cerr << line << "\n"; });
    if (args->json) {
      std::cerr << "wrote " << outcome.report.html << "\n";
      std::cout << outcome.report.json.dump(2) << "\n";
      return;
    }
    std::cout << outcome.report.html << "\n";
    for (const std::string& line : outcome.summary) std::cout << line << "\n";
  });
}

}  // namespace anisofit::app
