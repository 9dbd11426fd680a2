// rolypoly printers [--wait]: serial ports with their USB identity and the printer or board
// they match (profiles/printers/usb_ids.json); --wait blocks until one is plugged in.

#include <set>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/printer_support.h"
#include "cli/terminal.h"
#include "printer/ports.h"

namespace rolypoly::cli {
namespace {

struct PrintersArgs {
  bool wait = false;
  int timeout_s = 60;
  bool json = false;
  std::string profiles;
};

std::string ids(const printer::PortInfo& p) {
  return p.has_usb_ids ? fmt::format("{:04x}:{:04x}", p.vid, p.pid) : "-";
}

int run_printers(const PrintersArgs& args) {
  Terminal term(detect_terminal(false));
  const std::string table_path = usb_ids_path(args.profiles).string();
  auto table = printer::UsbIdTable::load(table_path);
  if (!table.ok()) {
    term.error(placed(table.error(), table_path), "pass --profiles with the profiles folder");
    return kExitInput;
  }
  if (args.wait) {
    term.info(
        fmt::format("waiting up to {} s for a known printer to be plugged in...", args.timeout_s));
    auto found = printer::wait_for_printer(*table, args.timeout_s);
    if (!found.ok()) {
      term.error(found.error());
      return kExitDevice;
    }
  }
  auto ports = printer::list_ports(*table);
  if (!ports.ok()) {
    term.error(ports.error());
    return kExitDevice;
  }
  auto usb = printer::list_usb_matches(*table);
  std::set<std::pair<int, int>> with_port;
  for (const auto& p : *ports) {
    if (p.has_usb_ids) with_port.insert({p.vid, p.pid});
  }
  if (args.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : *ports) {
      nlohmann::json j;
      j["port"] = p.path;
      j["transport"] = p.transport;
      j["description"] = p.description;
      j["usb_id"] = p.has_usb_ids ? nlohmann::json(ids(p)) : nlohmann::json(nullptr);
      j["serial"] = p.serial;
      j["manufacturer"] = p.manufacturer;
      j["product"] = p.product;
      j["match"] = p.match ? nlohmann::json(p.match->name) : nlohmann::json(nullptr);
      j["firmware_profile"] = p.match ? nlohmann::json(p.match->firmware) : nlohmann::json(nullptr);
      out.push_back(j);
    }
    fmt::print("{}\n", out.dump(2));
    return kExitOk;
  }
  if (ports->empty()) {
    fmt::print("no serial ports found\n");
  } else {
    fmt::print("{:<22} {:<10} {:<18} {:<40} {}\n", "PORT", "VID:PID", "SERIAL",
               "MANUFACTURER / PRODUCT", "MATCH");
    for (const auto& p : *ports) {
      std::string who = p.manufacturer.empty() && p.product.empty()
                            ? p.description
                            : fmt::format("{} / {}", p.manufacturer, p.product);
      std::string match = p.match
                              ? fmt::format("{} (profile {}{})", p.match->name, p.match->firmware,
                                            p.match->resets_on_open ? ", resets on open" : "")
                              : "-";
      fmt::print("{:<22} {:<10} {:<18} {:<40} {}\n", p.path, ids(p),
                 p.serial.empty() ? "-" : p.serial, who, match);
    }
  }
  if (usb.ok()) {
    for (const auto& u : *usb) {
      if (with_port.count({u.vid, u.pid})) continue;
      fmt::print(
          "USB {:04x}:{:04x} (bus {} device {}): {}, with no serial port: check the cable "
          "mode, the driver (cdc_acm) and ModemManager\n",
          u.vid, u.pid, u.bus, u.address, u.match->name);
    }
  }
  term.info(
      "pseudo-terminals (printer emulators, Klipper's /tmp/printer) are not listed: pass them with "
      "--port");
  return kExitOk;
}

}  // namespace

void add_printers_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<PrintersArgs>();
  auto* cmd = app.add_subcommand("printers", "List serial ports and the printers they match");
  cmd->add_flag("--wait", args->wait, "Wait until a known printer is plugged in (USB hotplug)");
  cmd->add_option("--timeout", args->timeout_s, "Seconds to wait with --wait")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "Print JSON on stdout");
  cmd->add_option("--profiles", args->profiles, "Profiles folder (default: the installed one)");
  cmd->callback([args, &context] { context.exit_code = run_printers(*args); });
}

}  // namespace rolypoly::cli
