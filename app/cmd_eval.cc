// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_eval(CLI::App& root) {
  auto* cmd = root.add_subcommand("eval", "(not built yet)");
  cmd->callback([] { throw Error("'eval' is not built yet"); });
}

}  // namespace anisofit::app
