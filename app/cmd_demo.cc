// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_demo(CLI::App& root) {
  auto* cmd = root.add_subcommand("demo", "(not built yet)");
  cmd->callback([] { throw Error("'demo' is not built yet"); });
}

}  // namespace anisofit::app
