#include "cli/user_config.h"

#include <cstdlib>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "core/file_bytes.h"

namespace rolypoly::cli {

std::filesystem::path user_config_path() {
  if (const char* f = std::getenv("ROLYPOLY_CONFIG"); f != nullptr && f[0] != '\0') return f;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x != nullptr && x[0] != '\0')
    return std::filesystem::path(x) / "rolypoly" / "config.json";
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] != '\0')
    return std::filesystem::path(h) / ".config" / "rolypoly" / "config.json";
  return {};
}

Result<UserConfig> parse_user_config(std::string_view text, const std::filesystem::path& file) {
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object())
    return make_error(ErrorCode::kParse,
                      "the config file is not a JSON object, e.g. {\"printer\": \"prusa_mk3s\"}",
                      file.string());
  UserConfig c;
  c.file = file;
  for (const auto& [key, value] : doc.items()) {
    std::optional<std::string>* slot = key == "printer"    ? &c.printer
                                       : key == "material" ? &c.material
                                       : key == "print"    ? &c.print
                                       : key == "profiles" ? &c.profiles
                                                           : nullptr;
    if (slot == nullptr)
      return make_error(ErrorCode::kParse,
                        fmt::format("unknown key \"{}\" (known: printer, material, print, "
                                    "profiles)",
                                    key),
                        file.string());
    if (!value.is_string() || value.get<std::string>().empty())
      return make_error(ErrorCode::kParse,
                        fmt::format("\"{}\" must be a profile id or file, as a string", key),
                        file.string());
    *slot = value.get<std::string>();
  }
  return c;
}

Result<UserConfig> load_user_config() {
  const std::filesystem::path file = user_config_path();
  std::error_code ec;
  if (file.empty() || !std::filesystem::exists(file, ec)) return UserConfig{};
  Result<std::string> text = read_file_bytes(file, std::uint64_t{1} << 20);
  if (!text) return text.error();
  return parse_user_config(*text, file);
}

}  // namespace rolypoly::cli
