// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_fit(CLI::App& root) {
  auto* cmd = root.add_subcommand("fit", "(not built yet)");
  cmd->callback([] { throw Error("'fit' is not built yet"); });
}

}  // namespace anisofit::app
