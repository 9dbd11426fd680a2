// rolypoly print FILE.gcode --port /dev/ttyACM0: prints a job over USB serial, or to and from
// the printer's SD card. The printer library's PrintSession does the printing; this file wires
// it to the terminal and signals: the progress line on stderr, Ctrl-C (asks, then cancels
// safely; a second one is an emergency stop), typed p/r/c/! (pause, resume, cancel, stop),
// the printer's prompts (typed answers or --answer) and the exit code.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/printer_support.h"
#include "cli/terminal.h"
#include "printer/host_prompt.h"
#include "printer/job.h"
#include "printer/print_session.h"
#include "printer/sd_card.h"

namespace rolypoly::cli {
namespace {

namespace pr = rolypoly::printer;

std::atomic<int> g_interrupts{0};
extern "C" void on_sigint(int) { g_interrupts.fetch_add(1); }

struct PrintArgs {
  std::string file;
  PrinterFlags printer;
  std::string log;
  std::string journal;
  bool resume = false;
  std::optional<int> resume_layer;
  bool reconnect = false;
  int reconnect_wait_s = 120;
  std::vector<std::string> answers;
  bool no_display_progress = false;
  std::string to_sd;
  bool upload_only = false;
  std::string from_sd;
  bool quiet = false;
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

// The progress line: a bar on a terminal, a line every tenth otherwise.
class ProgressLine {
 public:
  explicit ProgressLine(const TerminalOptions& options) : options_(options) {}

  void draw(const pr::SessionProgress& p, bool force = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const std::string state = p.waiting_for_user ? "  waiting for you" : p.paused ? "  paused" : "";
    const std::string text = fmt::format(
        "{:5.1f} %  {}/{} {}  elapsed {}  remaining {}{}  wire {:.0f} %  {:.0f} resends/min{}",
        p.fraction * 100.0, p.done, p.total, p.bytes ? "bytes" : "lines", clock_text(p.elapsed_s),
        p.remaining_s ? clock_text(*p.remaining_s) : std::string("?"), temps_text(p.temperatures),
        p.wire_pct, p.resends_per_min, state);
    if (options_.progress_bar) {
      constexpr int kWidth = 20;
      const int filled = static_cast<int>(p.fraction * kWidth);
      fmt::print(stderr, "\r[{}{}] {}\033[K", std::string(filled, '#'),
                 std::string(kWidth - filled, '.'), text);
      std::fflush(stderr);
      drawn_ = true;
    } else if (!options_.quiet && (force || static_cast<int>(p.fraction * 10) > last_decile_)) {
      last_decile_ = static_cast<int>(p.fraction * 10);
      fmt::print(stderr, "progress: {}\n", text);
    }
  }
  // A line above the bar.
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
  std::chrono::steady_clock::time_point last_{};
  bool drawn_ = false;
  int last_decile_ = -1;
};

// Ctrl-C, typed commands and prompt answers, between the session's steps.
class Controls {
 public:
  Controls(pr::PrintSession& session, ProgressLine& line, std::vector<std::string> answers)
      : session_(session), line_(line), answers_(answers.begin(), answers.end()) {}

  void prompt(const pr::SessionPrompt& p) {
    line_.say(fmt::format("printer asks: {}", p.text));
    if (!p.note.empty()) line_.say(fmt::format("  (the file says: {})", p.note));
    for (std::size_t i = 0; i < p.choices.size(); ++i) {
      line_.say(fmt::format("  [{}] {}", i, p.choices[i]));
    }
    while (!answers_.empty()) {
      const std::string a = answers_.front();
      answers_.pop_front();
      const pr::HostPrompt hp{p.text, p.choices};
      if (auto i = pr::choice_index(hp, a)) {
        line_.say(fmt::format("answering {} ({}): --answer {}", *i, p.choices[*i], a));
        session_.answer_prompt(*i);
        return;
      }
      line_.say(fmt::format("warning: --answer '{}' names none of the buttons", a));
    }
    if (keys_.enabled()) {
      line_.say("type the number or the name of a button, then Enter");
    } else {
      line_.say("no --answer left and no terminal: answer on the printer's display");
    }
  }

  void poll() {
    const int n = g_interrupts.load();
    if (n >= 2 && !stopped_) {
      stopped_ = true;
      line_.say("emergency stop: M112");
      session_.emergency_stop();
      return;
    }
    if (n == 1 && !asking_) {
      asking_ = true;
      if (keys_.enabled()) {
        line_.say(
            "cancel the print? heaters and motors go off [y/N] (Ctrl-C again: emergency stop)");
      } else {
        line_.say("cancelling: heaters and motors off");
        session_.cancel();
      }
    }
    if (auto typed = keys_.line()) handle(*typed);
    line_.draw(session_.progress());
  }

 private:
  void handle(const std::string& typed) {
    if (asking_ && g_interrupts.load() == 1 && keys_.enabled()) {
      asking_ = false;
      if (!typed.empty() && (typed.front() == 'y' || typed.front() == 'Y')) {
        line_.say("cancelling: heaters and motors off");
        session_.cancel();
      } else {
        g_interrupts = 0;
        line_.say("continuing");
      }
      return;
    }
    if (const auto& open = session_.open_prompt()) {
      const pr::HostPrompt hp{open->text, open->choices};
      if (auto i = pr::choice_index(hp, typed)) {
        session_.answer_prompt(*i);
        line_.say(fmt::format("answered: {}", open->choices[*i]));
        return;
      }
    }
    if (typed == "p") {
      session_.pause();
      line_.say("paused (r to resume)");
    } else if (typed == "r") {
      session_.resume();
      line_.say("resumed");
    } else if (typed == "c") {
      session_.cancel();
      line_.say("cancelling: heaters and motors off");
    } else if (typed == "!") {
      session_.emergency_stop();
      line_.say("emergency stop: M112");
    } else if (!typed.empty()) {
      line_.say("commands: p pause, r resume, c cancel, ! emergency stop");
    }
  }

  pr::PrintSession& session_;
  ProgressLine& line_;
  std::deque<std::string> answers_;
  Keyboard keys_;
  bool asking_ = false, stopped_ = false;
};

int finish(Terminal& term, ProgressLine& line, pr::PrintSession& session, const Status& result,
           const std::string& hint_when_failed) {
  line.draw(session.progress(), true);
  line.finish();
  term.info(session.summary());
  if (result.ok()) {
    term.info("done");
    return kExitOk;
  }
  if (result.error().code == ErrorCode::kCancelled) {
    term.error(result.error());
    return kExitCancelled;
  }
  term.error(result.error(), hint_when_failed);
  return exit_code_for(result.error().code);
}

int run_print(const PrintArgs& args) {
  TerminalOptions options = detect_terminal(args.quiet);
  Terminal term(options);
  if (args.file.empty() && args.from_sd.empty()) {
    term.error(make_error(ErrorCode::kInvalidArgument, "give a G-code file, or --from-sd NAME"));
    return kExitUsage;
  }
  if (!args.file.empty() && !args.from_sd.empty()) {
    term.error(make_error(ErrorCode::kInvalidArgument,
                          "--from-sd prints a file already on the card: give no FILE with it"));
    return kExitUsage;
  }
  if ((args.resume || args.resume_layer) && (!args.to_sd.empty() || !args.from_sd.empty())) {
    term.error(make_error(ErrorCode::kInvalidArgument,
                          "--resume and --resume-from-layer stream the file; they do not go "
                          "with --to-sd or --from-sd"));
    return kExitUsage;
  }

  auto setup = printer_setup(args.printer);
  if (!setup.ok()) {
    term.error(setup.error(), "plug the printer in, pass --port, or check --profile");
    return exit_code_for(setup.error().code);
  }
  if (!setup->port.board.empty())
    term.info(fmt::format("{}: {}", setup->port.path, setup->port.board));

  pr::PrintOptions po;
  po.port = setup->port;
  po.port_options = setup->port_options;
  po.protocol = setup->protocol;
  po.job_path = args.file;
  po.log_path = args.log;
  po.display_progress = !args.no_display_progress;
  po.reconnect_s = args.reconnect ? args.reconnect_wait_s : 0;
  if (!args.file.empty() && args.to_sd.empty()) {
    po.journal_path = args.journal.empty() ? args.file + ".journal" : args.journal;
  }
  if (args.resume) po.resume = pr::ResumeFrom::kJournal;
  if (args.resume_layer) {
    po.resume = pr::ResumeFrom::kLayer;
    po.resume_layer = *args.resume_layer;
  }

  std::optional<pr::PrintSession> session;
  std::string sd_name;
  if (!args.from_sd.empty()) {
    auto name = pr::sd_file_name(args.from_sd, "");
    if (!name.ok()) {
      term.error(name.error());
      return kExitUsage;
    }
    sd_name = *name;
    session.emplace(pr::PrintSession::for_sd_card(po));
  } else {
    auto job = pr::load_job(args.file);
    if (!job.ok()) {
      term.error(job.error(), "fix or re-slice the file");
      return exit_code_for(job.error().code);
    }
    std::vector<std::string> notes;
    auto prepared = pr::PrintSession::prepare(std::move(job).value(), po, &notes);
    for (const std::string& n : notes) {
      if (n.rfind("warning: ", 0) == 0) {
        term.warning(n.substr(9));
      } else {
        term.info(n);
      }
    }
    if (!prepared.ok()) {
      term.error(prepared.error());
      return exit_code_for(prepared.error().code);
    }
    session.emplace(std::move(prepared).value());
    if (!args.to_sd.empty()) {
      auto name = pr::sd_file_name(args.to_sd == "-" ? "" : args.to_sd, args.file);
      if (!name.ok()) {
        term.error(name.error());
        return kExitUsage;
      }
      sd_name = *name;
    }
  }

  ProgressLine line(options);
  Controls controls(*session, line, args.answers);
  pr::SessionHooks hooks;
  hooks.info = [&](const std::string& s) {
    if (!options.quiet) line.say(s);
  };
  hooks.warning = [&](const std::string& s) { line.say("warning: " + s); };
  hooks.prompt = [&](const pr::SessionPrompt& p) { controls.prompt(p); };
  hooks.prompt_closed = [&] { line.say("the prompt closed"); };
  hooks.poll = [&] { controls.poll(); };

  std::signal(SIGINT, on_sigint);
  Status result = ok_status();
  std::string hint;
  if (!args.from_sd.empty()) {
    result = session->print_from_sd(sd_name, hooks);
  } else if (!args.to_sd.empty()) {
    result = session->upload_to_sd(sd_name, hooks);
    if (result.ok() && !args.upload_only) result = session->print_from_sd(sd_name, hooks);
    hint = "the file is unchanged; run the same command again";
  } else {
    result = session->run(hooks);
    hint = session->resume_hint();
  }
  std::signal(SIGINT, SIG_DFL);
  if (!result.ok() && result.error().code == ErrorCode::kDevice && !session->connected()) {
    hint =
        "check the path, that no other program (OctoPrint, a slicer) holds the port, that you "
        "are in the dialout group, and the baud rate (115200 or 250000)";
  }
  return finish(term, line, *session, result, hint);
}

}  // namespace

void add_print_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<PrintArgs>();
  auto* cmd = app.add_subcommand(
      "print", "Print a G-code file on a printer over USB serial, or to and from its SD card");
  cmd->add_option("file", args->file, "G-code file")->check(CLI::ExistingFile);
  add_printer_flags(*cmd, args->printer);
  cmd->add_option("--log", args->log, "Write the whole conversation to this file");
  cmd->add_option("--journal", args->journal,
                  "Journal of acknowledged lines (default: FILE.journal)");
  cmd->add_flag("--resume", args->resume,
                "Resume an interrupted job from the first line the printer had not acknowledged "
                "(from the journal), restoring temperatures, position and extrusion");
  cmd->add_option("--resume-from-layer", args->resume_layer,
                  "Resume an interrupted job from the start of this layer (0-based) instead")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--reconnect", args->reconnect,
                "When the printer disconnects (a USB re-enumeration), wait for the same printer "
                "(VID:PID and serial) and resume from the first unacknowledged line");
  cmd->add_option("--reconnect-wait", args->reconnect_wait_s,
                  "Seconds --reconnect waits for the printer (default 120)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--answer", args->answers,
                  "Answer the printer's prompts, in order: a button's number or name "
                  "(repeatable; for scripts)");
  cmd->add_flag("--no-display-progress", args->no_display_progress,
                "Do not send M73 progress to the printer's display");
  cmd->add_option("--to-sd", args->to_sd,
                  "Upload FILE to the printer's SD card as this 8.3 name ('-': from FILE's name), "
                  "verify it (M20 size), then print it from the card");
  cmd->add_flag("--upload-only", args->upload_only, "With --to-sd: upload and verify only");
  cmd->add_option("--from-sd", args->from_sd,
                  "Print this file of the printer's SD card (M23, M24; progress by M27)");
  cmd->add_flag("-q,--quiet", args->quiet, "No progress");
  cmd->callback([args, &context] { context.exit_code = run_print(*args); });
}

}  // namespace rolypoly::cli
