#pragma once
// What `printers`, `print` and `console` share: printer errors placed for the terminal, and
// the printer data files under profiles/printers/.

#include <filesystem>
#include <string>

#include "cli/exit_codes.h"
#include "core/result.h"

namespace rolypoly::cli {

// The error, placed at `where` (a port, a file) when it names no place of its own.
Error placed(Error error, std::string where);

std::filesystem::path usb_ids_path(const std::string& profiles_flag);
std::filesystem::path firmware_profiles_path(const std::string& profiles_flag);

}  // namespace rolypoly::cli
