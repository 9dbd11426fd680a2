#pragma once
// One print, from a loaded job to its end, in the shape of Klipper's virtual_sdcard: the
// session owns the job and its journal, the resume arithmetic (from the journal's first
// unacknowledged line, or from a layer), the connection (opening the port, the handshake,
// finding the printer again when it re-enumerates), progress to the printer's display (M73)
// and the live figures. The caller wires it to a terminal and signals: it calls pause(),
// resume(), cancel(), emergency_stop() and answer_prompt() from the poll hook, and reads
// progress().

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "printer/job.h"
#include "printer/journal.h"
#include "printer/ports.h"
#include "printer/protocol.h"
#include "printer/serial_port.h"
#include "printer/streamer.h"
#include "printer/throughput.h"

namespace rolypoly::printer {

enum class ResumeFrom {
  kStart,    // the whole file
  kJournal,  // the first line the journal says the printer had not acknowledged
  kLayer,    // the first line of a layer
};

struct PrintOptions {
  PortChoice port;
  PortOptions port_options;
  PortBackend backend = PortBackend::kAuto;
  ProtocolConfig protocol;
  std::string job_path;      // the file, as the user named it (journal, resume hint)
  std::string journal_path;  // empty: no journal
  std::string log_path;      // the conversation, in the test scripts' format; empty: none
  ResumeFrom resume = ResumeFrom::kStart;
  int resume_layer = 0;
  bool display_progress = true;  // M73 P<percent> R<minutes>, unless the file sends its own
  int reconnect_s = 0;  // > 0: after a disconnect, wait this long for the printer and resume
  TimeMs handshake_timeout_ms = 30000;
};

// A question for the user: the printer's own prompt (answered with M876), or the host's when
// the printer paused the job without one (answered by resuming or cancelling).
struct SessionPrompt {
  std::string text;
  std::vector<std::string> choices;
  std::string note;  // what the pause is for, from the file's comment ("insert the weight")
  bool from_printer = true;
};

struct SessionHooks {
  std::function<void(const std::string&)> info;      // a line of progress news
  std::function<void(const std::string&)> warning;   // something the user should know
  std::function<void(const SessionPrompt&)> prompt;  // answer with answer_prompt()
  std::function<void()> prompt_closed;
  std::function<void()> poll;  // between steps: keys, signals, the progress line
};

struct SessionProgress {
  std::int64_t done = 0, total = 0;  // file lines acknowledged, in the file's numbering
  bool bytes = false;                // from the SD card: done and total are bytes
  double fraction = 0;
  double elapsed_s = 0;
  std::optional<double> remaining_s;
  int layer = 0;
  double z_mm = 0;
  Temperatures temperatures;
  double wire_pct = 0;         // of the baud rate, last seconds
  double resends_per_min = 0;  // last minute
  bool paused = false;
  bool waiting_for_user = false;
};

class PrintSession {
 public:
  // Prepares `job` read from options.job_path: with ResumeFrom::kJournal or kLayer, reads the
  // journal and builds the resumed job. Refuses a job without commands. `notes` receives
  // what the user should hear about the resume (warnings start with "warning: ").
  static Result<PrintSession> prepare(Job job, PrintOptions options,
                                      std::vector<std::string>* notes = nullptr);

  // A session for a file already on the printer's SD card (print_from_sd).
  static PrintSession for_sd_card(PrintOptions options);

  // Opens the port, greets the printer and prints; on a disconnect with reconnect_s > 0,
  // waits for the same printer and goes on from the first unacknowledged line. Returns when
  // the job is done (ok), cancelled, or failed.
  Status run(const SessionHooks& hooks);

  // Uploads the job to the printer's SD card as `name` (8.3, see sd_file_name): M28, every
  // command numbered and checksummed (resends work as in a print), M29; then M20 must list the
  // file at the size the firmware writes. Opens the port when not connected.
  Status upload_to_sd(const std::string& name, const SessionHooks& hooks);
  // Prints a file of the printer's SD card: M23, M24, progress from M27 every 2 s, until the
  // firmware reports it done. pause() sends M25, resume() M24, cancel() M524 and the
  // safe-state commands.
  Status print_from_sd(const std::string& name, const SessionHooks& hooks);

  void pause();
  void resume();
  void cancel();
  void emergency_stop();
  // Answers the open prompt with choice `index`.
  void answer_prompt(int index);
  const std::optional<SessionPrompt>& open_prompt() const { return prompt_; }

  SessionProgress progress() const;
  // After run(): what to run to finish the job, and what the resumed layer may show.
  std::string resume_hint() const;
  // After run(): lines, resends, probes, the wire's use and the resend rate over the job.
  std::string summary() const;
  // The firmware's name and the flow, once connected.
  std::string connection() const;
  bool connected() const { return protocol_ != nullptr; }

  PrintSession(PrintSession&&) noexcept;
  PrintSession& operator=(PrintSession&&) noexcept;
  ~PrintSession();

 private:
  PrintSession(Job original, PrintOptions options);
  Status connect(const SessionHooks& hooks);
  Status stream(const SessionHooks& hooks);
  Status reconnect(const SessionHooks& hooks, const Error& why);
  void restart_from(std::int64_t original_index);
  void on_event(const Event& e, const SessionHooks& hooks);
  void after_step(const SessionHooks& hooks);
  void write_journal(bool force);
  std::int64_t original_acked() const;  // the first file line not acknowledged
  // Sends a query and runs until its answer: the lines the printer printed.
  Result<std::vector<std::string>> ask(const std::string& command, const SessionHooks& hooks);
  // Steps until `done` says so for an event, `tick` (after each step) says so, or a failure.
  Status run_until(const SessionHooks& hooks, const std::function<bool(const Event&)>& done,
                   const std::function<bool()>& tick = {});
  std::optional<std::string> pause_note() const;

  Job original_;
  Job job_;                    // what is streamed: original_, or a resumed part of it
  std::int64_t offset_ = 0;    // file lines before job_'s (not streamed)
  std::int64_t preamble_ = 0;  // restore commands at the start of job_
  PrintOptions options_;
  std::unique_ptr<SerialPort> port_;
  std::unique_ptr<Protocol> protocol_;
  std::unique_ptr<ConversationLog> log_;
  std::unique_ptr<Streamer> streamer_;
  std::unique_ptr<JournalWriter> journal_;
  std::unique_ptr<ThroughputMeter> meter_;
  std::optional<SessionPrompt> prompt_;
  bool held_by_printer_ = false;  // the job is held because the printer asked
  int last_display_percent_ = -1;
  TimeMs started_ = 0, last_journal_ = 0;
  bool finished_ = false;
  Status outcome_ = ok_status();
  Protocol::Counters totals_;  // over all connections of this session
  int reconnects_ = 0;
  bool cancel_requested_ = false;
  bool sd_mode_ = false;  // printing from the card: progress in bytes, M25/M24/M524
  std::int64_t sd_done_ = 0, sd_total_ = 0;
  JobState tracked_state_;  // the machine state before file line tracked_index_, for the journal
  std::int64_t tracked_index_ = 0;
};

}  // namespace rolypoly::printer
