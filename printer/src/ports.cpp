#include "printer/ports.h"

#include <libserialport.h>
#include <libusb.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

std::string str(const char* s) { return s ? std::string(s) : std::string(); }

int hotplug_arrived(libusb_context*, libusb_device* device, libusb_hotplug_event, void* user) {
  auto* count = static_cast<int*>(user);
  libusb_device_descriptor d{};
  if (libusb_get_device_descriptor(device, &d) == 0) ++*count;
  return 0;
}

}  // namespace

Result<std::vector<PortInfo>> list_ports(const UsbIdTable& table) {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    return make_error(ErrorCode::kDevice, "libserialport could not list the serial ports");
  }
  std::vector<PortInfo> out;
  for (sp_port** p = ports; *p; ++p) {
    PortInfo info;
    info.path = str(sp_get_port_name(*p));
    info.description = str(sp_get_port_description(*p));
    const sp_transport t = sp_get_port_transport(*p);
    info.transport = t == SP_TRANSPORT_USB         ? "usb"
                     : t == SP_TRANSPORT_BLUETOOTH ? "bluetooth"
                                                   : "native";
    if (t == SP_TRANSPORT_USB) {
      int vid = 0, pid = 0;
      if (sp_get_port_usb_vid_pid(*p, &vid, &pid) == SP_OK) {
        info.vid = static_cast<std::uint16_t>(vid);
        info.pid = static_cast<std::uint16_t>(pid);
        info.has_usb_ids = true;
        info.match = table.match(info.vid, info.pid);
      }
      info.serial = str(sp_get_port_usb_serial(*p));
      info.manufacturer = str(sp_get_port_usb_manufacturer(*p));
      info.product = str(sp_get_port_usb_product(*p));
    }
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return out;
}

Result<std::vector<UsbInfo>> list_usb_matches(const UsbIdTable& table) {
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) return make_error(ErrorCode::kDevice, "libusb could not start");
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  std::vector<UsbInfo> out;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
    const UsbDevice* m = table.match(d.idVendor, d.idProduct);
    if (!m) continue;
    out.push_back({d.idVendor, d.idProduct, libusb_get_bus_number(list[i]),
                   libusb_get_device_address(list[i]), m});
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

Result<PortInfo> wait_for_printer(const UsbIdTable& table, int timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  auto find = [&]() -> std::optional<PortInfo> {
    auto ports = list_ports(table);
    if (!ports.ok()) return std::nullopt;
    for (auto& p : *ports) {
      if (p.match) return p;
    }
    return std::nullopt;
  };
  if (auto p = find()) return *p;
  libusb_context* ctx = nullptr;
  const bool usb = libusb_init(&ctx) == 0;
  int arrivals = 0;
  libusb_hotplug_callback_handle handle{};
  const bool hotplug = usb && libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) &&
                       libusb_hotplug_register_callback(
                           ctx, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, LIBUSB_HOTPLUG_NO_FLAGS,
                           LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
                           LIBUSB_HOTPLUG_MATCH_ANY, hotplug_arrived, &arrivals, &handle) == 0;
  std::optional<PortInfo> found;
  while (std::chrono::steady_clock::now() < end && !found) {
    if (hotplug) {
      timeval tv{0, 500000};
      libusb_handle_events_timeout_completed(ctx, &tv, nullptr);
      // The tty node appears a moment after the USB device: look again after each arrival,
      // and every half second in case one was missed.
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    found = find();
  }
  if (hotplug) libusb_hotplug_deregister_callback(ctx, handle);
  if (usb) libusb_exit(ctx);
  if (found) return *found;
  return make_error(ErrorCode::kTimeout,
                    fmt::format("no known printer was plugged in within {} s; pass --port for one "
                                "the table does not know",
                                timeout_s));
}

Result<PortChoice> choose_port(const UsbIdTable* table, const std::string& requested, int wait_s) {
  PortChoice choice;
  if (requested.empty()) {
    if (table == nullptr) {
      return make_error(ErrorCode::kInvalidArgument,
                        "no port given and no USB ID table to find a printer with");
    }
    auto found = wait_for_printer(*table, wait_s);
    if (!found.ok()) return found.error();
    choice.path = found->path;
    choice.usb = found->has_usb_ids;
    choice.vid = found->vid;
    choice.pid = found->pid;
    choice.serial = found->serial;
    if (found->match) {
      choice.profile = found->match->firmware;
      choice.board = found->match->name;
    }
    return choice;
  }
  choice.path = requested;
  if (table == nullptr) return choice;
  // /dev/serial/by-id/... links resolve to the tty libserialport lists.
  char resolved[4096];
  const ssize_t n = ::readlink(requested.c_str(), resolved, sizeof resolved - 1);
  std::string real = requested;
  if (n > 0) {
    resolved[n] = 0;
    real = resolved[0] == '/' ? std::string(resolved)
                              : requested.substr(0, requested.rfind('/') + 1) + resolved;
  }
  if (auto ports = list_ports(*table); ports.ok()) {
    for (const auto& p : *ports) {
      if (p.path != requested && p.path != real) continue;
      choice.usb = p.has_usb_ids;
      choice.vid = p.vid;
      choice.pid = p.pid;
      choice.serial = p.serial;
      if (p.match) {
        choice.profile = p.match->firmware;
        choice.board = p.match->name;
      }
    }
  }
  return choice;
}

Result<std::string> wait_for_same_printer(const PortChoice& choice, int timeout_s,
                                          const std::function<bool()>& keep_waiting) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  const UsbIdTable none;
  for (;;) {
    if (choice.usb) {
      if (auto ports = list_ports(none); ports.ok()) {
        for (const auto& p : *ports) {
          if (p.has_usb_ids && p.vid == choice.vid && p.pid == choice.pid &&
              p.serial == choice.serial) {
            return p.path;
          }
        }
      }
    } else {
      struct stat st {};
      // The path is back and is a terminal device again (a link now pointing at a new one).
      if (::stat(choice.path.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) return choice.path;
    }
    if (std::chrono::steady_clock::now() >= end) break;
    if (keep_waiting && !keep_waiting()) {
      return make_error(ErrorCode::kCancelled, "stopped waiting for the printer to come back");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(choice.usb ? 500 : 50));
  }
  return make_error(
      ErrorCode::kDevice,
      choice.usb
          ? fmt::format("the printer ({:04x}:{:04x}, serial {}) did not come back within {} s",
                        choice.vid, choice.pid, choice.serial.empty() ? "-" : choice.serial,
                        timeout_s)
          : fmt::format("{} did not come back within {} s", choice.path, timeout_s));
}

}  // namespace rolypoly::printer
