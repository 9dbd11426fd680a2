#pragma once
// Finding printers: serial ports from libserialport (with USB VID:PID, serial number,
// manufacturer and product), USB devices from libusb (boards without a serial port show up
// too), matched against the USB ID table; and waiting for one to be plugged in (hotplug).

#include <cstdint>
#include <string>
#include <vector>

#include "printer/profiles.h"
#include "printer/status.h"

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

}  // namespace rolypoly::printer
