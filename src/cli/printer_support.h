#pragma once
// What `printers` and `print` share: the printer library's status as a CLI error and exit
// code, and the printer data files under profiles/printers/.

#include <filesystem>
#include <string>

#include "cli/exit_codes.h"
#include "core/result.h"
#include "printer/status.h"

namespace rolypoly::cli {

Error to_error(const printer::Status& status, std::string where = {});
ExitCode exit_code_for(const printer::Status& status);

std::filesystem::path usb_ids_path(const std::string& profiles_flag);
std::filesystem::path firmware_profiles_path(const std::string& profiles_flag);

}  // namespace rolypoly::cli
