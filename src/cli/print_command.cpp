// rolypoly print FILE.gcode --port /dev/ttyACM0: streams a job to a printer over USB serial.
// Progress on stderr; Ctrl-C asks, then cancels safely (heaters and motors off), a second
// Ctrl-C is an emergency stop; typed commands p/r/c/! pause, resume, cancel, stop. Every
// acknowledged line goes to a journal so that --resume-from-layer can finish the job.

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/printer_support.h"
#include "cli/terminal.h"
#include "printer/job.h"
#include "printer/journal.h"
#include "printer/ports.h"
#include "printer/profiles.h"
#include "printer/serial_port.h"
#include "printer/streamer.h"

namespace rolypoly::cli {
namespace {

namespace pr = rolypoly::printer;

std::atomic<int> g_interrupts{0};
extern "C" void on_sigint(int) { g_interrupts.fetch_add(1); }

struct PrintArgs {
  std::string file;
  std::string port;
  std::optional<int> baud;
  std::string profile;
  std::string flow = "auto";
  std::string log;
  std::string journal;
  std::optional<int> resume_layer;
  int timeout_s = 30;
  bool wait = false;
  bool reset_on_close = false;
  bool quiet = false;
  std::string profiles;
};

std::string clock_text(double s) {
  if (s < 0) s = 0;
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

std::string temps_text(const pr::Temperatures& t) {
  std::string s;
  if (t.hotend_c) s += fmt::format(" T {:.0f}/{:.0f}", *t.hotend_c, t.hotend_target_c.value_or(0));
  if (t.bed_c) s += fmt::format(" B {:.0f}/{:.0f}", *t.bed_c, t.bed_target_c.value_or(0));
  return s;
}

class Progress {
 public:
  Progress(const TerminalOptions& options, const pr::Job& job, std::int64_t offset,
           std::int64_t total)
      : options_(options),
        job_(job),
        offset_(offset),
        total_(total),
        start_(std::chrono::steady_clock::now()) {}

  void draw(std::int64_t acked, const pr::Temperatures& temps, bool force = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const std::int64_t done = offset_ + acked;
    const double f = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    // The slicer's estimate when the file has one, else extrapolated from this run.
    double remaining = -1;
    if (job_.estimated_s) {
      remaining = *job_.estimated_s * (1.0 - f);
    } else if (acked > 50) {
      remaining = elapsed *
                  static_cast<double>(job_.commands.size() - static_cast<std::size_t>(acked)) /
                  static_cast<double>(acked);
    }
    const std::string text =
        fmt::format("{:5.1f} %  {}/{} lines  elapsed {}  remaining {}{}", f * 100.0, done, total_,
                    clock_text(elapsed), remaining < 0 ? std::string("?") : clock_text(remaining),
                    temps_text(temps));
    if (options_.progress_bar) {
      constexpr int kWidth = 24;
      const int filled = static_cast<int>(f * kWidth);
      fmt::print(stderr, "\r[{}{}] {}\033[K", std::string(filled, '#'),
                 std::string(kWidth - filled, '.'), text);
      std::fflush(stderr);
      drawn_ = true;
    } else if (!options_.quiet && (force || static_cast<int>(f * 10) > last_decile_)) {
      last_decile_ = static_cast<int>(f * 10);
      fmt::print(stderr, "progress: {}\n", text);
    }
  }
  // Prints a line above the bar.
  void say(const std::string& line) {
    if (drawn_) fmt::print(stderr, "\r\033[K");
    fmt::print(stderr, "{}\n", line);
    drawn_ = false;
  }
  void finish() {
    if (drawn_) fmt::print(stderr, "\n");
    drawn_ = false;
  }

 private:
  TerminalOptions options_;
  const pr::Job& job_;
  std::int64_t offset_, total_;
  std::chrono::steady_clock::time_point start_, last_{};
  bool drawn_ = false;
  int last_decile_ = -1;
};

// Lines typed on stdin (a terminal), read without blocking.
class Keyboard {
 public:
  Keyboard() : enabled_(::isatty(STDIN_FILENO) == 1) {}
  bool enabled() const { return enabled_; }
  std::optional<std::string> line() {
    if (!enabled_) return std::nullopt;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    while (::poll(&p, 1, 0) > 0) {
      char buf[256];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        enabled_ = false;
        return std::nullopt;
      }
      partial_.append(buf, static_cast<std::size_t>(n));
    }
    const std::size_t nl = partial_.find('\n');
    if (nl == std::string::npos) return std::nullopt;
    std::string l = partial_.substr(0, nl);
    partial_.erase(0, nl + 1);
    return l;
  }

 private:
  bool enabled_;
  std::string partial_;
};

int run_print(const PrintArgs& args) {
  TerminalOptions options = detect_terminal(args.quiet);
  Terminal term(options);

  auto loaded = pr::load_job(args.file);
  if (!loaded.ok()) {
    term.error(loaded.error(), "fix or re-slice the file");
    return exit_code_for(loaded.error().code);
  }
  pr::Job job = std::move(loaded).value();
  const std::int64_t original_size = static_cast<std::int64_t>(job.commands.size());
  const std::string journal_path = args.journal.empty() ? args.file + ".journal" : args.journal;

  std::int64_t offset = 0;  // original lines not resent (resume)
  std::size_t preamble = 0;
  if (args.resume_layer) {
    std::optional<double> stopped_z;
    auto record = pr::read_journal(journal_path);
    if (record.ok()) {
      stopped_z = record->z_mm;
      term.info(fmt::format("journal {}: {} of {} lines acknowledged, layer {} at Z {:.2f} mm",
                            journal_path, record->acknowledged, record->commands, record->layer,
                            record->z_mm));
    } else {
      term.warning(fmt::format("no journal at {}: the nozzle height is assumed to be layer {}'s",
                               journal_path, *args.resume_layer));
    }
    auto resumed = pr::resume_from_layer(job, *args.resume_layer, stopped_z);
    if (!resumed.ok()) {
      term.error(placed(resumed.error(), args.file));
      return kExitUsage;
    }
    if (record.ok() && resumed->skipped > record->acknowledged) {
      term.warning(fmt::format(
          "layer {} starts after the last acknowledged line {}: lines {}-{} "
          "will not be printed",
          *args.resume_layer, record->acknowledged, record->acknowledged + 1, resumed->skipped));
    }
    if (stopped_z &&
        job.layers[static_cast<std::size_t>(*args.resume_layer)].z_mm + 1e-6 < *stopped_z) {
      term.warning(
          fmt::format("layer {} is below where the job stopped (Z {:.2f} mm): the nozzle "
                      "will move down onto printed layers",
                      *args.resume_layer, *stopped_z));
    }
    offset = resumed->skipped;
    preamble = resumed->preamble;
    job = std::move(resumed->job);
  }

  // The port: --port, else the first known printer (waiting for one with --wait).
  auto table = pr::UsbIdTable::load(usb_ids_path(args.profiles).string());
  auto profiles = pr::load_firmware_profiles(firmware_profiles_path(args.profiles).string());
  std::string port_path = args.port;
  std::string profile_name = args.profile;
  if (table.ok()) {
    if (port_path.empty()) {
      auto found = args.wait ? pr::wait_for_printer(*table, args.timeout_s * 4)
                             : pr::wait_for_printer(*table, 0);
      if (!found.ok()) {
        term.error(found.error(), "plug the printer in, or pass --port");
        return kExitDevice;
      }
      port_path = found->path;
      if (profile_name.empty() && found->match) profile_name = found->match->firmware;
      term.info(fmt::format("using {} ({})", port_path, found->match ? found->match->name : "?"));
    } else if (profile_name.empty()) {
      if (auto ports = pr::list_ports(*table); ports.ok()) {
        for (const auto& p : *ports) {
          if (p.path == port_path && p.match) profile_name = p.match->firmware;
        }
      }
    }
  } else if (port_path.empty()) {
    term.error(table.error(), "pass --port");
    return kExitUsage;
  }

  pr::ProtocolConfig config;
  int baud = 115200;
  if (!profile_name.empty()) {
    if (!profiles.ok() || !profiles->count(profile_name)) {
      term.error(make_error(ErrorCode::kInvalidArgument,
                            fmt::format("unknown printer profile '{}'", profile_name)),
                 "see profiles/printers/firmware.json");
      return kExitUsage;
    }
    const pr::FirmwareProfile& fp = profiles->at(profile_name);
    if (!fp.gcode) {
      term.error(make_error(ErrorCode::kUnsupported, fp.description));
      return kExitDevice;
    }
    fp.apply(config);
    baud = fp.baud;
  }
  if (args.baud) baud = *args.baud;
  if (args.flow == "window") config.flow = pr::FlowMode::kWindow;
  if (args.flow == "stop-and-wait") config.flow = pr::FlowMode::kStopAndWait;
  config.ok_timeout_ms = static_cast<pr::TimeMs>(args.timeout_s) * 1000;

  auto port =
      pr::open_serial_port(port_path, {.baud = baud, .hangup_on_close = args.reset_on_close});
  if (!port.ok()) {
    term.error(placed(port.error(), port_path),
               "check the path, that no other program (OctoPrint, a slicer) holds it, and that "
               "you are in the dialout group");
    return kExitDevice;
  }
  pr::ConversationLog log;
  if (!args.log.empty()) {
    if (auto s = log.open(args.log); !s.ok()) {
      term.error(s.error());
      return kExitOutput;
    }
  }
  pr::Protocol protocol(config);
  pr::Streamer streamer(**port, protocol, args.log.empty() ? nullptr : &log);
  Progress progress(options, job, offset - static_cast<std::int64_t>(preamble), original_size);

  auto on_event = [&](const pr::Event& e) {
    switch (e.kind) {
      case pr::EventKind::kWarning:
        progress.say(fmt::format("printer: {}", e.text));
        break;
      case pr::EventKind::kFlowChanged:
      case pr::EventKind::kHostAction:
      case pr::EventKind::kReset:
      case pr::EventKind::kEmergencyStop:
        progress.say(fmt::format("{}: {}", to_string(e.kind), e.text));
        break;
      default:
        break;
    }
  };

  term.info(fmt::format("connecting to {} at {} baud ({})", port_path, baud, (*port)->backend()));
  if (auto s = streamer.handshake(30000, on_event); !s.ok()) {
    term.error(placed(s.error(), port_path),
               "check the baud rate (115200 or 250000) and the cable");
    return exit_code_for(s.error().code);
  }
  term.info(fmt::format(
      "connected: {} ({})",
      protocol.firmware().name.empty() ? "unknown firmware" : protocol.firmware().name,
      protocol.flow() == pr::FlowMode::kWindow ? "send-ahead window" : "one line at a time"));

  pr::JournalWriter journal;
  if (auto s = journal.open(journal_path, args.file, original_size); !s.ok()) {
    term.warning(s.error().message + "; the job cannot be resumed after a crash");
  }
  // Journal indices are the original file's, so a resumed job's journal resumes too.
  auto original_index = [&](std::int64_t acked) {
    return std::max<std::int64_t>(0, offset + acked - static_cast<std::int64_t>(preamble));
  };
  auto last_journal = std::chrono::steady_clock::now();
  auto write_journal = [&](std::int64_t acked) {
    const std::int64_t idx = std::min(acked, static_cast<std::int64_t>(job.commands.size()));
    const int layer_new = pr::layer_of(job, idx > 0 ? idx - 1 : 0);
    const int layer = args.resume_layer ? *args.resume_layer + layer_new : layer_new;
    journal.ack(original_index(acked), layer, pr::state_before(job, idx).z);
  };

  std::signal(SIGINT, on_sigint);
  Keyboard keys;
  bool asking = false;
  auto poll = [&] {
    const int n = g_interrupts.load();
    if (n >= 2 && protocol.state() != pr::ProtocolState::kHalted) {
      progress.say("emergency stop: M112");
      protocol.emergency_stop(pr::monotonic_ms());
      return;
    }
    if (n == 1 && !asking) {
      if (keys.enabled()) {
        asking = true;
        progress.say(
            "cancel the print? heaters and motors go off [y/N] (Ctrl-C again: emergency stop)");
      } else {
        progress.say("cancelling: heaters and motors off");
        protocol.cancel(pr::monotonic_ms());
      }
    }
    if (auto line = keys.line()) {
      if (asking) {
        asking = false;
        if (!line->empty() && (line->front() == 'y' || line->front() == 'Y')) {
          progress.say("cancelling: heaters and motors off");
          protocol.cancel(pr::monotonic_ms());
        } else {
          g_interrupts = 0;
          progress.say("continuing");
        }
      } else if (*line == "p") {
        protocol.pause();
        progress.say("paused (r to resume)");
      } else if (*line == "r") {
        protocol.resume(pr::monotonic_ms());
        progress.say("resumed");
      } else if (*line == "c") {
        protocol.cancel(pr::monotonic_ms());
        progress.say("cancelling: heaters and motors off");
      } else if (*line == "!") {
        protocol.emergency_stop(pr::monotonic_ms());
        progress.say("emergency stop: M112");
      } else if (!line->empty()) {
        progress.say("commands: p pause, r resume, c cancel, ! emergency stop");
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_journal > std::chrono::milliseconds(500)) {
      last_journal = now;
      write_journal(protocol.job_acked());
    }
    progress.draw(protocol.job_acked(), protocol.temperatures());
  };

  Status result = streamer.run_job(job.commands, on_event, poll);
  std::signal(SIGINT, SIG_DFL);
  write_journal(protocol.job_acked());
  progress.draw(protocol.job_acked(), protocol.temperatures(), true);
  progress.finish();
  const auto& c = protocol.counters();
  term.info(fmt::format("{} lines sent, {} resend requests ({} stale, ignored), {} timeout probes",
                        c.lines_sent, c.resends, c.stale_resends_ignored, c.probes));
  if (result.ok()) {
    journal.end("done", "");
    term.info("done");
    return kExitOk;
  }
  journal.end(result.error().code == ErrorCode::kCancelled ? "cancelled" : "failed",
              result.error().message);
  if (result.error().code == ErrorCode::kCancelled) {
    term.error(result.error());
    return kExitCancelled;
  }
  const std::int64_t acked = original_index(protocol.job_acked());
  const int layer = (args.resume_layer ? *args.resume_layer : 0) +
                    pr::layer_of(job, std::max<std::int64_t>(0, protocol.job_acked() - 1));
  term.error(placed(result.error(), port_path),
             fmt::format("{} of {} lines were acknowledged (layer {}); after fixing the cause, "
                         "resume with: rolypoly print {} --port {} --resume-from-layer {}",
                         acked, original_size, layer, args.file, port_path, layer));
  return exit_code_for(result.error().code);
}

}  // namespace

void add_print_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<PrintArgs>();
  auto* cmd = app.add_subcommand("print", "Print a G-code file on a printer over USB serial");
  cmd->add_option("file", args->file, "G-code file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--port", args->port, "Serial port (default: the first known printer)");
  cmd->add_option("--baud", args->baud, "Baud rate (default: the printer profile's, or 115200)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--profile", args->profile,
                  "Firmware profile from profiles/printers/firmware.json (default: by USB ID)");
  cmd->add_option("--flow", args->flow, "auto, window or stop-and-wait")
      ->check(CLI::IsMember({"auto", "window", "stop-and-wait"}));
  cmd->add_option("--log", args->log, "Write the whole conversation to this file");
  cmd->add_option("--journal", args->journal,
                  "Journal of acknowledged lines (default: FILE.journal)");
  cmd->add_option("--resume-from-layer", args->resume_layer,
                  "Resume an interrupted job from this layer (0-based), restoring temperatures "
                  "and position")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--timeout", args->timeout_s, "Seconds without an ok before probing")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--wait", args->wait, "Wait for a known printer to be plugged in");
  cmd->add_flag("--reset-on-close", args->reset_on_close, "Drop DTR on close (resets most boards)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress");
  cmd->add_option("--profiles", args->profiles, "Profiles folder");
  cmd->callback([args, &context] { context.exit_code = run_print(*args); });
}

}  // namespace rolypoly::cli
