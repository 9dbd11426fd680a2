#pragma once
// Data from profiles/printers/: the USB IDs of printers and boards (usb_ids.json) and the
// firmware profiles that set flow control and buffers (firmware.json). Parsers never throw
// on malformed files.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "printer/protocol.h"

namespace rolypoly::printer {

struct UsbDevice {
  std::uint16_t vid = 0, pid = 0;
  std::string name;
  std::string kind;      // printer, board, usb-serial
  std::string firmware;  // a firmware.json profile
  bool resets_on_open = false;
};

class UsbIdTable {
 public:
  static Result<UsbIdTable> load(const std::string& path);
  static Result<UsbIdTable> parse(const std::string& json_text);
  const UsbDevice* match(std::uint16_t vid, std::uint16_t pid) const;
  const std::vector<UsbDevice>& devices() const { return devices_; }

 private:
  std::vector<UsbDevice> devices_;
};

struct FirmwareProfile {
  std::string name, description;
  int baud = 115200;
  FlowMode flow = FlowMode::kStopAndWait;
  int command_buffer = 1;
  int rx_buffer_bytes = 128;
  bool resend_sends_ok = true;
  bool asks_resend = true;
  bool gcode = true;  // false: the device does not speak G-code (a Klipper MCU)
  void apply(ProtocolConfig& config) const;
};

Result<std::map<std::string, FirmwareProfile>> load_firmware_profiles(const std::string& path);

}  // namespace rolypoly::printer
