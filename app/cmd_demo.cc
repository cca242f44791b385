// anisofit demo: the comparison report of the bundled brushed-aluminium dataset
// (data/synthetic/brushed_aluminium.csv, made by model T; see data/synthetic/README.md).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/comparison.h"
#include "core/error.h"

namespace anisofit::app {
namespace {

constexpr const char* kDemoData = ANISOFIT_SOURCE_DIR "/data/synthetic/brushed_aluminium.csv";

}  // namespace

void register_demo(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "demo",
      "Compare the models on the bundled brushed-aluminium samples (made by model T, with 150 "
      "same-side grazing samples) and write the report into ./anisofit-demo/");
  struct Args {
    std::string data = kDemoData, out = "anisofit-demo";
    int folds = 5, threads = 0;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--data", args->data, "sample file to use instead of the bundled one")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "report directory")->capture_default_str();
  cmd->add_option("--folds", args->folds, "folds of the held-out error (0: none)")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "threads (0: all)")->capture_default_str();
  cmd->callback([args] {
    if (args->folds == 1 || args->folds < 0) {
      throw Error("--folds must be 0 (no held-out error) or at least 2, got " +
                  std::to_string(args->folds));
    }
    if (args->threads < 0) throw Error("--threads must be >= 0");
    if (args->data == kDemoData && !std::filesystem::exists(args->data)) {
      throw Error("the bundled dataset '" + args->data +
                  "' is missing (the source tree moved?); give one with --data FILE");
    }
    ComparisonRequest request;
    request.data_path = args->data;
    request.out_dir = args->out;
    request.compare.folds = args->folds;
    request.compare.threads = args->threads;
    request.report.generator = std::string("anisofit ") + ANISOFIT_VERSION;
    request.report.command_line =
        "anisofit demo" + (args->data == kDemoData ? std::string() : " --data " + args->data) +
        " --out " + args->out + " --folds " + std::to_string(args->folds);
    const ComparisonOutcome outcome =
        run_comparison(request, [](const std::string& line) { std::cerr << line << "\n"; });
    std::cout << outcome.report.html << "\n";
    for (const std::string& line : outcome.summary) std::cout << line << "\n";
  });
}

}  // namespace anisofit::app
