// rolypoly calibrate: measured-density profiles (filled in below).
#include "cli/commands.h"
namespace rolypoly::cli {
void add_calibrate_command(CLI::App&, CommandContext&) {}
}  // namespace rolypoly::cli
