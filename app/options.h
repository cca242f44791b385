// Options several commands share, defined once: the same name, help, checks and default
// wherever they appear. Each returns the CLI11 option so a command can add to it.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "fit/options.h"
#include "io/atomic_file.h"  // check_outputs

namespace anisofit::app {

// A plain non-negative whole number (CLI11 alone would wrap "-1" into 2^64 - 1).
extern const CLI::Validator kWholeNumber;

// A whole number of at least 1 (a count of things: jobs, tasks, seeds, every N-th sample).
extern const CLI::Validator kPositiveWholeNumber;

// A finite decimal number (no "nan", "inf" or trailing text).
extern const CLI::Validator kFiniteNumber;

// --threads N: 0 uses every hardware thread.
CLI::Option* add_threads_option(CLI::App* cmd, int* threads);
// --folds K: folds of the held-out error; 0 (none) or at least 2. (At most the number of
// usable samples: checked once the data are loaded.)
CLI::Option* add_folds_option(CLI::App* cmd, int* folds);
// --quiet: no progress on standard error (warnings and errors are still said).
CLI::Option* add_quiet_flag(CLI::App* cmd, bool* quiet);
// --seed N: a non-negative whole number below 2^64.
CLI::Option* add_seed_option(CLI::App* cmd, std::uint64_t* seed, const std::string& what);

// --gauge NAME=V, --free NAME and --init NAME=V[,G,B] for a member: each parses
// its text and asks fit/options.h, and a refusal (Error) names the option as it was given.
// --residual and --loss: fit/options.h's words, a refusal naming the option.
ResidualSpace parse_residual_option(const std::string& text);
LossSpec parse_loss_option(const std::string& text);
// --ceiling auto | none | V: the refusal names the option.
Ceiling parse_ceiling_option(const std::string& text);
Gauge parse_gauge_option(const std::string& text, FamilyMember model);
void apply_free_option(const std::string& name, FamilyMember model, FitOptions* options);
void apply_init_option(const std::string& assignment, FamilyMember model, FitOptions* options);

}  // namespace anisofit::app
