#pragma once
// Finding printers: serial ports from libserialport (with USB VID:PID, serial number,
// manufacturer and product), USB devices from libusb (boards without a serial port show up
// too), matched against the USB ID table; and waiting for one to be plugged in (hotplug).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"
#include "printer/profiles.h"

namespace rolypoly::printer {

struct PortInfo {
  std::string path;         // /dev/ttyACM0
  std::string description;  // libserialport's description
  std::string transport;    // usb, native, bluetooth
  std::uint16_t vid = 0, pid = 0;
  bool has_usb_ids = false;
  std::string serial, manufacturer, product;
  const UsbDevice* match = nullptr;  // in the table given to list_ports
};

// Serial ports the system knows (pseudo-terminals are not listed: pass them by path).
Result<std::vector<PortInfo>> list_ports(const UsbIdTable& table);

struct UsbInfo {
  std::uint16_t vid = 0, pid = 0;
  int bus = 0, address = 0;
  const UsbDevice* match = nullptr;
};

// USB devices that match the table, whether or not a serial port exists for them.
Result<std::vector<UsbInfo>> list_usb_matches(const UsbIdTable& table);

// Waits until a serial port whose USB IDs match the table appears (already plugged in counts),
// using libusb hotplug events when the platform has them and polling otherwise.
Result<PortInfo> wait_for_printer(const UsbIdTable& table, int timeout_s);

// The port a print goes to, and what identifies the printer behind it: its USB VID:PID and
// serial number when the port is a USB one (to find it again when it re-enumerates, maybe as
// another /dev/ttyACMn), else its path (a pseudo-terminal, a /dev/serial/by-id/ link).
struct PortChoice {
  std::string path;
  std::string profile;  // the firmware profile its USB ID names; empty when unknown
  std::string board;    // the matched printer or board, for messages; empty when unknown
  bool usb = false;
  std::uint16_t vid = 0, pid = 0;
  std::string serial;
};

// `requested` when given (its USB identity looked up, when it has one), else the first port
// whose USB ID the table knows, waiting up to wait_s seconds for one to be plugged in.
Result<PortChoice> choose_port(const UsbIdTable* table, const std::string& requested, int wait_s);

// After the printer vanished (unplugged, re-enumerated): waits until the same printer is
// back — the same VID:PID and serial number on any port, or the same path for a port without
// a USB identity — and returns its path. `keep_waiting` is asked every half second (false:
// the user gave up).
Result<std::string> wait_for_same_printer(const PortChoice& choice, int timeout_s,
                                          const std::function<bool()>& keep_waiting = {});

}  // namespace rolypoly::printer
