// A print from a loaded job to its end: resume arithmetic, the connection and reconnection,
// the journal, M73, prompts and the live figures (print_session.h).
#include "printer/print_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

constexpr TimeMs kJournalEveryMs = 250;

std::string layer_text(const Job& job, std::int64_t index) {
  if (job.layers.empty()) return "no layers";
  const auto layer = layer_of(job, index);
  return fmt::format("layer {}, Z {:.2f} mm", layer,
                     job.layers[static_cast<std::size_t>(layer)].z_mm);
}

// The session's totals take each connection's counters before the connection goes.
void add_counters(Protocol::Counters& totals, const Protocol::Counters& c) {
  totals.lines_sent += c.lines_sent;
  totals.bytes_sent += c.bytes_sent;
  totals.resends += c.resends;
  totals.stale_resends_ignored += c.stale_resends_ignored;
  totals.probes += c.probes;
  totals.resyncs += c.resyncs;
}

}  // namespace

PrintSession::PrintSession(Job original, PrintOptions options)
    : original_(std::move(original)), job_(original_), options_(std::move(options)) {}

PrintSession::PrintSession(PrintSession&&) noexcept = default;
PrintSession& PrintSession::operator=(PrintSession&&) noexcept = default;
PrintSession::~PrintSession() = default;

Result<PrintSession> PrintSession::prepare(Job job, PrintOptions options,
                                           std::vector<std::string>* notes) {
  auto note = [&](std::string text) {
    if (notes) notes->push_back(std::move(text));
  };
  if (job.commands.empty()) {
    return make_error(ErrorCode::kParse,
                      "the file holds no G-code commands: there is nothing to print",
                      options.job_path);
  }
  const auto size = static_cast<std::int64_t>(job.commands.size());
  PrintSession session(std::move(job), std::move(options));
  const PrintOptions& o = session.options_;
  if (o.resume == ResumeFrom::kStart) return session;

  auto record = o.journal_path.empty() ? Result<JournalRecord>(make_error(ErrorCode::kIo, "none"))
                                       : read_journal(o.journal_path);
  if (o.resume == ResumeFrom::kJournal) {
    if (!record.ok()) {
      return make_error(
          record.error().code,
          record.error().message + "; without a journal, resume from a layer (--resume-from-layer)",
          o.journal_path);
    }
    if (record->commands != size) {
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("the journal is of a file of {} commands, this one has {}: "
                                    "it belongs to another file (or this one changed)",
                                    record->commands, size),
                        o.journal_path);
    }
    if (record->outcome == "done" || record->acknowledged >= size) {
      return make_error(ErrorCode::kInvalidArgument,
                        "the journal says the whole file was printed: nothing to resume",
                        o.journal_path);
    }
    auto resumed = resume_from_command(session.original_, record->acknowledged, record->z_mm);
    if (!resumed.ok()) return resumed.error();
    note(fmt::format("journal {}: {} of {} lines acknowledged; resuming at file line {} ({})",
                     o.journal_path, record->acknowledged, size,
                     session.original_.source_lines[static_cast<std::size_t>(record->acknowledged)],
                     layer_text(session.original_, record->acknowledged)));
    session.offset_ = resumed->skipped;
    session.preamble_ = static_cast<std::int64_t>(resumed->preamble);
    session.job_ = std::move(resumed->job);
    return session;
  }

  // From a layer: the journal, when there is one, says where the nozzle stopped.
  std::optional<double> stopped_z;
  if (record.ok()) {
    stopped_z = record->z_mm;
    note(fmt::format("journal {}: {} of {} lines acknowledged, layer {} at Z {:.2f} mm",
                     o.journal_path, record->acknowledged, record->commands, record->layer,
                     record->z_mm));
  } else {
    note(fmt::format("warning: no journal at {}: the nozzle height is assumed to be layer {}'s",
                     o.journal_path, o.resume_layer));
  }
  auto resumed = resume_from_layer(session.original_, o.resume_layer, stopped_z);
  if (!resumed.ok()) return make_error(resumed.error().code, resumed.error().message, o.job_path);
  if (record.ok() && resumed->skipped > record->acknowledged) {
    note(fmt::format(
        "warning: layer {} starts after the last acknowledged line {}: lines {}-{} will not be "
        "printed",
        o.resume_layer, record->acknowledged, record->acknowledged + 1, resumed->skipped));
  }
  const double layer_z = session.original_.layers[static_cast<std::size_t>(o.resume_layer)].z_mm;
  if (stopped_z && layer_z + 1e-6 < *stopped_z) {
    note(
        fmt::format("warning: layer {} is below where the job stopped (Z {:.2f} mm): the nozzle "
                    "will move down onto printed layers",
                    o.resume_layer, *stopped_z));
  }
  session.offset_ = resumed->skipped;
  session.preamble_ = static_cast<std::int64_t>(resumed->preamble);
  session.job_ = std::move(resumed->job);
  return session;
}

std::int64_t PrintSession::original_acked() const {
  const std::int64_t acked = protocol_ ? protocol_->job_acked() : 0;
  return offset_ + std::max<std::int64_t>(0, acked - preamble_);
}

std::optional<std::string> PrintSession::pause_note() const {
  // The pause in flight is the first line not acknowledged, or close to it.
  const std::int64_t at = protocol_ ? protocol_->job_acked() : 0;
  for (std::int64_t i = std::max<std::int64_t>(0, at - 2); i <= at + 2; ++i) {
    if (auto it = job_.pause_notes.find(i); it != job_.pause_notes.end()) return it->second;
  }
  return std::nullopt;
}

Status PrintSession::connect(const SessionHooks& hooks) {
  if (!options_.log_path.empty() && !log_) {
    log_ = std::make_unique<ConversationLog>();
    if (Status s = log_->open(options_.log_path); !s.ok()) return s;
  }
  auto port = open_serial_port(options_.port.path, options_.port_options, options_.backend);
  if (!port.ok()) return make_error(port.error().code, port.error().message, options_.port.path);
  port_ = std::move(port).value();
  protocol_ = std::make_unique<Protocol>(options_.protocol);
  streamer_ = std::make_unique<Streamer>(*port_, *protocol_, log_.get());
  if (hooks.info) {
    hooks.info(fmt::format("connecting to {} at {} baud ({})", options_.port.path,
                           options_.port_options.baud, port_->backend()));
  }
  Status s = streamer_->handshake(options_.handshake_timeout_ms,
                                  [&](const Event& e) { on_event(e, hooks); });
  if (!s.ok()) return make_error(s.error().code, s.error().message, options_.port.path);
  if (hooks.info) hooks.info("connected: " + connection());
  return ok_status();
}

std::string PrintSession::connection() const {
  if (!protocol_) return "not connected";
  const std::string& name = protocol_->firmware().name;
  return fmt::format(
      "{} ({})", name.empty() ? "unknown firmware" : name,
      protocol_->flow() == FlowMode::kWindow ? "send-ahead window" : "one line at a time");
}

Status PrintSession::run(const SessionHooks& hooks) {
  started_ = monotonic_ms();
  meter_ = std::make_unique<ThroughputMeter>(options_.port_options.baud, started_);
  if (!options_.journal_path.empty()) {
    journal_ = std::make_unique<JournalWriter>();
    if (Status s = journal_->open(options_.journal_path, options_.job_path,
                                  static_cast<std::int64_t>(original_.commands.size()));
        !s.ok()) {
      if (hooks.warning)
        hooks.warning(s.error().message + "; the job cannot be resumed after a crash");
      journal_.reset();
    }
  }
  Status s = connect(hooks);
  while (s.ok()) {
    s = stream(hooks);
    if (s.ok() || finished_ || options_.reconnect_s <= 0 || s.error().code != ErrorCode::kDevice) {
      break;
    }
    s = reconnect(hooks, s.error());
  }
  if (protocol_) add_counters(totals_, protocol_->counters());
  write_journal(true);
  if (journal_) {
    if (s.ok()) {
      journal_->end("done", "");
    } else {
      journal_->end(s.error().code == ErrorCode::kCancelled ? "cancelled" : "failed",
                    s.error().message);
    }
  }
  outcome_ = s;
  return s;
}

Status PrintSession::stream(const SessionHooks& hooks) {
  Status s = protocol_->start_job(job_.commands, monotonic_ms());
  if (!s.ok()) return make_error(s.error().code, s.error().message, options_.job_path);
  bool done = false;
  Status result = ok_status();
  auto handler = [&](const Event& e) {
    on_event(e, hooks);
    switch (e.kind) {
      case EventKind::kJobDone:
        done = finished_ = true;
        break;
      case EventKind::kCancelled:
      case EventKind::kReset:
      case EventKind::kFailed:
      case EventKind::kEmergencyStop:
        done = true;
        result = protocol_->failure();
        break;
      default:
        break;
    }
  };
  while (!done) {
    Status st = streamer_->step(20, handler);
    if (!st.ok() && !done) {
      result = protocol_->failure().ok() ? st : protocol_->failure();
      break;
    }
    after_step(hooks);
  }
  if (finished_ && result.ok() && options_.display_progress && !original_.has_progress_commands) {
    // The last percent the display got was for the last line sent, not for the job's end.
    auto shown = ask("M73 P100 R0", hooks);
    if (!shown.ok() && hooks.warning) hooks.warning("M73 P100: " + shown.error().message);
  }
  // Let an emergency stop's bytes leave.
  (void)streamer_->step(0, {});
  write_journal(true);
  return result;
}

Status PrintSession::reconnect(const SessionHooks& hooks, const Error& why) {
  const std::int64_t first = original_acked();
  add_counters(totals_, protocol_->counters());
  write_journal(true);
  streamer_.reset();
  protocol_.reset();
  port_.reset();  // release the port: the printer comes back on it, or on another
  if (hooks.warning) {
    hooks.warning(fmt::format("{}; waiting up to {} s for the printer to come back", why.message,
                              options_.reconnect_s));
  }
  bool give_up = false;
  const TimeMs deadline = monotonic_ms() + static_cast<TimeMs>(options_.reconnect_s) * 1000;
  for (;;) {
    const auto left_s =
        static_cast<int>(std::max<TimeMs>(1, (deadline - monotonic_ms() + 999) / 1000));
    auto found = wait_for_same_printer(options_.port, left_s, [&] {
      if (hooks.poll) hooks.poll();
      give_up = cancel_requested_;
      return !give_up;
    });
    if (!found.ok()) return found.error();
    options_.port.path = *found;
    restart_from(first);
    if (hooks.info) {
      hooks.info(fmt::format("the printer is back on {}: resuming at file line {} ({})", *found,
                             original_.source_lines[static_cast<std::size_t>(first)],
                             layer_text(original_, first)));
    }
    // The board may still be booting: give the handshake its retries.
    Status s = connect(hooks);
    if (s.ok()) {
      ++reconnects_;
      return s;
    }
    // Not ours yet (the port appeared and went again, or is still being set up): wait on.
    if (s.error().code != ErrorCode::kDevice || monotonic_ms() >= deadline) return s;
    if (hooks.warning) hooks.warning(s.error().message + "; waiting on");
    streamer_.reset();
    protocol_.reset();
    port_.reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

void PrintSession::restart_from(std::int64_t original_index) {
  auto resumed = resume_from_command(original_, original_index);
  if (!resumed.ok()) return;
  offset_ = resumed->skipped;
  preamble_ = static_cast<std::int64_t>(resumed->preamble);
  job_ = std::move(resumed->job);
  last_display_percent_ = -1;
  prompt_.reset();
  held_by_printer_ = false;
}

void PrintSession::on_event(const Event& e, const SessionHooks& hooks) {
  switch (e.kind) {
    case EventKind::kWarning:
      if (hooks.warning) hooks.warning("printer: " + e.text);
      break;
    case EventKind::kFlowChanged:
    case EventKind::kReset:
    case EventKind::kResync:
    case EventKind::kEmergencyStop:
      if (hooks.warning) hooks.warning(fmt::format("{}: {}", to_string(e.kind), e.text));
      break;
    case EventKind::kPrompt:
      prompt_ = SessionPrompt{e.text, e.lines, pause_note().value_or(""), true};
      if (hooks.prompt) hooks.prompt(*prompt_);
      break;
    case EventKind::kPromptClosed:
      if (prompt_ && prompt_->from_printer) {
        prompt_.reset();
        if (hooks.prompt_closed) hooks.prompt_closed();
      }
      break;
    case EventKind::kHostAction:
      if (protocol_ && protocol_->state() == ProtocolState::kPaused && !prompt_ &&
          (e.text == "pause" || e.text == "paused")) {
        // The printer holds the job and asks nothing itself (Prusa's M601, a pause from its
        // display): the host asks.
        held_by_printer_ = true;
        prompt_ = SessionPrompt{
            "the printer paused the job", {"Resume", "Cancel"}, pause_note().value_or(""), false};
        if (hooks.prompt) hooks.prompt(*prompt_);
      } else if ((e.text == "resume" || e.text == "resumed") && prompt_ && !prompt_->from_printer) {
        held_by_printer_ = false;
        prompt_.reset();
        if (hooks.prompt_closed) hooks.prompt_closed();
      }
      break;
    default:
      break;
  }
}

void PrintSession::after_step(const SessionHooks& hooks) {
  const TimeMs now = monotonic_ms();
  const auto& c = protocol_->counters();
  meter_->sample(
      now, totals_.bytes_sent + c.bytes_sent,
      totals_.resends - totals_.stale_resends_ignored + c.resends - c.stale_resends_ignored);
  if (auto w = meter_->climb_warning(now); w && hooks.warning) hooks.warning(*w);
  if (options_.display_progress && !original_.has_progress_commands &&
      protocol_->state() == ProtocolState::kPrinting) {
    const SessionProgress p = progress();
    const int percent = static_cast<int>(std::floor(p.fraction * 100.0));
    if (percent != last_display_percent_) {
      last_display_percent_ = percent;
      protocol_->send_command(p.remaining_s
                                  ? fmt::format("M73 P{} R{}", percent,
                                                static_cast<long>(std::ceil(*p.remaining_s / 60.0)))
                                  : fmt::format("M73 P{}", percent),
                              now);
    }
  }
  write_journal(false);
  if (hooks.poll) hooks.poll();
}

void PrintSession::write_journal(bool force) {
  if (!journal_) return;
  const TimeMs now = monotonic_ms();
  if (!force && now - last_journal_ < kJournalEveryMs) return;
  last_journal_ = now;
  const std::int64_t acked = original_acked();
  if (acked < tracked_index_) {  // the state moves forwards only; replay after a rewind
    tracked_state_ = JobState{};
    tracked_index_ = 0;
  }
  apply_commands(original_, tracked_index_, acked, tracked_state_);
  tracked_index_ = acked;
  journal_->ack(acked, layer_of(original_, std::max<std::int64_t>(0, acked - 1)), tracked_state_.z);
}

SessionProgress PrintSession::progress() const {
  SessionProgress p;
  if (sd_mode_) {
    p.bytes = true;
    p.done = sd_done_;
    p.total = sd_total_;
    p.fraction = sd_total_ > 0 ? static_cast<double>(sd_done_) / static_cast<double>(sd_total_) : 0;
    const TimeMs now = monotonic_ms();
    p.elapsed_s = static_cast<double>(now - started_) / 1000.0;
    if (p.fraction > 0.01) p.remaining_s = p.elapsed_s * (1 - p.fraction) / p.fraction;
    if (protocol_) {
      p.temperatures = protocol_->temperatures();
      p.waiting_for_user = protocol_->prompt().has_value();
    }
    return p;
  }
  p.total = static_cast<std::int64_t>(original_.commands.size());
  p.done = std::min(original_acked(), p.total);
  p.fraction = p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
  const TimeMs now = monotonic_ms();
  p.elapsed_s = static_cast<double>(now - started_) / 1000.0;
  if (original_.estimated_s) {
    p.remaining_s = *original_.estimated_s * (1.0 - p.fraction);
  } else if (p.done - offset_ > 50) {
    p.remaining_s =
        p.elapsed_s * static_cast<double>(p.total - p.done) / static_cast<double>(p.done - offset_);
  }
  p.layer = layer_of(original_, std::max<std::int64_t>(0, p.done - 1));
  if (!original_.layers.empty()) p.z_mm = original_.layers[static_cast<std::size_t>(p.layer)].z_mm;
  if (protocol_) {
    p.temperatures = protocol_->temperatures();
    p.paused = protocol_->state() == ProtocolState::kPaused;
    p.waiting_for_user = protocol_->waiting_for_user();
  }
  if (meter_) {
    p.wire_pct = meter_->utilisation_pct(now);
    p.resends_per_min = meter_->resends_per_min(now);
  }
  return p;
}

void PrintSession::pause() {
  if (sd_mode_ && protocol_) return protocol_->send_command("M25", monotonic_ms());
  if (protocol_) protocol_->pause();
}

void PrintSession::resume() {
  held_by_printer_ = false;
  if (prompt_ && !prompt_->from_printer) prompt_.reset();
  if (sd_mode_ && protocol_) return protocol_->send_command("M24", monotonic_ms());
  if (protocol_) protocol_->resume(monotonic_ms());
}

void PrintSession::cancel() {
  cancel_requested_ = true;
  if (sd_mode_ && protocol_) {
    const TimeMs now = monotonic_ms();
    if (protocol_->prompt()) protocol_->answer_prompt(0, now);
    protocol_->send_command("M524", now);
    for (const auto& c : options_.protocol.cancel_commands) protocol_->send_command(c, now);
    return;
  }
  if (protocol_) protocol_->cancel(monotonic_ms());
}

void PrintSession::emergency_stop() {
  cancel_requested_ = true;
  if (protocol_) protocol_->emergency_stop(monotonic_ms());
}

void PrintSession::answer_prompt(int index) {
  if (!prompt_) return;
  if (prompt_->from_printer) {
    if (protocol_) protocol_->answer_prompt(index, monotonic_ms());
    prompt_.reset();
    return;
  }
  prompt_.reset();
  if (index == 0) {
    resume();
  } else {
    cancel();
  }
}

std::string PrintSession::resume_hint() const {
  const std::int64_t first = original_acked();
  const auto total = static_cast<std::int64_t>(original_.commands.size());
  if (first >= total) return {};
  return fmt::format(
      "{} of {} lines were acknowledged ({}); after fixing the cause, resume with: rolypoly "
      "print {} --port {} --resume. It starts at file line {}, the first the printer had not "
      "acknowledged: it heats up, lifts, homes X and Y (never Z) and goes back to where the "
      "nozzle stopped with the extrusion as it was. The resumed layer may show a seam or a "
      "small blob there, and if the printer reset, a short gap: the moves it had acknowledged "
      "but not yet made (up to its planner's 16) are lost with it. To restart the layer "
      "instead: --resume-from-layer {}",
      first, total, layer_text(original_, first), options_.job_path, options_.port.path,
      original_.source_lines[static_cast<std::size_t>(first)],
      layer_of(original_, std::max<std::int64_t>(0, first)));
}

std::string PrintSession::summary() const {
  Protocol::Counters c = totals_;
  const TimeMs now = monotonic_ms();
  std::string s =
      fmt::format("{} lines sent, {} resend requests ({} stale, ignored), {} timeout probes",
                  c.lines_sent, c.resends, c.stale_resends_ignored, c.probes);
  if (c.resyncs > 0) s += fmt::format(", {} re-synchronisations", c.resyncs);
  if (reconnects_ > 0) s += fmt::format(", {} reconnections", reconnects_);
  if (meter_) {
    s += fmt::format("; wire {:.0f} % of {} baud, {:.1f} resends/min",
                     meter_->overall_utilisation_pct(now), options_.port_options.baud,
                     meter_->overall_resends_per_min(now));
  }
  return s;
}

}  // namespace rolypoly::printer
