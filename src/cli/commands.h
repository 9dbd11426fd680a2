#pragma once
// One file per subcommand; each adds itself to the application. The command's callback
// stores its exit code in `exit_code`.

#include <CLI/CLI.hpp>

namespace rolypoly::cli {

struct CommandContext {
  int exit_code = 0;
};

void add_design_command(CLI::App& app, CommandContext& context);
void add_gcode_stats_command(CLI::App& app, CommandContext& context);
void add_printers_command(CLI::App& app, CommandContext& context);
void add_console_command(CLI::App& app, CommandContext& context);
void add_print_command(CLI::App& app, CommandContext& context);
void add_slice_command(CLI::App& app, CommandContext& context);
void add_verify_command(CLI::App& app, CommandContext& context);
void add_calibrate_command(CLI::App& app, CommandContext& context);
void add_postprocess_command(CLI::App& app, CommandContext& context);

}  // namespace rolypoly::cli
