// rolypoly console --port /dev/ttyACM0: a plain command console. Each typed line goes to the
// printer numbered and checksummed (resends work as in a print) and what the printer answers
// is printed on stdout; M105 and M114 are also shown parsed (temperatures in °C, the position
// in mm). On a terminal, up and down walk the history, which is kept between sessions; piped
// input is read line by line, for scripts. Ctrl-D or "exit" ends it.

#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/printer_support.h"
#include "cli/terminal.h"
#include "printer/gcode_line.h"
#include "printer/reply.h"
#include "printer/serial_port.h"
#include "printer/streamer.h"

namespace rolypoly::cli {
namespace {

namespace pr = rolypoly::printer;

struct ConsoleArgs {
  PrinterFlags printer;
  std::string history;
  std::string log;
};

std::filesystem::path default_history() {
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state) {
    return std::filesystem::path(state) / "rolypoly" / "console_history";
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".local" / "state" / "rolypoly" / "console_history";
  }
  return {};
}

// A line editor on a raw terminal: printable keys, backspace, up and down through the history,
// Enter; Ctrl-D on an empty line ends. Only used when stdin is a terminal.
class LineEditor {
 public:
  explicit LineEditor(std::vector<std::string> history) : history_(std::move(history)) {
    if (::tcgetattr(STDIN_FILENO, &saved_) == 0) {
      termios raw = saved_;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      raw_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    }
    at_ = history_.size();
    redraw();
  }
  ~LineEditor() {
    if (raw_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  LineEditor(const LineEditor&) = delete;
  LineEditor& operator=(const LineEditor&) = delete;

  // Reads what was typed; a finished line, or nothing yet. `ended` on Ctrl-D.
  std::optional<std::string> poll(bool& ended) {
    char buf[64];
    const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buf[i];
      if (escape_ > 0) {
        // ESC [ A (up), ESC [ B (down)
        if (escape_ == 1) {
          escape_ = c == '[' ? 2 : 0;
        } else {
          escape_ = 0;
          if (c == 'A' && at_ > 0) line_ = history_[--at_];
          if (c == 'B' && at_ < history_.size()) {
            ++at_;
            line_ = at_ < history_.size() ? history_[at_] : std::string();
          }
          redraw();
        }
        continue;
      }
      if (c == 27) {
        escape_ = 1;
      } else if (c == 4 && line_.empty()) {
        ended = true;
        fmt::print(stderr, "\n");
        return std::nullopt;
      } else if (c == '\r' || c == '\n') {
        std::string done = line_;
        line_.clear();
        fmt::print(stderr, "\n");
        if (!done.empty() && (history_.empty() || history_.back() != done)) {
          history_.push_back(done);
        }
        at_ = history_.size();
        return done;
      } else if (c == 127 || c == 8) {
        if (!line_.empty()) line_.pop_back();
        redraw();
      } else if (c >= 32 && c < 127) {
        line_.push_back(c);
        redraw();
      }
    }
    return std::nullopt;
  }
  void redraw() {
    fmt::print(stderr, "\r\033[K> {}", line_);
    std::fflush(stderr);
  }
  const std::vector<std::string>& history() const { return history_; }

 private:
  termios saved_{};
  bool raw_ = false;
  std::vector<std::string> history_;
  std::size_t at_ = 0;
  std::string line_;
  int escape_ = 0;
};

std::vector<std::string> load_history(const std::filesystem::path& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  std::string l;
  while (std::getline(in, l)) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

void save_history(const std::filesystem::path& path, const std::vector<std::string>& lines) {
  if (path.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  std::ofstream out(path);
  const std::size_t from = lines.size() > 500 ? lines.size() - 500 : 0;
  for (std::size_t i = from; i < lines.size(); ++i) out << lines[i] << '\n';
}

// What M105 and M114 say, in words and units.
void print_parsed(const std::string& command, const std::vector<std::string>& lines) {
  const std::string word = pr::command_word(command);
  for (const std::string& l : lines) {
    if (word == "M105") {
      const pr::Temperatures t = pr::parse_temperatures(l);
      if (!t.any()) continue;
      std::string s = "temperatures:";
      if (t.hotend_c) {
        s += fmt::format(" hotend {:.1f} °C (target {:.1f} °C)", *t.hotend_c,
                         t.hotend_target_c.value_or(0));
      }
      if (t.bed_c) {
        s +=
            fmt::format(", bed {:.1f} °C (target {:.1f} °C)", *t.bed_c, t.bed_target_c.value_or(0));
      }
      fmt::print("{}\n", s);
      return;
    }
    if (word == "M114") {
      const pr::Position p = pr::parse_position(l);
      if (!p.any()) continue;
      fmt::print("position: X {:.2f} mm, Y {:.2f} mm, Z {:.2f} mm, E {:.2f} mm\n",
                 p.x_mm.value_or(0), p.y_mm.value_or(0), p.z_mm.value_or(0), p.e_mm.value_or(0));
      return;
    }
  }
}

int run_console(const ConsoleArgs& args) {
  Terminal term(detect_terminal(false));
  auto setup = printer_setup(args.printer);
  if (!setup.ok()) {
    term.error(setup.error(), "plug the printer in or pass --port");
    return exit_code_for(setup.error().code);
  }
  auto port = pr::open_serial_port(setup->port.path, setup->port_options);
  if (!port.ok()) {
    term.error(placed(port.error(), setup->port.path),
               "check the path and that no other program holds the port");
    return kExitDevice;
  }
  pr::ConversationLog log;
  if (!args.log.empty()) {
    if (Status s = log.open(args.log); !s.ok()) {
      term.error(s.error());
      return kExitOutput;
    }
  }
  pr::ProtocolConfig config = setup->protocol;
  config.temperature_interval_s = 0;  // the console shows what the user asks for
  pr::Protocol protocol(config);
  pr::Streamer streamer(**port, protocol, args.log.empty() ? nullptr : &log);
  // Lines the printer prints on its own (auto-reports, busy, messages) go to stderr.
  auto unsolicited = [](const pr::Event& e) {
    if (e.kind == pr::EventKind::kMessage || e.kind == pr::EventKind::kWarning ||
        e.kind == pr::EventKind::kHostAction) {
      fmt::print(stderr, "< {}\n", e.text);
    }
  };
  if (Status s = streamer.handshake(30000, unsolicited); !s.ok()) {
    term.error(placed(s.error(), setup->port.path), "check the baud rate and the cable");
    return exit_code_for(s.error().code);
  }
  term.info(fmt::format(
      "connected to {}: {}; type G-code, Ctrl-D or exit to end", setup->port.path,
      protocol.firmware().name.empty() ? "unknown firmware" : protocol.firmware().name));

  const std::filesystem::path history_path =
      args.history.empty() ? default_history() : std::filesystem::path(args.history);
  const bool tty = ::isatty(STDIN_FILENO) == 1;
  std::optional<LineEditor> editor;
  Keyboard piped(true);
  if (tty) editor.emplace(load_history(history_path));

  std::optional<std::string> pending;  // the query in flight
  bool ended = false;
  int code = kExitOk;
  while (true) {
    if (!pending && !ended) {
      std::optional<std::string> typed = editor ? editor->poll(ended) : piped.line();
      if (!editor && piped.at_end() && !typed) ended = true;
      if (typed) {
        const std::string cmd = pr::strip_comment(*typed);
        if (cmd == "exit" || cmd == "quit") {
          ended = true;
        } else if (!cmd.empty()) {
          if (!pr::check_sendable(cmd).ok()) {
            fmt::print(stderr, "not sent: {}\n", pr::check_sendable(cmd).error().message);
          } else {
            protocol.query(cmd, pr::monotonic_ms());
            pending = cmd;
          }
        }
      }
    }
    if (ended && !pending) break;
    Status s = streamer.step(20, [&](const pr::Event& e) {
      if (e.kind == pr::EventKind::kQueryDone && pending && e.text == *pending) {
        if (editor) fmt::print(stderr, "\r\033[K");
        for (const std::string& l : e.lines) fmt::print("{}\n", l);
        print_parsed(*pending, e.lines);
        std::fflush(stdout);
        pending.reset();
        if (editor) editor->redraw();
        return;
      }
      if (!pending || e.kind != pr::EventKind::kMessage) unsolicited(e);
    });
    if (!s.ok() || protocol.state() == pr::ProtocolState::kFailed ||
        protocol.state() == pr::ProtocolState::kHalted) {
      const Error e = protocol.failure().ok() ? s.error() : protocol.failure().error();
      term.error(placed(e, setup->port.path));
      code = exit_code_for(e.code);
      break;
    }
  }
  if (editor) save_history(history_path, editor->history());
  return code;
}

}  // namespace

void add_console_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<ConsoleArgs>();
  auto* cmd = app.add_subcommand("console",
                                 "A command console to the printer (history; M105 "
                                 "and M114 shown parsed)");
  add_printer_flags(*cmd, args->printer);
  cmd->add_option("--history", args->history,
                  "History file (default: $XDG_STATE_HOME/rolypoly/console_history)");
  cmd->add_option("--log", args->log, "Write the whole conversation to this file");
  cmd->callback([args, &context] { context.exit_code = run_console(*args); });
}

}  // namespace rolypoly::cli
