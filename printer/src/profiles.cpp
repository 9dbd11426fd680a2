#include "printer/profiles.h"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace rolypoly::printer {
namespace {

Result<nlohmann::json> read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kIo, fmt::format("cannot read {}", path));
  std::stringstream ss;
  ss << in.rdbuf();
  auto j = nlohmann::json::parse(ss.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded())
    return make_error(ErrorCode::kParse, fmt::format("{}: not valid JSON", path));
  return j;
}

std::optional<std::uint16_t> hex16(const nlohmann::json& j) {
  if (!j.is_string()) return std::nullopt;
  const std::string s = j.get<std::string>();
  if (s.size() != 4) return std::nullopt;
  unsigned v = 0;
  for (char c : s) {
    v <<= 4;
    if (c >= '0' && c <= '9')
      v |= static_cast<unsigned>(c - '0');
    else if (c >= 'a' && c <= 'f')
      v |= static_cast<unsigned>(c - 'a' + 10);
    else if (c >= 'A' && c <= 'F')
      v |= static_cast<unsigned>(c - 'A' + 10);
    else
      return std::nullopt;
  }
  return static_cast<std::uint16_t>(v);
}

template <class T>
T get_or(const nlohmann::json& j, const char* key, T fallback) {
  if (!j.is_object() || !j.contains(key)) return fallback;
  const auto& v = j[key];
  if constexpr (std::is_same_v<T, bool>) {
    return v.is_boolean() ? v.get<bool>() : fallback;
  } else if constexpr (std::is_same_v<T, int>) {
    return v.is_number_integer() ? v.get<int>() : fallback;
  } else {
    return v.is_string() ? v.get<std::string>() : fallback;
  }
}

}  // namespace

Result<UsbIdTable> UsbIdTable::parse(const std::string& json_text) {
  auto j = nlohmann::json::parse(json_text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("devices") || !j["devices"].is_array()) {
    return make_error(ErrorCode::kParse, "usb_ids: expected an object with a devices array");
  }
  UsbIdTable table;
  std::size_t i = 0;
  for (const auto& d : j["devices"]) {
    ++i;
    auto vid = d.is_object() && d.contains("vid") ? hex16(d["vid"]) : std::nullopt;
    auto pid = d.is_object() && d.contains("pid") ? hex16(d["pid"]) : std::nullopt;
    if (!vid || !pid) {
      return make_error(ErrorCode::kParse,
                        fmt::format("usb_ids: device {} needs 4-digit hex vid and pid", i));
    }
    UsbDevice dev{*vid,
                  *pid,
                  get_or<std::string>(d, "name", ""),
                  get_or<std::string>(d, "kind", ""),
                  get_or<std::string>(d, "firmware", "unknown"),
                  get_or<bool>(d, "resets_on_open", false)};
    table.devices_.push_back(std::move(dev));
  }
  return table;
}

Result<UsbIdTable> UsbIdTable::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(ErrorCode::kIo, fmt::format("cannot read {}", path));
  std::stringstream ss;
  ss << in.rdbuf();
  auto t = parse(ss.str());
  if (!t.ok()) return make_error(t.error().code, t.error().message, path);
  return t;
}

const UsbDevice* UsbIdTable::match(std::uint16_t vid, std::uint16_t pid) const {
  for (const auto& d : devices_) {
    if (d.vid == vid && d.pid == pid) return &d;
  }
  return nullptr;
}

void FirmwareProfile::apply(ProtocolConfig& config) const {
  config.flow = flow;
  config.command_buffer = command_buffer;
  config.rx_buffer_bytes = rx_buffer_bytes;
  config.resend_sends_ok = resend_sends_ok;
  config.asks_resend = asks_resend;
}

Result<std::map<std::string, FirmwareProfile>> load_firmware_profiles(const std::string& path) {
  auto j = read_json(path);
  if (!j.ok()) return j.error();
  if (!j->is_object() || !j->contains("profiles") || !(*j)["profiles"].is_object()) {
    return make_error(ErrorCode::kParse, fmt::format("{}: expected a profiles object", path));
  }
  std::map<std::string, FirmwareProfile> out;
  for (const auto& [name, p] : (*j)["profiles"].items()) {
    FirmwareProfile fp;
    fp.name = name;
    fp.description = get_or<std::string>(p, "description", "");
    fp.baud = get_or<int>(p, "baud", 115200);
    const std::string flow = get_or<std::string>(p, "flow", "stop-and-wait");
    if (flow != "window" && flow != "stop-and-wait" && flow != "auto") {
      return make_error(
          ErrorCode::kParse,
          fmt::format("{}: profile {}: flow must be window, stop-and-wait or auto", path, name));
    }
    fp.flow = flow == "window" ? FlowMode::kWindow
              : flow == "auto" ? FlowMode::kAuto
                               : FlowMode::kStopAndWait;
    fp.command_buffer = get_or<int>(p, "command_buffer", 1);
    fp.rx_buffer_bytes = get_or<int>(p, "rx_buffer_bytes", 128);
    fp.resend_sends_ok = get_or<bool>(p, "resend_sends_ok", true);
    fp.asks_resend = get_or<bool>(p, "asks_resend", true);
    fp.gcode = get_or<bool>(p, "gcode", true);
    if (fp.command_buffer < 1 || fp.rx_buffer_bytes < 16 || fp.baud <= 0) {
      return make_error(
          ErrorCode::kParse,
          fmt::format("{}: profile {}: buffers and baud must be positive", path, name));
    }
    out[name] = fp;
  }
  return out;
}

}  // namespace rolypoly::printer
