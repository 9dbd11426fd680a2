#pragma once
// What `printers`, `print` and `console` share: the port and protocol flags and the printer
// they select (port, firmware profile, baud), errors placed for the terminal, typed lines read
// without blocking, and the printer data files under profiles/printers/.

#include <filesystem>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/exit_codes.h"
#include "core/result.h"
#include "printer/ports.h"
#include "printer/protocol.h"
#include "printer/serial_port.h"

namespace rolypoly::cli {

// The error, placed at `where` (a port, a file) when it names no place of its own.
Error placed(Error error, std::string where);

std::filesystem::path usb_ids_path(const std::string& profiles_flag);
std::filesystem::path firmware_profiles_path(const std::string& profiles_flag);

struct PrinterFlags {
  std::string port;
  std::optional<int> baud;
  std::string profile;
  std::string flow = "auto";
  int timeout_s = 10;  // printer/PROTOCOL.md, "Keepalives and timeouts"
  int wait_s = 0;      // for a known printer to be plugged in
  bool reset_on_close = false;
  std::string profiles;
};
void add_printer_flags(CLI::App& cmd, PrinterFlags& flags);

struct PrinterSetup {
  printer::PortChoice port;
  printer::PortOptions port_options;
  printer::ProtocolConfig protocol;
  std::string profile;  // the firmware profile used, empty: none
};
// The port (--port, else the first known printer), the firmware profile (--profile, else by
// USB ID) and what it sets, then the flags over it.
Result<PrinterSetup> printer_setup(const PrinterFlags& flags);

// Lines typed on stdin, read without blocking. On a terminal by default; `also_pipes` reads
// piped input too (scripts driving the console).
class Keyboard {
 public:
  explicit Keyboard(bool also_pipes = false);
  bool enabled() const { return enabled_; }
  bool at_end() const { return at_end_; }
  std::optional<std::string> line();

 private:
  bool enabled_;
  bool at_end_ = false;
  std::string partial_;
};

}  // namespace rolypoly::cli
