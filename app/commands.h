// Subcommands of the anisofit command line. Each registers itself on the root CLI11 app
// and runs from its callback. A command reports user errors by throwing anisofit::Error
// (main prints the message and exits with status 1); usage errors are CLI11's (status 2).
#pragma once

#include <CLI/CLI.hpp>

namespace anisofit::app {

void register_eval(CLI::App& root);
void register_synth(CLI::App& root);
void register_fit(CLI::App& root);
void register_compare(CLI::App& root);
void register_render(CLI::App& root);
void register_demo(CLI::App& root);
void register_stability(CLI::App& root);
void register_tabulate(CLI::App& root);
void register_export(CLI::App& root);

}  // namespace anisofit::app
