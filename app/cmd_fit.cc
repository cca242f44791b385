// anisofit fit DATA.csv --model ... : fit one member of the model family to a sample file.
#include <chrono>
#include <iostream>
#include <string>

#include "app/commands.h"
#include "app/conventions.h"
#include "app/options.h"
#include "app/progress.h"
#include "app/sample_options.h"
#include "brdf/family.h"
#include "core/error.h"
#include "core/format.h"
#include "fit/light_scale.h"
#include "fit/solver.h"
#include "io/atomic_file.h"
#include "io/fit_json.h"
#include "io/formats.h"
#include "io/manifest.h"

namespace anisofit::app {

void register_fit(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "fit",
      "Fit a model (takagi, ohira, takagi-iso, lambert) to a sample file; no initial "
      "guess needed");
  struct Args {
    std::string data, model = "takagi", gauge, residual = "linear", loss = "none", ceiling = "auto";
    JsonRequest json;
    std::vector<std::string> free, init;
    int starts = 4, threads = 0;
    bool outside_domain = false, quiet = false;
    SampleOptionArgs read;
  };
  auto args = std::make_shared<Args>();
  // Required, but checked after parsing: `fit --json s.csv` gives s.csv to --json's old
  // FILE value (conventions.h settle_json_options).
  cmd->add_option(
      "data", args->data,
      "sample file (CSV, UTIA, ALTA, ASTM, MERL, MIT, RGL; docs/formats.md; '-': stdin)");
  add_sample_options(cmd, &args->read);
  cmd->add_option("--model", args->model, "takagi | ohira | takagi-iso | lambert")
      ->capture_default_str();
  cmd->add_option("--free", args->free,
                  "also fit psi (scratch angle), ka (ambient), light-scale (one scale per fixed "
                  "light, the brightest held at 1), or the instrument's angle offsets dtheta-i, "
                  "dtheta-o, dphi (docs/fitting.md); repeatable");
  cmd->add_option("--gauge", args->gauge, "hold c=V (r=V for ohira; default c=1 / r=1) or ks=V");
  cmd->add_option("--residual", args->residual, "linear | log")->capture_default_str();
  cmd->add_option(
         "--loss", args->loss,
         "none | huber:S | cauchy:S (S in residual units) | huber:auto | cauchy:auto (S from the "
         "data: docs/fitting.md)")
      ->capture_default_str();
  cmd->add_option("--ceiling", args->ceiling,
                  "auto | none | V: samples at the instrument's ceiling V (BRDF, 1/sr, every "
                  "channel) are fitted as censored (the model only has to reach V there); auto "
                  "finds a pile-up at the data's largest value (docs/fitting.md)")
      ->capture_default_str();
  cmd->add_option("--starts", args->starts, "grid starts polished by Ceres")
      ->check(kWholeNumber)
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  std::string init_names;  // brdf/family.h member_param_names
  for (const FamilyMember m : kFamily) {
    init_names += std::string(init_names.empty() ? "" : ", ") + std::string(member_name(m));
    for (std::string_view n : member_param_names(m)) init_names += " " + std::string(n);
  }
  cmd->add_option("--init", args->init,
                  "start from name=value instead of the grid (psi in deg); the model's own "
                  "parameters only: " +
                      init_names);
  add_threads_option(cmd, &args->threads);
  cmd->add_flag("--outside-paper-domain", args->outside_domain,
                "drop the paper's domain bounds (a <= b <= c; p, q < r), keep positivity");
  add_json_options(cmd, &args->json, "the fit", /*legacy_file=*/true);
  add_quiet_flag(cmd, &args->quiet);
  cmd->callback([args] {
    settle_json_options(&args->json, &args->data);
    if (args->data.empty()) throw CLI::RequiredError("data");
    check_outputs({{"--json-out", args->json.file}}, {args->data});
    check_output_format("--json-out", args->json.file, {".json"}, "JSON");
    StderrProgress say(args->quiet);
    FitOptions options;
    try {  // a malformed or refused option value is a usage error: status 2
      options.model = member_from_name(args->model);
      for (const std::string& f : args->free) apply_free_option(f, options.model, &options);
      if (!args->gauge.empty()) options.gauge = parse_gauge_option(args->gauge, options.model);
      options.residual = parse_residual_option(args->residual);
      options.loss = parse_loss_option(args->loss);
      options.ceiling = parse_ceiling_option(args->ceiling);
      for (const std::string& i : args->init) apply_init_option(i, options.model, &options);
    } catch (const Error& e) {
      throw CLI::ValidationError(e.what());
    }
    options.starts = args->starts;
    options.threads = args->threads;
    options.paper_domain = !args->outside_domain;

    ReadOptions read = to_read_options(args->read);
    read.threads = args->threads;
    read.sha256 = manifest_may_lie_beside(args->data);  // hashed as read, not read again
    const auto t0 = std::chrono::steady_clock::now();
    ReadReport report;
    const Dataset data = read_dataset(args->data, read, &report);
    const double load_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::string& w : report.warnings) warn(w);
    const std::string mismatch = manifest_mismatch(args->data, report.sha256);
    if (!mismatch.empty()) warn(mismatch);
    if (report.format != "csv" || report.kept != report.records) say.line(report.domain);
    for (const std::string& c : report.checks) say.line(c);

    if (options.free_light_scale) {  // an option the data cannot take: a usage error
      const std::string refusal = light_scale_refusal(data, options);
      if (!refusal.empty()) throw CLI::ValidationError(refusal);
    }
    const FitResult result = fit(data, options);
    for (const Warning& w : result.warnings) warn(warning_message(w));
    const nlohmann::ordered_json j = fit_file_json(result, args->data, load_seconds);
    if (!args->json.file.empty()) {
      write_file_atomically(args->json.file, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
      say.line("wrote " + args->json.file);
    }
    if (args->json.print) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "data " << args->data << " (loaded in " << format_sig(load_seconds) << " s)\n"
                << fit_result_summary(result, SummaryWarnings::kOmit);
    }
  });
}

}  // namespace anisofit::app
