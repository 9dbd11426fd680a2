#include "cli/printer_support.h"

#include <poll.h>
#include <unistd.h>

#include <fmt/core.h>

#include "cli/profile_paths.h"
#include "printer/profiles.h"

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

void add_printer_flags(CLI::App& cmd, PrinterFlags& flags) {
  cmd.add_option("--port", flags.port, "Serial port (default: the first known printer)");
  cmd.add_option("--baud", flags.baud, "Baud rate (default: the printer profile's, or 115200)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--profile", flags.profile,
                 "Firmware profile from profiles/printers/firmware.json (default: by USB ID)");
  cmd.add_option("--flow", flags.flow, "auto, window or stop-and-wait")
      ->check(CLI::IsMember({"auto", "window", "stop-and-wait"}));
  cmd.add_option("--timeout", flags.timeout_s,
                 "Seconds without an ok before probing with M105 (default 10)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--wait", flags.wait_s,
                 "Seconds to wait for a known printer to be plugged in (without --port)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_flag("--reset-on-close", flags.reset_on_close, "Drop DTR on close (resets most boards)");
  cmd.add_option("--profiles", flags.profiles, "Profiles folder");
}

Result<PrinterSetup> printer_setup(const PrinterFlags& flags) {
  PrinterSetup setup;
  auto table = printer::UsbIdTable::load(usb_ids_path(flags.profiles).string());
  if (!table.ok() && flags.port.empty()) {
    return make_error(table.error().code, table.error().message + "; pass --port",
                      table.error().where);
  }
  auto port = printer::choose_port(table.ok() ? &*table : nullptr, flags.port, flags.wait_s);
  if (!port.ok()) return port.error();
  setup.port = *port;
  setup.profile = flags.profile.empty() ? port->profile : flags.profile;
  int baud = 115200;
  if (!setup.profile.empty()) {
    auto profiles =
        printer::load_firmware_profiles(firmware_profiles_path(flags.profiles).string());
    if (!profiles.ok() || !profiles->count(setup.profile)) {
      return make_error(
          ErrorCode::kInvalidArgument,
          fmt::format("unknown printer profile '{}' (profiles/printers/firmware.json)",
                      setup.profile));
    }
    const printer::FirmwareProfile& fp = profiles->at(setup.profile);
    if (!fp.gcode) return make_error(ErrorCode::kUnsupported, fp.description, setup.port.path);
    fp.apply(setup.protocol);
    baud = fp.baud;
  }
  if (flags.baud) baud = *flags.baud;
  if (flags.flow == "window") setup.protocol.flow = printer::FlowMode::kWindow;
  if (flags.flow == "stop-and-wait") setup.protocol.flow = printer::FlowMode::kStopAndWait;
  setup.protocol.ok_timeout_ms = static_cast<printer::TimeMs>(flags.timeout_s) * 1000;
  setup.port_options.baud = baud;
  setup.port_options.hangup_on_close = flags.reset_on_close;
  return setup;
}

Keyboard::Keyboard(bool also_pipes)
    : enabled_(::isatty(STDIN_FILENO) == 1 || (also_pipes && ::isatty(STDIN_FILENO) == 0)) {}

std::optional<std::string> Keyboard::line() {
  if (!enabled_) return std::nullopt;
  pollfd p{STDIN_FILENO, POLLIN, 0};
  while (!at_end_ && ::poll(&p, 1, 0) > 0) {
    char buf[256];
    const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
    if (n <= 0) {
      at_end_ = true;
      break;
    }
    partial_.append(buf, static_cast<std::size_t>(n));
    if (partial_.find('\n') != std::string::npos) break;
  }
  std::size_t nl = partial_.find('\n');
  if (nl == std::string::npos) {
    if (at_end_ && !partial_.empty())
      nl = partial_.size();  // a last line without newline
    else
      return std::nullopt;
  }
  std::string l = partial_.substr(0, nl);
  partial_.erase(0, std::min(partial_.size(), nl + 1));
  if (!l.empty() && l.back() == '\r') l.pop_back();
  return l;
}

}  // namespace rolypoly::cli
