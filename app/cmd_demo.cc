// anisofit demo: the comparison report of the bundled brushed-aluminium dataset
// (data/synthetic/brushed_aluminium.csv, made by model T; see data/synthetic/README.md).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/comparison.h"
#include "app/conventions.h"
#include "app/options.h"
#include "app/progress.h"
#include "core/error.h"
#include "io/staged_dir.h"

namespace anisofit::app {
namespace {

constexpr const char* kDemoFile = "brushed_aluminium.csv";

// The bundled dataset, found from the running binary: PREFIX/bin/anisofit reads
// PREFIX/share/anisofit/ (cmake --install), build/anisofit reads build/share/anisofit/.
// Empty if neither exists.
std::string bundled_data() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  for (const std::filesystem::path& dir :
       {exe.parent_path() / ANISOFIT_DATA_FROM_BIN, exe.parent_path() / "share" / "anisofit"}) {
    const std::filesystem::path file = (dir / kDemoFile).lexically_normal();
    if (std::filesystem::is_regular_file(file, ec)) return file.string();
  }
  return "";
}

}  // namespace

void register_demo(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "demo",
      "Compare the models on the bundled brushed-aluminium samples (made by model T, with 150 "
      "same-side grazing samples) and write the report into ./anisofit-demo/");
  struct Args {
    std::string data, out = "anisofit-demo";
    int folds = 5, threads = 0;
    JsonRequest json;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--data", args->data,
                  "sample file to use instead of the bundled one (share/anisofit/" +
                      std::string(kDemoFile) + " beside the binary's folder)");
  cmd->add_option("--out", args->out, "report directory")->capture_default_str();
  add_folds_option(cmd, &args->folds);
  add_threads_option(cmd, &args->threads);
  add_json_options(cmd, &args->json, "the report (report.json)");
  add_quiet_flag(cmd, &args->quiet);
  cmd->callback([args] {
    settle_json_options(&args->json);
    refuse_stream_folder("--out", args->out);
    check_output_folder(args->out, "--out");
    check_output_format("--json-out", args->json.file, {".json"}, "JSON");
    check_outputs({{"--json-out", args->json.file}}, {});
    const bool bundled = args->data.empty();
    const std::string data = bundled ? bundled_data() : args->data;
    if (data.empty()) {
      throw Error(std::string("the bundled dataset ") + kDemoFile +
                  " is not installed beside this binary (expected in ../share/anisofit/ or "
                  "share/anisofit/ next to it; run cmake --install); give one with --data FILE");
    }
    ComparisonRequest request;
    request.data_path = data;
    request.out_dir = args->out;
    request.compare.folds = args->folds;
    request.compare.threads = args->threads;
    request.read.threads = args->threads;
    request.report.generator = std::string("anisofit ") + ANISOFIT_VERSION;
    request.report.command_line = "anisofit demo" +
                                  (bundled ? std::string() : " --data " + args->data) + " --out " +
                                  args->out + " --folds " + std::to_string(args->folds);
    StderrProgress say(args->quiet);
    const ComparisonOutcome outcome = run_comparison(request, say.sink());
    say_report(outcome, args->json, say);
  });
}

}  // namespace anisofit::app
