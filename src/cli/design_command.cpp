#include <fmt/core.h>

#include "cli/commands.h"
#include "cli/exit_codes.h"

namespace rolypoly::cli {

// Work in progress: the design pipeline lands in the following commits.
void add_design_command(CLI::App& app, CommandContext& context) {
  auto* cmd = app.add_subcommand("design", "Design a roly-poly toy from a closed mesh");
  cmd->callback([&context] {
    fmt::print(stderr, "error: design is not built yet\n");
    context.exit_code = kExitFailure;
  });
}

}  // namespace rolypoly::cli
