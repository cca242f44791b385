// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_render(CLI::App& root) {
  auto* cmd = root.add_subcommand("render", "(not built yet)");
  cmd->callback([] { throw Error("'render' is not built yet"); });
}

}  // namespace anisofit::app
