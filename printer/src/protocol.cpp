// The engine's lifecycle, its receive path and its sending (window, barriers, queues).
// Acknowledgements, resends and timers live in protocol_acks.cpp, protocol_resend.cpp and
// protocol_timers.cpp.
#include "printer/protocol.h"

#include <algorithm>

#include <fmt/format.h>

#include "printer/gcode_line.h"

namespace rolypoly::printer {
namespace {

constexpr std::size_t kMaxPartialLine = 4096;  // longer without a newline: garbage
constexpr std::size_t kHistoryKeep = 256;      // acknowledged lines kept for late resends

bool is_long_running(const std::string& word) {
  static const char* const kLong[] = {"G28",  "G29",  "G33",  "G34",  "G4",   "M109",
                                      "M190", "M191", "M303", "M400", "M600", "M48",
                                      "M0",   "M1",   "M226", "G80",  "M116"};
  for (const char* w : kLong) {
    if (word == w) return true;
  }
  return false;
}

bool is_heating(const std::string& word) {
  return word == "M109" || word == "M190" || word == "M191" || word == "M116";
}

bool contains(std::string_view s, std::string_view needle) {
  return s.find(needle) != std::string_view::npos;
}

}  // namespace

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kConnected:
      return "connected";
    case EventKind::kLineAcked:
      return "acked";
    case EventKind::kTemperature:
      return "temperature";
    case EventKind::kResend:
      return "resend";
    case EventKind::kResync:
      return "resync";
    case EventKind::kProbe:
      return "probe";
    case EventKind::kBusy:
      return "busy";
    case EventKind::kHostAction:
      return "action";
    case EventKind::kPrompt:
      return "prompt";
    case EventKind::kPromptClosed:
      return "prompt-closed";
    case EventKind::kQueryDone:
      return "query";
    case EventKind::kMessage:
      return "message";
    case EventKind::kWarning:
      return "warning";
    case EventKind::kFlowChanged:
      return "flow";
    case EventKind::kJobDone:
      return "done";
    case EventKind::kCancelled:
      return "cancelled";
    case EventKind::kReset:
      return "reset";
    case EventKind::kFailed:
      return "failed";
    case EventKind::kEmergencyStop:
      return "estop";
  }
  return "?";
}

const char* to_string(ProtocolState state) {
  switch (state) {
    case ProtocolState::kIdle:
      return "idle";
    case ProtocolState::kHandshake:
      return "handshake";
    case ProtocolState::kReady:
      return "ready";
    case ProtocolState::kPrinting:
      return "printing";
    case ProtocolState::kPaused:
      return "paused";
    case ProtocolState::kCancelling:
      return "cancelling";
    case ProtocolState::kHalted:
      return "halted";
    case ProtocolState::kFailed:
      return "failed";
  }
  return "?";
}

Protocol::Protocol(ProtocolConfig config)
    : config_(std::move(config)),
      effective_flow_(config_.flow == FlowMode::kAuto ? FlowMode::kStopAndWait : config_.flow) {}

void Protocol::connect(TimeMs now) {
  state_ = ProtocolState::kHandshake;
  firmware_ = {};
  failure_ = ok_status();
  host_queue_.clear();
  query_queue_.clear();
  urgent_queue_.clear();
  prompt_.close();
  job_.clear();
  job_next_ = job_acked_ = 0;
  handshake_tries_ = 1;
  handshake_m115_sent_ = false;
  autoreport_ = false;
  buffer_free_ = -1;
  if (config_.connect_quiet_ms > 0) {
    // What the port already holds (a boot banner, the ok of a command sent before we opened
    // it) must not be paired with our first commands: read it first.
    draining_ = true;
    drain_start_ = last_rx_ = now;
    clear_numbering();
    return;
  }
  restart_numbering(now);
}

void Protocol::clear_numbering() {
  history_.clear();
  acked_ = cursor_ = high_water_ = 0;
  next_number_ = 0;
  swallow_oks_ = 0;
  rewind_number_ = -1;
  stale_.clear();
  recovering_ = false;
  resend_counts_.clear();
  restart_pending_ = false;
  error_last_line_ = -1;
  resync_ = {};
  capture_lines_.clear();
}

void Protocol::restart_numbering(TimeMs now) {
  clear_numbering();
  // "N0 M110 N0*125": the one form every firmware reads alike; numbering restarts at 1.
  append_numbered("M110 N0", -1);
  handshake_sent_ = now;
  last_progress_ = now;
  pump(now);
}

bool Protocol::is_pause_command(const std::string& word) const {
  return std::find(config_.pause_commands.begin(), config_.pause_commands.end(), word) !=
         config_.pause_commands.end();
}

void Protocol::append_numbered(std::string command, std::int64_t job_index, bool capture) {
  const std::string word = command_word(command);
  Sent sent{next_number_,
            frame_line(next_number_, command),
            std::move(command),
            job_index,
            word == "M105",
            is_long_running(word),
            is_heating(word),
            is_pause_command(word),
            capture,
            word == "M110"};
  ++next_number_;
  history_.push_back(std::move(sent));
}

bool Protocol::waiting_for_user() const {
  for (std::size_t i = acked_; i < cursor_; ++i) {
    if (history_[i].waits_for_user) return true;
  }
  return false;
}

bool Protocol::window_allows(const Sent& next) const {
  // With nothing of ours in flight one line may always go: the firmware consumed the line it
  // rejected, which made room for it (and progress never waits on stale lines that vanished).
  if (in_flight() == 0) return true;
  // A re-synchronisation's M110 and M115 go together: Marlin takes M110's number as it reads
  // the line, and nothing else goes until M115's ok.
  if (resync_.active) return true;
  // A query goes alone, so that what the printer prints until its ok is its answer.
  if (next.capture) return false;
  // Nothing follows an M110 (it renumbers), a pause (the printer waits for a person, and
  // lines behind it would fill the buffers its answer needs) or a query until its ok.
  for (std::size_t i = acked_; i < cursor_; ++i) {
    const Sent& s = history_[i];
    if (s.renumbers || s.waits_for_user || s.capture) return false;
  }
  const bool one_at_a_time =
      state_ == ProtocolState::kHandshake || effective_flow_ != FlowMode::kWindow;
  if (recovering_) {
    // The resent line is out: nothing more until its ok.
    if (cursor_ > recover_pos_) return false;
    // The line the firmware asked for goes first, whatever is in flight before it: the
    // request says the firmware holds all of that (their oks may be still to come, or never,
    // for firmware that answers a duplicate with the request itself).
    if (one_at_a_time) return true;
  } else if (one_at_a_time) {
    return false;
  }
  const std::size_t n = in_flight() + stale_.size();
  // Lines beyond the command queue's capacity wait in the receive buffer: they must fit
  // there, or the firmware loses bytes (and asks for resends).
  const long capacity = firmware_.advanced_ok && buffer_free_ >= 0
                            ? buffer_free_
                            : std::max(1, config_.command_buffer);
  const long excess = static_cast<long>(n) + 1 - capacity;
  if (excess <= 0) return true;
  // Stale lines pass through the receive buffer ahead of the new ones: count them all.
  std::size_t bytes = next.framed.size();
  for (std::size_t b : stale_) bytes += b;
  const std::size_t real = in_flight();
  for (long k = 1; k < excess && static_cast<std::size_t>(k) <= real; ++k) {
    bytes += history_[cursor_ - static_cast<std::size_t>(k)].framed.size();
  }
  return bytes + 1 <= static_cast<std::size_t>(std::max(1, config_.rx_buffer_bytes));
}

void Protocol::send_entry(std::size_t index, TimeMs now) {
  if (in_flight() == 0) last_progress_ = now;
  const Sent& s = history_[index];
  output_ += s.framed;
  ++counters_.lines_sent;
  counters_.bytes_sent += static_cast<std::int64_t>(s.framed.size());
  high_water_ = std::max(high_water_, index + 1);
}

void Protocol::pump(TimeMs now) {
  if (state_ == ProtocolState::kIdle || state_ == ProtocolState::kHalted ||
      state_ == ProtocolState::kFailed || draining_) {
    return;
  }
  for (;;) {
    if (cursor_ < history_.size()) {
      // Lines the printer asked for again (or framed by a re-synchronisation).
      if (!window_allows(history_[cursor_])) break;
      send_entry(cursor_, now);
      ++cursor_;
      continue;
    }
    // Nothing new during a handshake, or while a re-synchronisation waits to learn which of
    // the old lines the firmware took.
    if (state_ == ProtocolState::kHandshake || resync_.active) break;
    if (!urgent_queue_.empty()) {
      // A prompt's answer: the printer waits for it with its buffers possibly full, and its
      // emergency parser acts on it as the bytes arrive.
      append_numbered(urgent_queue_.front(), -1);
      urgent_queue_.pop_front();
      send_entry(cursor_, now);
      ++cursor_;
      continue;
    }
    // A new line is framed only when it may go at once, so that nothing framed waits
    // behind a probe, a pause or a cancel.
    const std::string* next = nullptr;
    std::int64_t job_index = -1;
    bool capture = false;
    if (!host_queue_.empty()) {
      next = &host_queue_.front();
    } else if (!query_queue_.empty()) {
      next = &query_queue_.front();
      capture = true;
    } else if (restart_pending_) {
      // A job starts on fresh numbering once everything before it is acknowledged.
      if (in_flight() == 0) restart_numbering(now);
      return;
    } else if (state_ == ProtocolState::kPrinting && job_next_ < job_size()) {
      job_index = job_next_;
      next = &job_[static_cast<std::size_t>(job_next_)];
    }
    if (next == nullptr) break;
    append_numbered(*next, job_index, capture);
    if (!window_allows(history_.back())) {
      history_.pop_back();
      --next_number_;
      break;
    }
    if (job_index >= 0) {
      ++job_next_;
    } else if (capture) {
      query_queue_.pop_front();
      capture_lines_.clear();
    } else {
      host_queue_.pop_front();
    }
    send_entry(cursor_, now);
    ++cursor_;
  }
}

void Protocol::receive(std::string_view bytes, TimeMs now) {
  counters_.bytes_received += static_cast<std::int64_t>(bytes.size());
  if (!bytes.empty()) last_rx_ = now;
  for (char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (!rx_partial_.empty()) {
        std::string line;
        line.swap(rx_partial_);
        handle_line(line, now);
      }
      continue;
    }
    if (rx_partial_.size() >= kMaxPartialLine) rx_partial_.clear();
    rx_partial_.push_back(c);
  }
  prune_history();
}

void Protocol::handle_draining_line(const Reply& r, TimeMs now) {
  // Before our first command every line is the printer's own: a boot banner, auto-reports,
  // the answer to whatever was sent before the port was ours. Only identity is kept.
  switch (r.kind) {
    case ReplyKind::kFirmware:
      firmware_.name = std::string(r.name);
      apply_firmware_defaults();
      break;
    case ReplyKind::kCapability:
      firmware_.capabilities[std::string(r.name)] = r.flag;
      break;
    case ReplyKind::kStart:
      emit({EventKind::kMessage, "the printer booted as the port opened"});
      break;
    default:
      break;
  }
  (void)now;
}

void Protocol::handle_line(std::string_view line, TimeMs now) {
  if (state_ == ProtocolState::kIdle || state_ == ProtocolState::kFailed) return;
  const Reply r = parse_reply(line);
  if (r.kind == ReplyKind::kEmpty) return;
  if (draining_) {
    handle_draining_line(r, now);
    return;
  }
  // A query's answer is everything the printer prints until its ok.
  const bool capturing = in_flight() > 0 && history_[acked_].capture;
  if (capturing && r.kind != ReplyKind::kOk && r.kind != ReplyKind::kResend &&
      r.kind != ReplyKind::kError && r.kind != ReplyKind::kBusy) {
    capture_lines_.emplace_back(r.text);
  }
  if (r.kind != ReplyKind::kOk && r.kind != ReplyKind::kBusy) answered_since_progress_ = true;
  if (resync_.active && handle_resync_reply(r, now)) {
    check_job_finished(now);
    pump(now);
    return;
  }
  switch (r.kind) {
    case ReplyKind::kEmpty:
      return;
    case ReplyKind::kOk:
      handle_ok(r, now);
      break;
    case ReplyKind::kResend:
      last_progress_ = now;
      error_last_line_ = -1;
      swallow_oks_ = config_.resend_sends_ok ? 1 : 0;
      handle_resend(r.number, now);
      pending_error_ = 0;
      break;
    case ReplyKind::kError:
      last_progress_ = now;
      // The ok after an error answers it, whether its Resend arrives intact or not.
      swallow_oks_ = r.error != ErrorKind::kOther && config_.resend_sends_ok ? 1 : 0;
      pending_error_ = static_cast<int>(r.error);
      if (r.error == ErrorKind::kOther) {
        emit({EventKind::kWarning, std::string(r.text)});
      } else if (r.last_line >= 0) {
        // Firmware follows this with a Resend; if none comes, the Last Line says it all.
        error_last_line_ = r.last_line;
        error_time_ = now;
      }
      break;
    case ReplyKind::kFatal:
      if (state_ == ProtocolState::kHalted) return;
      state_ = ProtocolState::kHalted;
      failure_ = make_error(ErrorCode::kProtocol, fmt::format("the printer halted: {}", r.text));
      emit({EventKind::kFailed, failure_.error().message});
      return;
    case ReplyKind::kBusy:
      // "wait" means the firmware idles with an empty queue: with lines in flight for a
      // while, the line or its ok was lost. No keepalive then, but a reason to probe at once
      // instead of after the timeout. "busy:" is a keepalive.
      emit({EventKind::kBusy, std::string(r.text)});
      if (r.text != "wait") {
        last_progress_ = now;
      } else if (in_flight() > 0 && now - last_progress_ >= config_.wait_probe_ms) {
        tick_timeout(now, true);
        if (state_ == ProtocolState::kFailed) return;
      }
      break;
    case ReplyKind::kTemperature: {
      temperatures_ = r.temperatures;
      Event e{EventKind::kTemperature, std::string(r.text)};
      e.temperatures = r.temperatures;
      emit(std::move(e));
      for (std::size_t i = acked_; i < cursor_; ++i) {
        if (history_[i].heating) last_progress_ = now;  // a blocking heat-up reports
      }
      break;
    }
    case ReplyKind::kStart:
      handle_start(now);
      return;
    case ReplyKind::kAction:
      handle_action(r, now);
      break;
    case ReplyKind::kFirmware:
      firmware_.name = std::string(r.name);
      apply_firmware_defaults();
      break;
    case ReplyKind::kCapability:
      handle_capability(r);
      break;
    case ReplyKind::kEcho:
      if (contains(r.text, "Unknown command")) {
        emit({EventKind::kWarning, std::string(r.text)});
      } else {
        emit({EventKind::kMessage, std::string(r.text)});
      }
      break;
    case ReplyKind::kUnknown:
      // Possibly a garbled ok: it must not be taken for the ok that answers a resend.
      ++counters_.unknown_lines;
      // A garbled ok must not be taken for the one that answers a resend, but a garbled line
      // right after an Error, longer than an ok, is its Resend: the ok after it is the error's.
      if (pending_error_ == 0 || r.text.size() <= 3) swallow_oks_ = 0;
      emit({EventKind::kMessage, std::string(r.text)});
      break;
  }
  check_job_finished(now);
  pump(now);
}

void Protocol::handle_start(TimeMs now) {
  if (state_ == ProtocolState::kHandshake) {
    // The board (re)booted while we were greeting it: what we sent is lost. Greet again,
    // once its banner is over.
    if (config_.connect_quiet_ms > 0) {
      draining_ = true;
      drain_start_ = last_rx_ = now;
      handshake_m115_sent_ = false;
      clear_numbering();
    } else {
      restart_numbering(now);
    }
    return;
  }
  if (state_ == ProtocolState::kHalted) return;
  const bool had_job = job_active();
  failure_ = make_error(ErrorCode::kProtocol,
                        had_job ? fmt::format("the printer restarted during the job after {} of {} "
                                              "lines were acknowledged",
                                              job_acked_, job_size())
                                : std::string("the printer restarted"));
  emit({EventKind::kReset, failure_.error().message});
  state_ = ProtocolState::kHandshake;
  handshake_tries_ = 1;
  handshake_m115_sent_ = false;
  host_queue_.clear();
  query_queue_.clear();
  urgent_queue_.clear();
  prompt_.close();
  job_next_ = job_size();
  if (config_.connect_quiet_ms > 0) {
    draining_ = true;
    drain_start_ = last_rx_ = now;
    clear_numbering();
  } else {
    restart_numbering(now);
  }
}

void Protocol::handle_action(const Reply& r, TimeMs now) {
  emit({EventKind::kHostAction,
        r.argument.empty() ? std::string(r.name) : fmt::format("{} {}", r.name, r.argument)});
  switch (prompt_.feed(r.name, r.argument)) {
    case PromptAssembler::Change::kShown: {
      Event e{EventKind::kPrompt, prompt_.shown()->text};
      e.lines = prompt_.shown()->choices;
      emit(std::move(e));
      return;
    }
    case PromptAssembler::Change::kClosed:
      emit({EventKind::kPromptClosed});
      return;
    case PromptAssembler::Change::kNone:
      break;
  }
  if (r.name == "pause") pause();
  // "paused" reports a pause the firmware makes itself. Inside a pause command of the job
  // (M600, M0...) that command's ok ends it, and holding the job as well would leave it
  // held when no "resumed" follows; anywhere else (a pause from the printer's display) the
  // host holds the job until "resumed".
  if (r.name == "paused" && !waiting_for_user()) pause();
  if (r.name == "resume" || r.name == "resumed") resume(now);
  if (r.name == "cancel") cancel(now);
}

void Protocol::handle_capability(const Reply& r) {
  const std::string name(r.name);
  firmware_.capabilities[name] = r.flag;
  // Firmware that prints M115's report after its ok still gets auto-reports turned on.
  if (name == "AUTOREPORT_TEMP" && r.flag && !autoreport_ && state_ != ProtocolState::kHandshake &&
      config_.temperature_interval_s > 0) {
    autoreport_ = true;
    host_queue_.push_back(fmt::format("M155 S{}", config_.temperature_interval_s));
  }
}

void Protocol::disconnected(std::string_view why) {
  if (state_ == ProtocolState::kFailed) return;
  fail(ErrorCode::kDevice, fmt::format("the printer disconnected: {}", why));
}

Status Protocol::start_job(std::vector<std::string> commands, TimeMs now, bool fresh_numbering) {
  if (state_ != ProtocolState::kReady) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("cannot start a job while {}", to_string(state_)));
  }
  if (commands.empty()) {
    return make_error(ErrorCode::kParse, "the job has no commands: nothing to print");
  }
  for (std::size_t i = 0; i < commands.size(); ++i) {
    Status s = check_sendable(commands[i]);
    if (!s.ok()) {
      return make_error(ErrorCode::kParse, s.error().message, fmt::format("job line {}", i + 1));
    }
  }
  job_ = std::move(commands);
  job_next_ = job_acked_ = 0;
  failure_ = ok_status();
  state_ = ProtocolState::kPrinting;
  resend_episodes_.clear();
  resyncs_without_progress_ = 0;
  restart_pending_ = fresh_numbering;
  pump(now);
  check_job_finished(now);
  return ok_status();
}

void Protocol::send_command(std::string_view command, TimeMs now) {
  const std::string stripped = strip_comment(command);
  if (!check_sendable(stripped).ok()) {
    emit({EventKind::kWarning, fmt::format("not sent: {}", command)});
    return;
  }
  host_queue_.push_back(stripped);
  pump(now);
}

void Protocol::query(std::string_view command, TimeMs now) {
  const std::string stripped = strip_comment(command);
  if (!check_sendable(stripped).ok()) {
    emit({EventKind::kWarning, fmt::format("not sent: {}", command)});
    return;
  }
  query_queue_.push_back(stripped);
  pump(now);
}

void Protocol::answer_prompt(int choice, TimeMs now) {
  if (choice < 0) return;
  if (prompt_.shown()) emit({EventKind::kPromptClosed, fmt::format("answered {}", choice)});
  prompt_.close();
  urgent_queue_.push_back(fmt::format("M876 S{}", choice));
  pump(now);
}

void Protocol::pause() {
  if (state_ == ProtocolState::kPrinting) state_ = ProtocolState::kPaused;
}

void Protocol::resume(TimeMs now) {
  if (state_ == ProtocolState::kPaused) state_ = ProtocolState::kPrinting;
  pump(now);
}

void Protocol::cancel(TimeMs now) {
  if (!job_active() || state_ == ProtocolState::kCancelling) return;
  // Drop what is framed but unsent; what is in flight still runs (a few moves at most).
  history_.resize(cursor_);
  next_number_ = history_.empty() ? 1 : history_.back().number + 1;
  job_next_ = job_size();
  restart_pending_ = false;
  host_queue_.clear();
  query_queue_.clear();
  // A prompt still open (a pause waiting for the user) must be answered, or the firmware
  // never takes the safe-state commands from its queue.
  if (prompt_.shown()) answer_prompt(0, now);
  for (const auto& c : config_.cancel_commands) host_queue_.push_back(c);
  state_ = ProtocolState::kCancelling;
  pump(now);
  check_job_finished(now);
}

void Protocol::emergency_stop(TimeMs now) {
  // Unnumbered first: it needs no checksum and no line number to be obeyed.
  output_ += "M112\n";
  history_.resize(cursor_);
  next_number_ = history_.empty() ? 1 : history_.back().number + 1;
  append_numbered("M112", -1);
  output_ += history_.back().framed;
  output_ += "M104 S0\nM140 S0\n";
  cursor_ = history_.size();
  state_ = ProtocolState::kHalted;
  failure_ = make_error(ErrorCode::kCancelled, "emergency stop (M112): the printer needs a reset");
  emit({EventKind::kEmergencyStop, failure_.error().message});
  (void)now;
}

void Protocol::check_job_finished(TimeMs now) {
  (void)now;
  const bool drained = in_flight() == 0 && cursor_ == history_.size() && host_queue_.empty() &&
                       query_queue_.empty() && urgent_queue_.empty() && !resync_.active;
  if (!drained) return;
  if (state_ == ProtocolState::kPrinting && !restart_pending_ && job_next_ == job_size()) {
    state_ = ProtocolState::kReady;
    emit({EventKind::kJobDone, fmt::format("{} lines", job_size())});
  } else if (state_ == ProtocolState::kCancelling) {
    state_ = ProtocolState::kReady;
    failure_ =
        make_error(ErrorCode::kCancelled, "the job was cancelled; heaters and motors are off");
    emit({EventKind::kCancelled, failure_.error().message});
  }
}

void Protocol::fail(ErrorCode code, std::string message) {
  state_ = ProtocolState::kFailed;
  failure_ = make_error(code, std::move(message));
  emit({EventKind::kFailed, failure_.error().message});
}

void Protocol::apply_firmware_defaults() {
  if (!config_.detect_firmware) return;
  const std::string& n = firmware_.name;
  const bool rrf = contains(n, "RepRapFirmware");
  const bool buddy = contains(n, "Buddy");
  const bool known_window = contains(n, "Marlin") || contains(n, "Prusa") || contains(n, "Klipper");
  if (rrf) config_.asks_resend = false;
  if (buddy) config_.resend_sends_ok = false;
  if (config_.flow == FlowMode::kAuto) {
    effective_flow_ = known_window && !rrf ? FlowMode::kWindow : FlowMode::kStopAndWait;
  }
}

void Protocol::prune_history() {
  if (acked_ <= 2 * kHistoryKeep || cursor_ < acked_) return;
  const std::size_t drop = acked_ - kHistoryKeep;
  history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(drop));
  acked_ -= drop;
  cursor_ -= drop;
  high_water_ -= std::min(high_water_, drop);
  recover_pos_ -= std::min(recover_pos_, drop);
}

std::string Protocol::take_output() {
  std::string out;
  out.swap(output_);
  return out;
}

std::vector<Event> Protocol::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace rolypoly::printer
