#include <cstdio>
#include <exception>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/suggest.h"

int main(int argc, char** argv) {
  using namespace rolypoly::cli;
  CLI::App app{"rolypoly: turn a closed mesh into a 3D-printable roly-poly toy that rights itself"};
  const std::string version = std::string("rolypoly ") + ROLYPOLY_VERSION;
  app.set_version_flag("-V,--version", version);
  app.require_subcommand(1);
  CommandContext context;
  add_design_command(app, context);
  add_gcode_stats_command(app, context);
  add_printers_command(app, context);
  add_print_command(app, context);
  add_console_command(app, context);
  add_slice_command(app, context);
  add_verify_command(app, context);
  add_calibrate_command(app, context);
  add_postprocess_command(app, context);
  app.add_subcommand("version", "Print rolypoly's version")->callback([version] {
    fmt::print("{}\n", version);
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    if (code != 0) {
      const std::string hint = suggestion_for(app, argc, argv);
      if (!hint.empty()) fmt::print(stderr, "  hint: {}\n", hint);
    }
    return code == 0 ? kExitOk : kExitUsage;
  }
  return context.exit_code;
}
