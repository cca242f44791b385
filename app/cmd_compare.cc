// anisofit compare DATA.csv --out DIR: fit every member of the model family, say which one the
// data supports and why, and write the comparison report (report/report.h) into DIR.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/compare_batch.h"
#include "app/comparison.h"
#include "app/conventions.h"
#include "app/directions.h"
#include "app/options.h"
#include "app/progress.h"
#include "app/sample_options.h"
#include "core/error.h"
#include "fit/light_scale.h"
#include "fit/options.h"
#include "io/manifest.h"
#include "io/staged_dir.h"
#include "render/render.h"

namespace anisofit::app {

namespace {

// --free: light-scale alone (psi is tried held and free by the comparison itself).
void apply_free_options(const std::vector<std::string>& free, ComparisonRequest* request) {
  for (const std::string& f : free) {
    if (f != "light-scale") {
      throw CLI::ValidationError(
          "--free", "compare frees light-scale only, not '" + f +
                        "': every anisotropic member is fitted with psi held and with psi free, "
                        "and the other parameters are the models' own (use fit --free " +
                        f + " to fit one model so)");
    }
    request->compare.free_light_scale = true;
  }
}

// --free light-scale on samples it cannot apply to is a usage error, said before any fit (a
// batch's material says it as its error instead, from compare_models).
void refuse_light_scale(const ComparisonRequest& request, const Dataset& data) {
  if (!request.compare.free_light_scale) return;
  FitOptions o;
  o.loss = request.compare.loss;
  const std::string refusal = light_scale_refusal(data, o);
  if (!refusal.empty()) throw CLI::ValidationError(refusal + " ('" + request.data_path + "')");
}

}  // namespace

void register_compare(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "compare",
      "Fit every model of the family (lambert, takagi-iso, takagi, ohira; psi held and free), "
      "select one by BIC with held-out error beside it, and write a report (HTML, JSON, charts, "
      "renders) into a directory");
  struct Args {
    std::vector<std::string> data;
    std::string out, residual = "linear", ceiling = "auto";
    std::vector<std::string> free;
    int jobs = 1, task_index = 0, task_count = 1;
    bool merge = false;
    std::string scene = "cylinder", light = "60,0", view = "50,90";
    int folds = 5, threads = 0;
    std::uint64_t seed = 1;
    JsonRequest json;
    bool quiet = false;
    SampleOptionArgs read;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("data", args->data,
                  "sample file (CSV, UTIA, ALTA, ASTM, MERL, MIT, RGL; docs/formats.md); several "
                  "files, a folder or a .list file make a batch (docs/batch.md)")
      ->required();
  add_sample_options(cmd, &args->read);
  cmd->add_option("--out", args->out,
                  "report directory (created if missing; an existing one keeps its other files)")
      ->required();
  add_folds_option(cmd, &args->folds);
  add_seed_option(cmd, &args->seed, "seed of the fold assignment");
  cmd->add_option("--residual", args->residual, "linear | log")->capture_default_str();
  cmd->add_option("--ceiling", args->ceiling,
                  "auto | none | V: samples at the instrument's ceiling V (BRDF, 1/sr) fitted as "
                  "censored in every candidate, as fit --ceiling (docs/fitting.md)")
      ->capture_default_str();
  cmd->add_option("--free", args->free,
                  "light-scale: one scale per fixed light, estimated once and divided out of "
                  "the data every candidate sees (docs/fitting.md); psi is tried held and free "
                  "by the comparison itself");
  add_threads_option(cmd, &args->threads);
  cmd->add_option("--jobs", args->jobs, "batch: materials compared at once")
      ->check(kPositiveWholeNumber)
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--task-index", args->task_index,
                  "batch: this task's index (a scheduler's array index, from 0)")
      ->check(kWholeNumber);
  cmd->add_option("--task-count", args->task_count,
                  "batch: the number of tasks; task i compares materials i, i + n, ...")
      ->check(kPositiveWholeNumber);
  cmd->add_flag("--merge", args->merge,
                "batch: compare nothing, write DIR/index.html, summary.csv and summary.json from "
                "the reports");
  cmd->add_option("--scene", args->scene,
                  "scene whose renders say which model it needs: cylinder (the paper's figure "
                  "10), disk or sphere")
      ->capture_default_str();
  cmd->add_option("--light", args->light,
                  "light direction THETA,PHI (deg, world frame, theta from +y)")
      ->capture_default_str();
  cmd->add_option("--view", args->view, "eye direction THETA,PHI (deg, world frame)")
      ->capture_default_str();
  add_json_options(cmd, &args->json, "the report (report.json)");
  add_quiet_flag(cmd, &args->quiet);
  cmd->callback([args] {
    settle_json_options(&args->json);
    refuse_stream_folder("--out", args->out);
    if (args->task_index >= args->task_count) {
      throw CLI::ValidationError("--task-index", "task " + std::to_string(args->task_index) +
                                                     " does not exist: tasks are numbered from 0 "
                                                     "to --task-count - 1 (" +
                                                     std::to_string(args->task_count - 1) + ")");
    }
    check_output_folder(args->out, "--out");
    check_output_format("--json-out", args->json.file, {".json"}, "JSON");
    check_outputs({{"--json-out", args->json.file}}, args->data);
    StderrProgress say(args->quiet);
    for (const std::string& input : args->data) {
      const std::string mismatch = manifest_mismatch(input);
      if (!mismatch.empty()) say.notice("warning: " + mismatch);
    }
    ComparisonRequest request;
    const std::string data = args->data.front();
    request.data_path = data;
    request.read = to_read_options(args->read);
    request.read.threads = args->threads;
    SceneSpec& scene = request.report.scene;
    scene.kind = scene_from_name(args->scene);
    parse_direction("--light", args->light, &scene.light_theta, &scene.light_phi);
    parse_direction("--view", args->view, &scene.view_theta, &scene.view_phi);
    request.out_dir = args->out;
    request.compare.folds = args->folds;
    request.compare.seed = args->seed;
    request.compare.residual = parse_residual_option(args->residual);
    try {  // a refused value is a usage error: status 2, as fit's
      request.compare.ceiling = parse_ceiling_option(args->ceiling);
    } catch (const Error& e) {
      throw CLI::ValidationError(e.what());
    }
    apply_free_options(args->free, &request);
    request.compare.threads = args->threads;
    request.report.generator = std::string("anisofit ") + ANISOFIT_VERSION;
    const std::string options_text =
        " --folds " + std::to_string(args->folds) + " --seed " + std::to_string(args->seed) +
        " --residual " + args->residual + " --ceiling " + args->ceiling +
        (request.compare.free_light_scale ? " --free light-scale" : "") +
        sample_options_text(args->read) + " --scene " + args->scene + " --light " + args->light +
        " --view " + args->view;
    request.report.command_line = "anisofit compare " + data + " --out " + args->out + options_text;
    std::error_code ec;
    const bool batch = args->data.size() > 1 || std::filesystem::is_directory(data, ec) ||
                       std::filesystem::path(data).extension() == ".list" || args->merge ||
                       args->task_count > 1 || args->jobs > 1;
    if (batch) {
      if (args->json.wanted()) {
        throw Error(
            "--json and --json-out give one report; a batch writes DIR/summary.csv and "
            "DIR/summary.json");
      }
      BatchRequest b;
      b.inputs = args->data;
      b.out_dir = args->out;
      b.base = request;
      b.options_text = options_text;
      b.jobs = args->jobs;
      b.task_index = args->task_index;
      b.task_count = args->task_count;
      b.merge_only = args->merge;
      const int failed = run_batch(b, say.sink());
      if (failed > 0) {
        throw Error(std::to_string(failed) + " material(s) failed; their errors are in " +
                    args->out + "/index.html");
      }
      if (args->task_count == 1 || args->merge) std::cout << args->out << "/index.html\n";
      return;
    }
    request.check_data = [&request](const Dataset& d) { refuse_light_scale(request, d); };
    const ComparisonOutcome outcome = run_comparison(request, say.sink());
    say_report(outcome, args->json, say);
  });
}

}  // namespace anisofit::app
