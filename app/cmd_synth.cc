// anisofit synth: synthetic samples of a model under a measurement design and a noise model,
// with a JSON manifest beside them (FILE.csv -> FILE.json) that records the true
// parameters, their gauge-invariant quantities, the design, the noise, the seed and the
// command line (as given, so a manifest regenerated from the same directory is identical).
//
//   anisofit synth --model takagi --param a=0.05 --param b=0.25 --param c=1
//       --design planes --grazing 100 --noise-rel 0.01 --seed 1 --out brushed.csv
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/conventions.h"
#include "app/model_choice.h"
#include "app/options.h"
#include "app/progress.h"
#include "brdf/params.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/cleanup.h"
#include "io/csv.h"
#include "io/json_schema.h"
#include "io/json_util.h"
#include "io/manifest.h"
#include "io/sha256.h"
#include "samples/synthetic.h"

namespace anisofit::app {
namespace {

struct SynthOptions {
  std::string model;
  std::vector<std::string> params;
  std::string design = "grid";
  Design d;
  Noise noise;
  std::string outlier_mode = "multiply";
  std::uint64_t seed = 0;
  std::string out;
  JsonRequest json;
  bool quiet = false;
};

// A word as a POSIX shell reads it back.
std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUV"
                                          "WXYZ0123456789_-+=.,/:@%") == std::string::npos;
  if (plain) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The command line as parsed: every option with its value as given, in the order given
// ("--name=value" comes back as "--name value").
std::string command_line(const CLI::App& cmd) {
  std::string line = "anisofit " + cmd.get_name();
  std::map<const CLI::Option*, std::size_t> used;
  for (const CLI::Option* opt : cmd.parse_order()) {
    const std::size_t k = used[opt]++;
    const char delimiter = opt->get_delimiter();
    if (delimiter != '\0' && k > 0) continue;  // its values were all given at the first
    line += " " + opt->get_name();
    if (opt->get_expected_min() == 0) {  // a flag
      continue;
    }
    if (delimiter != '\0') {  // a list ("--phi-i 0,90"), split by CLI11: joined back
      std::string values;
      for (const std::string& v : opt->results()) values += (values.empty() ? "" : ",") + v;
      line += " " + shell_quote(values);
    } else if (k < opt->results().size()) {
      line += " " + shell_quote(opt->results()[k]);
    }
  }
  return line;
}

// FILE.csv -> FILE.json; FILE -> FILE.json.
std::string manifest_path(const std::string& out) {
  std::filesystem::path p(out);
  if (p.extension() == ".json") {
    throw Error("--out " + out + ": the samples need a name whose manifest (.json) differs");
  }
  p.replace_extension(".json");
  return p.string();
}

void run(const CLI::App& cmd, SynthOptions& o) {
  // Samples to standard output, a device or a FIFO come without a manifest file.
  const bool stream = is_stream_output(o.out);
  if (o.json.print && o.out == "-") {
    throw Error(
        "--json prints a summary on standard output, where --out - writes the samples: give "
        "--json-out FILE");
  }
  check_output_format("--out", o.out, {".csv"}, "CSV samples");
  check_output_format("--json-out", o.json.file, {".json"}, "JSON");
  const std::string manifest_file = stream ? std::string() : manifest_path(o.out);
  check_outputs({{"--out", o.out}, {"the manifest", manifest_file}, {"--json-out", o.json.file}},
                {});
  // A JSON beside the samples that synth did not write is kept, and the run refused.
  if (!stream) refuse_foreign_manifest(manifest_file, o.out, "--out");
  const ModelParams params = choose_model(o.model, o.params).params;
  for (const std::string& w : domain_warnings(params)) warn(w);

  o.d.kind = design_kind_from_name(o.design);
  // Options that the chosen design does not use are refused rather than ignored.
  const std::map<std::string, DesignOption> design_flags = {
      {"--theta-step", DesignOption::kThetaStep}, {"--phi-step", DesignOption::kPhiStep},
      {"--theta-max", DesignOption::kThetaMax},   {"--rings", DesignOption::kRings},
      {"--scan-step", DesignOption::kScanStep},   {"--phi-i", DesignOption::kPlanePhiI},
      {"--count", DesignOption::kCount},          {"--light-theta", DesignOption::kLightTheta},
  };
  for (const auto& [flag, option] : design_flags) {
    if (cmd.count(flag) > 0 && !design_uses(o.d.kind, option)) {
      throw Error(flag + " does not apply to --design " + o.design);
    }
  }
  o.noise.outlier_mode = outlier_mode_from_name(o.outlier_mode);
  if (cmd.count("--outlier-mode") + cmd.count("--outlier-factor") > 0 &&
      o.noise.outlier_fraction == 0.0) {
    throw Error("--outlier-mode and --outlier-factor need --outliers FRACTION");
  }

  SynthesisLog log;
  const Dataset data = synthesize(params, o.d, o.noise, o.seed, &log);

  const std::string command = command_line(cmd);
  const std::vector<std::string> comments = {
      stream ? std::string("anisofit synthetic samples")
             : "anisofit synthetic samples; true parameters, design and noise in " +
                   std::filesystem::path(manifest_file).filename().string(),
      command};
  if (stream) {
    write_samples_csv(o.out, data, comments);
  } else {
    Json manifest = with_schema(kSynthManifestSchema, Json::object());
    manifest["format"] = kManifestFormat;
    manifest["samples_file"] = std::filesystem::path(o.out).filename().string();
    manifest["sample_count"] = data.size();
    manifest["channels"] = data.channels;
    manifest["true_model"] = model_to_json(params);
    manifest["design"] = design_to_json(o.d);
    manifest["noise"] = noise_to_json(o.noise);
    manifest["seed"] = o.seed;
    manifest["outlier_rows"] = log.outlier_rows;
    manifest["negative_values"] = log.negative_values;
    manifest["command"] = command;
    // The pair is committed under a lock on the folder (concurrent runs writing the same
    // names commit one pair after the other), and the manifest records the SHA-256 of the
    // samples it describes (io/manifest.h). Both are written in full first; then the manifest
    // is renamed into place, then the samples, with fatal signals held off between the two
    // renames. So the folder holds at every instant the old pair, the new pair, or (SIGKILL
    // between the renames, or a second rename that fails) the new manifest beside the old
    // samples, or beside none, which its SHA-256 shows not to describe them (fit and compare
    // say so): never samples without a manifest, nor a manifest that matches the wrong ones.
    const FolderLock lock(o.out);
    refuse_foreign_manifest(manifest_file, o.out, "--out");  // again: written meanwhile?
    AtomicPath samples(o.out);
    write_temporary(samples,
                    [&](std::ostream& os) { write_samples_csv(os, o.out, data, comments); });
    manifest["samples_sha256"] = sha256_file_hex(samples.temp_path());
    AtomicPath manifest_out(manifest_file);
    write_temporary(manifest_out, [&](std::ostream& os) { os << manifest.dump(2) << "\n"; });
    {
      const SignalHold hold;  // a signal now takes effect once both are in place
      manifest_out.commit();
      test_stop_point("synth-between-commits");
      samples.commit();
    }
  }

  if (log.negative_values > 0) {
    warn(std::to_string(log.negative_values) +
         " BRDF values are negative after noise (kept, as a measurement would)");
  }
  if (o.json.wanted()) {
    Json out = Json::object();
    out["samples"] = o.out;
    out["manifest"] = stream ? Json(nullptr) : Json(manifest_file);
    out["sample_count"] = data.size();
    const nlohmann::ordered_json doc = with_schema(kSynthSummarySchema, out);
    if (!o.json.file.empty()) {
      write_file_atomically(o.json.file, [&](std::ostream& os) { os << doc.dump(2) << "\n"; });
    }
    if (o.json.print) std::cout << doc.dump() << "\n";
  }
  if (!o.json.print) {
    StderrProgress(o.quiet).line("wrote " + std::to_string(data.size()) + " samples to " + o.out +
                                 (stream ? std::string(" (no manifest for a stream)")
                                         : " and the manifest to " + manifest_file));
  }
}

}  // namespace

void register_synth(CLI::App& root) {
  auto o = std::make_shared<SynthOptions>();
  auto* cmd = root.add_subcommand(
      "synth",
      "Synthetic samples of a model under a measurement design and noise, with a "
      "manifest (FILE.json) of the truth");
  cmd->add_option("--model", o->model, model_option_help())->required();
  cmd->add_option("--param", o->params,
                  "name=value (repeatable); takagi: a b c ks kd ka psi, ohira: p q r ks kd ka "
                  "psi, takagi-iso: a c ks kd ka, lambert: kd ka; psi in degrees; ks, kd, ka "
                  "take 1 or 3 (r,g,b) values")
      ->expected(1)
      ->take_all();
  cmd->add_option("--design", o->design, "grid, planes, utia, random, halfdiff or lights")
      ->required();
  cmd->add_option("--theta-step", o->d.theta_step,
                  "grid: light and view polar step; planes: incidence step; halfdiff: theta_d "
                  "step (deg)")
      ->capture_default_str();
  cmd->add_option("--phi-step", o->d.phi_step,
                  "grid: azimuth step; halfdiff: phi_h, phi_d step (deg)")
      ->capture_default_str();
  cmd->add_option("--theta-max", o->d.theta_max,
                  "grid, planes, random: largest polar angle; halfdiff: largest theta_d (deg)")
      ->capture_default_str();
  cmd->add_option("--rings", o->d.rings, "halfdiff: number of theta_h values, 90 (k/rings)^2")
      ->check(kWholeNumber)
      ->capture_default_str();
  cmd->add_option("--scan-step", o->d.scan_step, "planes: view polar step along each scan (deg)")
      ->capture_default_str();
  cmd->add_option("--phi-i", o->d.plane_phi_i,
                  "planes, lights: light azimuths, comma-separated (deg; default 0,45,90)")
      ->delimiter(',')
      ->check(kFiniteNumber);
  cmd->add_option("--light-theta", o->d.light_theta,
                  "lights: light polar angles, comma-separated (deg; default 30,50): one light "
                  "at each of these and each --phi-i")
      ->delimiter(',')
      ->check(kFiniteNumber);
  cmd->add_option("--count", o->d.count, "random, lights: number of samples")
      ->check(kWholeNumber)
      ->capture_default_str();
  cmd->add_option("--retro-cone", o->d.retro_cone,
                  "drop samples whose view is within this angle of the light (deg)")
      ->capture_default_str();
  cmd->add_option("--grazing", o->d.grazing,
                  "add N same-side grazing samples (theta_i, theta_o in [70, 89.9], "
                  "|phi_o - phi_i| <= 60)")
      ->check(kWholeNumber)
      ->capture_default_str();
  cmd->add_option("--theta-ceiling", o->d.theta_ceiling,
                  "largest polar angle of any sample, < 90 (deg)")
      ->capture_default_str();
  cmd->add_option("--noise-rel", o->noise.relative, "relative Gaussian noise: sigma = REL * f");
  cmd->add_option("--noise-floor", o->noise.floor, "additive noise: sigma = FLOOR (1/sr)");
  cmd->add_option("--noise-photon", o->noise.photon_gain,
                  "photon-count noise: variance = GAIN * f, GAIN the BRDF of one count (1/sr)");
  cmd->add_option("--outliers", o->noise.outlier_fraction, "fraction of samples made outliers");
  cmd->add_option("--outlier-mode", o->outlier_mode,
                  "multiply (value * factor) or replace (uniform in [0, max true value])")
      ->capture_default_str();
  cmd->add_option("--outlier-factor", o->noise.outlier_factor, "multiply mode: the factor")
      ->capture_default_str();
  cmd->add_flag("--write-sigma", o->noise.record_sigma,
                "record each sample's noise standard deviation (sigma columns)");
  add_seed_option(cmd, &o->seed, "seed of the random streams (design and noise)")->required();
  cmd->add_option("--out", o->out, "samples file to write (the manifest goes beside it, .json)")
      ->required();
  add_json_options(cmd, &o->json, "a summary");
  add_quiet_flag(cmd, &o->quiet);
  cmd->callback([cmd, o] {
    settle_json_options(&o->json);
    run(*cmd, *o);
  });
}

}  // namespace anisofit::app
