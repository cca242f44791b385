// anisofit compare DATA.csv --out DIR: fit every member of the model family, say which one the
// data supports and why, and write the comparison report (report/report.h) into DIR.
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/comparison.h"
#include "app/directions.h"
#include "core/error.h"
#include "fit/options.h"
#include "render/render.h"

namespace anisofit::app {

void register_compare(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "compare",
      "Fit every model of the family (lambert, takagi-iso, takagi, ohira; psi held and free), "
      "select one by BIC with held-out error beside it, and write a report (HTML, JSON, charts, "
      "renders) into a directory");
  struct Args {
    std::string data, out, residual = "linear";
    std::string scene = "cylinder", light = "60,0", view = "50,90";
    int folds = 5, threads = 0;
    std::uint64_t seed = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("data", args->data, "sample file (CSV, see docs/sample-format.md)")->required();
  cmd->add_option("--out", args->out,
                  "report directory (created if missing; an existing one keeps its other files)")
      ->required();
  cmd->add_option("--folds", args->folds, "folds of the held-out error (0: none)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the fold assignment")->capture_default_str();
  cmd->add_option("--residual", args->residual, "linear | log")->capture_default_str();
  cmd->add_option("--threads", args->threads, "threads (0: all)")->capture_default_str();
  cmd->add_option("--scene", args->scene,
                  "scene whose renders say which model it needs: cylinder (the paper's figure "
                  "10), disk or sphere")
      ->capture_default_str();
  cmd->add_option("--light", args->light,
                  "light direction THETA,PHI (deg, world frame, theta from +y)")
      ->capture_default_str();
  cmd->add_option("--view", args->view, "eye direction THETA,PHI (deg, world frame)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json,
                "print report.json on stdout instead of the summary (paths go to stderr)");
  cmd->callback([args] {
    if (args->folds == 1 || args->folds < 0) {
      throw Error("--folds must be 0 (no held-out error) or at least 2, got " +
                  std::to_string(args->folds));
    }
    if (args->threads < 0) throw Error("--threads must be >= 0");
    ComparisonRequest request;
    SceneSpec& scene = request.report.scene;
    scene.kind = scene_from_name(args->scene);
    parse_direction("--light", args->light, &scene.light_theta, &scene.light_phi);
    parse_direction("--view", args->view, &scene.view_theta, &scene.view_phi);
    request.data_path = args->data;
    request.out_dir = args->out;
    request.compare.folds = args->folds;
    request.compare.seed = args->seed;
    request.compare.residual = parse_residual_space(args->residual);
    request.compare.threads = args->threads;
    request.report.generator = std::string("anisofit ") + ANISOFIT_VERSION;
    request.report.command_line = "anisofit compare " + args->data + " --out " + args->out +
                                  " --folds " + std::to_string(args->folds) + " --seed " +
                                  std::to_string(args->seed) + " --residual " + args->residual +
                                  " --scene " + args->scene + " --light " + args->light +
                                  " --view " + args->view;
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
