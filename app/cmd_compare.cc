// Placeholder registration; the real command replaces this file.
#include "app/commands.h"
#include "brdf/error.h"

namespace anisofit::app {

void register_compare(CLI::App& root) {
  auto* cmd = root.add_subcommand("compare", "(not built yet)");
  cmd->callback([] { throw Error("'compare' is not built yet"); });
}

}  // namespace anisofit::app
