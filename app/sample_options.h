// The options every command that reads a sample file shares: the format and the fit domain
// (io/formats.h). add_sample_options registers them on a subcommand; to_read_options checks
// them and makes the ReadOptions (throws CLI::ValidationError naming the option: a usage
// error, status 2).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "io/formats.h"

namespace anisofit::app {

struct SampleOptionArgs {
  std::string format, encoding = "linear", angles = "radians";
  std::size_t subsample = 1;
  double max_theta = 90.0;
  std::vector<std::string> exclude;
};

void add_sample_options(CLI::App* cmd, SampleOptionArgs* args);
ReadOptions to_read_options(const SampleOptionArgs& args);
// The options as they would be typed again (for a report's command line); empty at defaults.
std::string sample_options_text(const SampleOptionArgs& args);

}  // namespace anisofit::app
