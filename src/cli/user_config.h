#pragma once
// The user's defaults (README "Installing"): $XDG_CONFIG_HOME/rolypoly/config.json (default
// ~/.config/rolypoly/config.json), or the file $ROLYPOLY_CONFIG names, e.g.
//   {"printer": "creality_ender3", "material": "petg", "print": "standard_0.2mm",
//    "profiles": "/home/me/rolypoly-profiles"}
// An option on the command line wins over the file; the file wins over the built-in default.

#include <filesystem>
#include <optional>
#include <string>

#include "core/result.h"

namespace rolypoly::cli {

struct UserConfig {
  std::filesystem::path file;  // where it was read from; empty when there is none
  std::optional<std::string> printer, material, print, profiles;
};

// The config file's place, whether or not it exists.
std::filesystem::path user_config_path();

// No file: an empty config. Errors: kParse naming the file and the key for a file that is not
// a JSON object of strings with known keys.
Result<UserConfig> load_user_config();
Result<UserConfig> parse_user_config(std::string_view text, const std::filesystem::path& file);

}  // namespace rolypoly::cli
