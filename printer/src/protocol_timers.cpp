// Time: the handshake's drain and retries, ok timeouts and probes, temperature polls
// (PROTOCOL.md, "Handshake" and "Keepalives and timeouts").
#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "printer/protocol.h"

namespace rolypoly::printer {

void Protocol::tick(TimeMs now) {
  if (state_ == ProtocolState::kIdle || state_ == ProtocolState::kHalted ||
      state_ == ProtocolState::kFailed) {
    return;
  }
  if (state_ == ProtocolState::kHandshake) {
    tick_handshake(now);
    return;
  }
  tick_error_grace(now);
  if (state_ == ProtocolState::kFailed) return;
  tick_timeout(now);
  if (state_ == ProtocolState::kFailed) return;
  tick_temperature_poll(now);
}

void Protocol::tick_handshake(TimeMs now) {
  if (draining_) {
    if (now - last_rx_ >= config_.connect_quiet_ms ||
        now - drain_start_ >= config_.connect_drain_max_ms) {
      draining_ = false;
      restart_numbering(now);
    }
    return;
  }
  if (now - handshake_sent_ < config_.handshake_retry_ms) return;
  if (handshake_tries_ >= config_.handshake_attempts) {
    fail(ErrorCode::kTimeout,
         fmt::format("no answer to M110 after {} tries; check the port and the baud rate",
                     handshake_tries_));
    return;
  }
  ++handshake_tries_;
  handshake_m115_sent_ = false;
  restart_numbering(now);
}

TimeMs Protocol::ok_limit() const {
  bool long_running = false;
  for (std::size_t i = acked_; i < cursor_; ++i) {
    // A person is awaited (a pause, a filament change): silence is no fault, however long.
    if (history_[i].waits_for_user) return -1;
    long_running |= history_[i].long_running;
  }
  return long_running ? config_.long_ok_timeout_ms : config_.ok_timeout_ms;
}

void Protocol::tick_error_grace(TimeMs now) {
  if (error_last_line_ < 0 || now - error_time_ < config_.error_grace_ms) return;
  // An error that named the firmware's last line and no resend request after it (a firmware
  // that forgets one, or a request garbled on the wire): the firmware wants the next line.
  const long wanted = error_last_line_ + 1;
  error_last_line_ = -1;
  swallow_oks_ = 0;  // an ok that answered the error has come by now
  emit({EventKind::kWarning,
        fmt::format("the printer reported an error after line {} and asked for nothing: "
                    "resending from line {}",
                    wanted - 1, wanted)});
  handle_resend(wanted, now);
  pending_error_ = 0;
  pump(now);
}

void Protocol::tick_timeout(TimeMs now, bool now_due) {
  if (in_flight() == 0) return;
  const TimeMs limit = ok_limit();
  if (limit < 0 || (!now_due && now - last_progress_ < limit)) return;
  if (probes_without_progress_ >= config_.max_probes) {
    const double waited_s = static_cast<double>(limit) * (probes_without_progress_ + 1) / 1000.0;
    if (answered_since_progress_) {
      fail(ErrorCode::kProtocol,
           fmt::format("the printer answers but takes no line: {} probes in {:.0f} s without "
                       "progress",
                       probes_without_progress_, waited_s));
    } else {
      fail(ErrorCode::kTimeout,
           fmt::format("the printer stopped answering: no ok in {:.0f} s, {} probes unanswered",
                       waited_s, probes_without_progress_));
    }
    return;
  }
  ++probes_without_progress_;
  ++counters_.probes;
  last_progress_ = now;
  stale_.clear();  // after this long, no line from before the rewind is still on the way
  recovering_ = false;
  if (resync_.active) {
    // The re-synchronising M110 or M115 (or an answer) was lost: greet again. The lines
    // sent for it so far are counted in host_lines whether or not they were taken, which
    // errs towards resending.
    history_.clear();
    acked_ = cursor_ = high_water_ = 0;
    resync_greet(now);
    emit({EventKind::kProbe, "re-synchronising again", history_.front().number});
    pump(now);
    return;
  }
  if (!config_.asks_resend) {
    // The firmware dropped the line without a word: send it again.
    cursor_ = acked_;
    emit({EventKind::kProbe, "resending unanswered line", history_[cursor_].number});
    send_entry(cursor_, now);
    ++cursor_;
  } else if (cursor_ < history_.size()) {
    emit({EventKind::kProbe, "sending the requested line", history_[cursor_].number});
    send_entry(cursor_, now);
    ++cursor_;
  } else {
    // Marlin silently drops a repeat of its last line: probe with a new numbered M105,
    // whose "ok T:" (or resend request) tells where the firmware is. The timeout is far
    // longer than a round trip, so an earlier M105 still unanswered lost its answer: the
    // next "ok T:" is this probe's, not theirs.
    for (std::size_t i = acked_; i < cursor_; ++i) history_[i].probe = false;
    append_numbered("M105", -1);
    emit({EventKind::kProbe, "M105", history_.back().number});
    send_entry(cursor_, now);
    ++cursor_;
  }
}

bool Protocol::poll_outstanding() const {
  for (const std::string& q : host_queue_) {
    if (q == "M105") return true;
  }
  for (std::size_t i = acked_; i < history_.size(); ++i) {
    if (history_[i].probe && history_[i].job_index < 0) return true;
  }
  return false;
}

void Protocol::tick_temperature_poll(TimeMs now) {
  const bool connected = state_ == ProtocolState::kReady || state_ == ProtocolState::kPrinting ||
                         state_ == ProtocolState::kPaused;
  if (!connected || autoreport_ || config_.temperature_interval_s <= 0 ||
      now < next_temperature_poll_) {
    return;
  }
  next_temperature_poll_ = now + config_.temperature_interval_s * 1000;
  // One poll at a time: during a stall they would pile up and go back to back afterwards.
  if (poll_outstanding()) return;
  host_queue_.push_back("M105");
  pump(now);
}

TimeMs Protocol::next_deadline() const {
  TimeMs deadline = std::numeric_limits<TimeMs>::max();
  if (state_ == ProtocolState::kHandshake) {
    if (draining_) {
      return std::min(last_rx_ + config_.connect_quiet_ms,
                      drain_start_ + config_.connect_drain_max_ms);
    }
    return handshake_sent_ + config_.handshake_retry_ms;
  }
  if (state_ == ProtocolState::kIdle || state_ == ProtocolState::kHalted ||
      state_ == ProtocolState::kFailed) {
    return deadline;
  }
  if (in_flight() > 0) {
    const TimeMs limit = ok_limit();
    if (limit >= 0) deadline = std::min(deadline, last_progress_ + limit);
  }
  if (error_last_line_ >= 0) deadline = std::min(deadline, error_time_ + config_.error_grace_ms);
  if (!autoreport_ && config_.temperature_interval_s > 0) {
    deadline = std::min(deadline, next_temperature_poll_);
  }
  return deadline;
}

}  // namespace rolypoly::printer
