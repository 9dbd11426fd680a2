#pragma once
// The host side of the serial G-code protocol as a state machine with no I/O: bytes and time
// go in (receive, tick), bytes (take_output) and events (take_events) come out. Every rule
// of PROTOCOL.md lives here, so scripted conversations can test each one.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/result.h"
#include "printer/host_prompt.h"
#include "printer/reply.h"

namespace rolypoly::printer {

using TimeMs = std::int64_t;  // any monotonic clock, in milliseconds

enum class FlowMode {
  kAuto,         // window for Marlin, Prusa and Klipper; stop-and-wait for anything else
  kWindow,       // send ahead, bounded by command and receive buffers
  kStopAndWait,  // one line, then wait for its ok
};

struct ProtocolConfig {
  FlowMode flow = FlowMode::kAuto;
  int command_buffer = 4;        // firmware queue (Marlin BUFSIZE); ADVANCED_OK refines it
  int rx_buffer_bytes = 128;     // firmware serial receive buffer (AVR Marlin: 128)
  bool resend_sends_ok = true;   // an ok follows each Resend (Marlin since 2021; not Buddy)
  bool asks_resend = true;       // false: the firmware drops bad lines silently (RepRapFirmware)
  bool detect_firmware = true;   // adjust the three above from M115's FIRMWARE_NAME
  TimeMs ok_timeout_ms = 10000;  // silence with lines in flight: probe
  TimeMs long_ok_timeout_ms = 120000;  // the same while a blocking command runs (G28, M109…)
  int max_probes = 6;                  // probes in a row without progress before giving up
  int max_resends_per_line = 10;       // resend requests for one line before giving up
  int max_resend_episodes = 50;        // resend episodes per 1000 lines: fall back to stop-and-wait
  int max_resyncs = 3;                 // re-synchronisations without progress before giving up
  TimeMs error_grace_ms = 500;    // an Error naming its Last Line, no Resend after it: act on it
  TimeMs wait_probe_ms = 1000;    // "wait" (the firmware idles) this long after our last ok: probe
  TimeMs connect_quiet_ms = 200;  // before the first M110: read until the port is this quiet
  TimeMs connect_drain_max_ms = 2000;  // ... but no longer than this
  TimeMs handshake_retry_ms = 2000;    // resend M110 when it is not answered
  int handshake_attempts = 10;
  int temperature_interval_s = 2;  // M155 S<n> when AUTOREPORT_TEMP, else M105 polls
  std::vector<std::string> cancel_commands = {"M104 S0", "M140 S0", "M107", "M84"};
  // Commands that wait for a person (a pause, a filament change): nothing is sent behind one
  // until it is acknowledged, and no timeout runs while it is in flight.
  std::vector<std::string> pause_commands = {"M0", "M1", "M125", "M226", "M600", "M601"};
};

struct FirmwareInfo {
  std::string name;  // FIRMWARE_NAME, e.g. "Marlin 2.1.2.1 (Jan  5 2024 12:00:00)"
  std::map<std::string, bool> capabilities;
  bool advanced_ok = false;  // seen an "ok N.. P.. B.."
  bool has(const std::string& cap) const {
    auto it = capabilities.find(cap);
    return it != capabilities.end() && it->second;
  }
};

enum class ProtocolState {
  kIdle,       // not connected
  kHandshake,  // reading what the port holds, then M110, M115
  kReady,      // connected, no job
  kPrinting,
  kPaused,      // job held by the host (no new lines); in-flight lines still complete
  kCancelling,  // job lines stopped; safe-state commands are being sent
  kHalted,      // emergency stop or fatal error; close the port
  kFailed,      // unrecoverable protocol failure; see failure()
};

enum class EventKind {
  kConnected,      // handshake done; firmware() is filled
  kLineAcked,      // a job line was acknowledged (job_index)
  kTemperature,    // temperatures updated
  kResend,         // printer asked for a resend (number); text says whether it was stale
  kResync,         // the printer's numbering was ahead of the host's: M110 and resend (text)
  kProbe,          // timeout: sent a numbered M105 (or resent, for firmware without resends)
  kBusy,           // keepalive
  kHostAction,     // //action:<text> from the printer
  kPrompt,         // the printer asks the user (text, lines = choices); answer_prompt()
  kPromptClosed,   // the printer closed its prompt
  kQueryDone,      // a query() was acknowledged: text = command, lines = what it printed
  kMessage,        // echo and other informational lines (text)
  kWarning,        // something odd but recoverable (text)
  kFlowChanged,    // switched to stop-and-wait (text says why)
  kJobDone,        // every job line acknowledged
  kCancelled,      // cancel finished: heaters and motors off
  kReset,          // the printer rebooted ("start"): job aborted, handshake again
  kFailed,         // fatal error or protocol failure; failure() has the error
  kEmergencyStop,  // M112 sent
};

struct Event {
  Event(EventKind k, std::string t = {}, long n = -1, std::int64_t j = -1)
      : kind(k), text(std::move(t)), number(n), job_index(j) {}
  EventKind kind;
  std::string text;
  long number = -1;             // line number, when relevant
  std::int64_t job_index = -1;  // kLineAcked: index into the job's commands
  Temperatures temperatures;
  std::vector<std::string> lines;  // kPrompt: the choices; kQueryDone: the response
};

const char* to_string(EventKind kind);
const char* to_string(ProtocolState state);

class Protocol {
 public:
  explicit Protocol(ProtocolConfig config = {});

  // Starts (or restarts) the handshake: reads what the port already holds (a boot banner, a
  // stale ok) until it is quiet, then `N0 M110 N0*125` and `M115`.
  void connect(TimeMs now);
  // Bytes read from the port, in any chunking.
  void receive(std::string_view bytes, TimeMs now);
  // Time passes: timeouts, probes, temperature polls.
  void tick(TimeMs now);
  // The port failed or closed under us.
  void disconnected(std::string_view why);

  // Starts a job of stripped, sendable commands (see check_sendable). Requires kReady and at
  // least one command. The job is framed from line 1 after a fresh `N0 M110 N0*125`, unless
  // fresh_numbering is false (an SD upload, where the firmware would write the M110 into
  // the file): then it goes on from the numbering the session already has.
  Status start_job(std::vector<std::string> commands, TimeMs now, bool fresh_numbering = true);
  // A numbered command from the user, sent before further job lines.
  void send_command(std::string_view command, TimeMs now);
  // A numbered command sent alone (nothing else in flight); every line the printer prints
  // until its ok comes back in the kQueryDone event (M20's listing, M114's position).
  void query(std::string_view command, TimeMs now);
  // Answers the printer's open prompt: `M876 S<choice>`, sent at once.
  void answer_prompt(int choice, TimeMs now);
  void pause();
  void resume(TimeMs now);
  // Stops sending the job and sends cancel_commands (heaters off, fan off, motors off).
  void cancel(TimeMs now);
  // M112 at once, unnumbered and numbered, then heaters off. The state becomes kHalted.
  void emergency_stop(TimeMs now);

  std::string take_output();
  std::vector<Event> take_events();

  ProtocolState state() const { return state_; }
  const FirmwareInfo& firmware() const { return firmware_; }
  // ok_status() unless the engine failed, was cancelled or halted.
  const Status& failure() const { return failure_; }
  const Temperatures& temperatures() const { return temperatures_; }
  FlowMode flow() const { return effective_flow_; }
  // The prompt the printer shows, while it is open.
  const std::optional<HostPrompt>& prompt() const { return prompt_.shown(); }
  // A command that waits for a person (pause_commands) is in flight.
  bool waiting_for_user() const;
  // Job lines acknowledged so far (the next index to acknowledge), and the job's size.
  std::int64_t job_acked() const { return job_acked_; }
  std::int64_t job_size() const { return static_cast<std::int64_t>(job_.size()); }
  bool job_active() const {
    return state_ == ProtocolState::kPrinting || state_ == ProtocolState::kPaused ||
           state_ == ProtocolState::kCancelling;
  }
  // When tick() next has something to do; for poll timeouts.
  TimeMs next_deadline() const;

  struct Counters {
    std::int64_t lines_sent = 0, bytes_sent = 0, bytes_received = 0;
    std::int64_t resends = 0, stale_resends_ignored = 0, resyncs = 0;
    std::int64_t probes = 0, oks = 0, unknown_lines = 0;
  };
  const Counters& counters() const { return counters_; }

 private:
  struct Sent {
    long number;
    std::string framed;
    std::string command;
    std::int64_t job_index;  // -1 for host lines
    bool probe;              // M105: its "ok T:" acknowledges everything before it
    bool long_running;       // G28, M109, ...: longer timeout
    bool heating;            // M109, M190, M191: temperature reports are keepalives
    bool waits_for_user;     // a pause command: nothing behind it, no timeout
    bool capture;            // a query: sent alone, its output is collected
    bool renumbers;          // M110: nothing behind it until its ok
  };

  // protocol.cpp: lifecycle, the receive path, sending.
  void handle_line(std::string_view line, TimeMs now);
  void handle_draining_line(const Reply& reply, TimeMs now);
  void handle_start(TimeMs now);
  void handle_action(const Reply& reply, TimeMs now);
  void handle_capability(const Reply& reply);
  void pump(TimeMs now);
  bool window_allows(const Sent& next) const;
  void send_entry(std::size_t index, TimeMs now);
  void append_numbered(std::string command, std::int64_t job_index, bool capture = false);
  void restart_numbering(TimeMs now);
  void clear_numbering();
  void fail(ErrorCode code, std::string message);
  void emit(Event event) { events_.push_back(std::move(event)); }
  void apply_firmware_defaults();
  void check_job_finished(TimeMs now);
  bool is_pause_command(const std::string& word) const;
  std::size_t in_flight() const { return cursor_ - acked_; }
  void prune_history();

  // protocol_acks.cpp: oks and what they acknowledge.
  void handle_ok(const Reply& reply, TimeMs now);
  void ack_through(std::size_t end, TimeMs now);  // acknowledge history_[acked_, end)
  void finish_handshake_step(const Sent& sent, TimeMs now);

  // protocol_resend.cpp: resend requests and re-synchronisation.
  void handle_resend(long number, TimeMs now);
  void rewind_to(std::size_t pos, long number);
  void resync(long asked, TimeMs now);
  void resync_greet(TimeMs now);
  void finish_resync(TimeMs now);
  bool handle_resync_reply(const Reply& reply, TimeMs now);  // false: not its business
  void count_episode();

  // protocol_timers.cpp: timeouts, probes, polls.
  void tick_handshake(TimeMs now);
  void tick_timeout(TimeMs now, bool now_due = false);
  void tick_temperature_poll(TimeMs now);
  void tick_error_grace(TimeMs now);
  TimeMs ok_limit() const;  // the timeout for what is in flight; -1 while a person is awaited
  bool poll_outstanding() const;

  ProtocolConfig config_;
  FlowMode effective_flow_;
  ProtocolState state_ = ProtocolState::kIdle;
  FirmwareInfo firmware_;
  Status failure_ = ok_status();
  Temperatures temperatures_;
  PromptAssembler prompt_;

  // Numbered lines in order: [0, acked_) acknowledged, [acked_, cursor_) in flight,
  // [cursor_, size) to be sent (new, or again after a resend request). high_water_: one past
  // the last line ever sent since the numbering started.
  std::deque<Sent> history_;
  std::size_t acked_ = 0, cursor_ = 0, high_water_ = 0;
  long next_number_ = 0;
  std::deque<std::string> host_queue_;    // numbered host commands waiting to be framed
  std::deque<std::string> query_queue_;   // queries waiting to go alone
  std::deque<std::string> urgent_queue_;  // prompt answers: past the window, at once
  std::vector<std::string> capture_lines_;

  std::vector<std::string> job_;
  std::int64_t job_next_ = 0;   // next job command to frame
  std::int64_t job_acked_ = 0;  // job commands acknowledged

  // Resend bookkeeping.
  int swallow_oks_ = 0;      // oks that answer an error, not a command
  long rewind_number_ = -1;  // the line of the last honoured resend request
  // Lines that were in flight behind the rewound one: still on the wire or in the receive
  // buffer, they take buffer space and may each echo the request, until the resent line is
  // acknowledged (they reach the firmware before it). Their framed sizes, oldest first.
  std::deque<std::size_t> stale_;
  // After a rewind the window holds back: the requested line goes first (the firmware holds
  // every line before it), then nothing until it is acknowledged, so that nothing new piles
  // into a receive buffer the firmware is flushing. recover_pos_: the requested line's index.
  bool recovering_ = false;
  std::size_t recover_pos_ = 0;
  std::map<long, int> resend_counts_;
  std::deque<std::int64_t> resend_episodes_;  // lines_sent at each honoured request
  bool restart_pending_ = false;              // the job waits for the pipe to drain, then M110
  int pending_error_ = 0;                     // ErrorKind of the Error: line before a Resend:
  long error_last_line_ = -1;  // "Last Line: n" of an Error no Resend has followed yet
  TimeMs error_time_ = 0;
  int buffer_free_ = -1;  // last ADVANCED_OK B
  int resyncs_without_progress_ = 0;
  // A re-synchronisation under way (protocol_resend.cpp): the lines from the first
  // unacknowledged one on when the firmware asked for a line never sent, and what came back
  // since. Each old line the firmware refused made one request, all before the answer to our
  // M110; each it took makes one ok.
  struct Resync {
    bool active = false;
    std::vector<Sent> old;
    std::size_t old_in_flight = 0;  // how many of `old` had been sent
    int refusals = 0;               // requests for lines never sent, one per refused old line
    bool counting = true;           // false once our M110 was refused: the rest are ours
    bool error_open = false;        // an Error line counted, its Resend still to come
    int oks = 0;                    // oks that answer no request
    int host_lines = 0;             // its M110s and M115s (each makes an ok when taken)
    bool report_seen = false;       // M115's FIRMWARE_NAME: the ok after it ends it
  };
  Resync resync_;

  // Timing.
  TimeMs last_progress_ = 0;  // last ok or send into an empty pipe
  int probes_without_progress_ = 0;
  bool answered_since_progress_ = false;  // the printer said something since the last ack
  int handshake_tries_ = 0;
  TimeMs handshake_sent_ = 0;
  bool handshake_m115_sent_ = false;
  bool draining_ = false;  // connect: reading what the port holds before the first M110
  TimeMs drain_start_ = 0, last_rx_ = 0;
  TimeMs next_temperature_poll_ = 0;
  bool autoreport_ = false;

  std::string rx_partial_;
  std::string output_;
  std::vector<Event> events_;
  Counters counters_;
};

}  // namespace rolypoly::printer
