// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_synth(CLI::App& root) {
  auto* cmd = root.add_subcommand("synth", "(not built yet)");
  cmd->callback([] { throw Error("'synth' is not built yet"); });
}

}  // namespace anisofit::app
