#include "cli/printer_support.h"

#include "cli/profile_paths.h"

namespace rolypoly::cli {

Error placed(Error error, std::string where) {
  if (error.where.empty()) error.where = std::move(where);
  return error;
}

std::filesystem::path usb_ids_path(const std::string& profiles_flag) {
  return profiles_dir(profiles_flag) / "printers" / "usb_ids.json";
}

std::filesystem::path firmware_profiles_path(const std::string& profiles_flag) {
  return profiles_dir(profiles_flag) / "printers" / "firmware.json";
}

}  // namespace rolypoly::cli
