// Resend requests and re-synchronisation (PROTOCOL.md, "Resends").
#include <algorithm>

#include <fmt/format.h>

#include "printer/protocol.h"

namespace rolypoly::printer {
namespace {

constexpr std::int64_t kEpisodeSpan = 1000;  // lines over which resend episodes are counted

}  // namespace

void Protocol::handle_resend(long number, TimeMs now) {
  ++counters_.resends;
  if (resync_.active &&
      (number > next_number_ || history_.empty() || number < history_.front().number)) {
    // Counted by handle_resync_reply; here only when an Error's grace ran out.
    ++counters_.stale_resends_ignored;
    emit({EventKind::kResend, "stale, ignored (re-synchronising)", number});
    return;
  }
  const long front = history_.empty() ? next_number_ : history_.front().number;
  if (number < front) {
    fail(ErrorCode::kProtocol,
         fmt::format("the printer asked for line {}, acknowledged long ago; its numbering is lost",
                     number));
    return;
  }
  if (number > next_number_) {
    // No line of ours carries that number: the firmware's numbering is ahead of the host's
    // (it counted a line it never ran, or lost its count). Every line we send would be
    // refused, so renumber it to ours.
    resync(number, now);
    return;
  }
  // number == next_number_ is valid too: the firmware holds every line we sent and asks for
  // the next one.
  const auto pos = static_cast<std::size_t>(number - front);
  const bool checksum_error = pending_error_ == static_cast<int>(ErrorKind::kChecksum);
  if (number == rewind_number_ && !stale_.empty() && !checksum_error) {
    // Lines sent ahead before we rewound still reach the firmware and each one repeats the
    // request: act on the first, ignore the echoes, or the resends feed themselves.
    stale_.pop_front();
    ++counters_.stale_resends_ignored;
    emit({EventKind::kResend, "stale, ignored", number});
    return;
  }
  // Echoes of a request ("Line Number is not Last Line Number+1") repeat it harmlessly: a
  // resent duplicate is dropped by the firmware. Noise shows as checksum errors: those count
  // in full, echoes a quarter.
  const int weight = pending_error_ == static_cast<int>(ErrorKind::kLineNumber) ? 1 : 4;
  resend_counts_[number] += weight;
  const int count = resend_counts_[number] / 4;
  if (resend_counts_[number] > 4 * config_.max_resends_per_line) {
    fail(ErrorCode::kProtocol,
         fmt::format("the printer asked for line {} {} times; check the cable, the baud rate "
                     "and electrical noise",
                     number, count));
    return;
  }
  rewind_to(pos, number);
  emit({EventKind::kResend, "resending", number});
  count_episode();
}

void Protocol::rewind_to(std::size_t pos, long number) {
  // The lines sent after the requested one was last sent are still on the wire or in the
  // receive buffer: they take buffer space and may each echo the request. A request for a
  // line past the cursor (the firmware took lines sent before an earlier rewind) counts
  // every line sent after it.
  stale_.clear();
  const std::size_t sent_after_end = pos < cursor_ ? cursor_ : high_water_;
  for (std::size_t i = pos + 1; i < sent_after_end && i < history_.size(); ++i) {
    stale_.push_back(history_[i].framed.size());
  }
  recovering_ = true;
  recover_pos_ = pos;
  rewind_number_ = number;
  if (pos < acked_) {
    acked_ = pos;
    job_acked_ = 0;
    for (std::size_t i = 0; i < acked_; ++i) {
      if (history_[i].job_index >= 0) job_acked_ = history_[i].job_index + 1;
    }
  }
  // Backwards: resend from the requested line. Forwards: the firmware holds every line
  // before it, whose oks are still to come; do not send those again.
  cursor_ = pos;
}

void Protocol::count_episode() {
  resend_episodes_.push_back(counters_.lines_sent);
  while (!resend_episodes_.empty() &&
         resend_episodes_.front() < counters_.lines_sent - kEpisodeSpan) {
    resend_episodes_.pop_front();
  }
  if (effective_flow_ == FlowMode::kWindow &&
      static_cast<int>(resend_episodes_.size()) > config_.max_resend_episodes) {
    effective_flow_ = FlowMode::kStopAndWait;
    emit({EventKind::kFlowChanged,
          fmt::format("{} resend requests in {} lines: sending one line at a time",
                      resend_episodes_.size(), kEpisodeSpan)});
  }
}

void Protocol::resync(long asked, TimeMs now) {
  if (state_ == ProtocolState::kHandshake) {
    restart_numbering(now);
    return;
  }
  ++counters_.resyncs;
  const long last_sent = next_number_ - 1;
  if (++resyncs_without_progress_ > config_.max_resyncs) {
    fail(ErrorCode::kProtocol,
         fmt::format("the printer keeps asking for line {}, which was never sent (the last "
                     "sent is {}): its line numbering runs ahead of the host's and {} "
                     "re-synchronisations did not help",
                     asked, last_sent, config_.max_resyncs));
    return;
  }
  emit({EventKind::kResync,
        fmt::format("the printer asked for line {}, never sent (the last sent is {}): "
                    "M110 N{}, M115, then again from the first line it did not take",
                    asked, last_sent, next_number_),
        asked});
  // The lines in flight are, in order, some the firmware took before its count jumped (their
  // oks are still to come) and the rest, each refused with a request like this one. Which is
  // which shows once the firmware has answered everything sent before our M115: count the
  // requests and the oks until M115's report and its ok (finish_resync).
  resync_ = {};
  resync_.active = true;
  resync_.old.assign(history_.begin() + static_cast<std::ptrdiff_t>(acked_), history_.end());
  resync_.old_in_flight = in_flight();
  resync_.refusals = 1;
  history_.clear();
  acked_ = cursor_ = high_water_ = 0;
  stale_.clear();
  recovering_ = false;
  rewind_number_ = -1;
  resend_counts_.clear();
  error_last_line_ = -1;
  capture_lines_.clear();
  resync_greet(now);
}

void Protocol::resync_greet(TimeMs now) {
  // A number above every one ever sent: a stale line still on its way cannot match it.
  append_numbered(fmt::format("M110 N{}", next_number_), -1);
  append_numbered("M115", -1);
  resync_.host_lines += 2;
  resync_.report_seen = false;
  last_progress_ = now;
}

bool Protocol::handle_resync_reply(const Reply& r, TimeMs now) {
  const bool ahead =
      r.number > next_number_ || history_.empty() || r.number < history_.front().number;
  switch (r.kind) {
    case ReplyKind::kError:
      if (r.error == ErrorKind::kOther) return false;
      last_progress_ = now;
      error_last_line_ = -1;  // no grace: the Resend, or the count, covers it
      swallow_oks_ = config_.resend_sends_ok ? 1 : 0;
      pending_error_ = static_cast<int>(r.error);
      if (r.error == ErrorKind::kChecksum) {
        // Marlin checks an old line's number before its checksum, and M110's checksum only:
        // a checksum error is one of ours. If it asks for a line never sent, our M110 was
        // refused, and everything refused after it is ours too: the count of old lines is
        // complete. (Its Resend says which; see below.)
        resync_.error_open = false;
        return true;
      }
      if (resync_.counting) ++resync_.refusals;
      resync_.error_open = true;
      return true;
    case ReplyKind::kResend:
      if (!ahead) {
        // Ours: M115 corrupted after M110 was taken. Resent as any line.
        resync_.error_open = false;
        return false;
      }
      last_progress_ = now;
      swallow_oks_ = config_.resend_sends_ok ? 1 : 0;
      ++counters_.resends;
      ++counters_.stale_resends_ignored;
      if (pending_error_ == static_cast<int>(ErrorKind::kChecksum)) {
        if (resync_.counting) {
          resync_.counting = false;
          // Our M110 and what followed it were refused: they make no ok. Greet again.
          history_.clear();
          acked_ = cursor_ = high_water_ = 0;
          resync_.host_lines -= 2;
          resync_greet(now);
          emit({EventKind::kResend, "our M110 was refused: re-synchronising again", r.number});
        }
      } else if (resync_.counting && !resync_.error_open) {
        ++resync_.refusals;  // its Error line was garbled
      }
      resync_.error_open = false;
      pending_error_ = 0;
      emit({EventKind::kResend, "stale, ignored (re-synchronising)", r.number});
      return true;
    case ReplyKind::kUnknown:
      // A garbled line: an ok with a byte changed is still an ok; a garbled Resend leaves the
      // ok after it to be swallowed.
      ++counters_.unknown_lines;
      if (r.text.size() > 3) return true;
      [[fallthrough]];
    case ReplyKind::kOk:
      ++counters_.oks;
      last_progress_ = now;
      if (r.temperatures.any()) temperatures_ = r.temperatures;
      if (swallow_oks_ > 0 && !r.temperatures.any()) {
        --swallow_oks_;
        return true;
      }
      swallow_oks_ = 0;
      ++resync_.oks;
      if (r.text.find("FIRMWARE_NAME:") != std::string_view::npos) resync_.report_seen = true;
      if (resync_.report_seen) finish_resync(now);
      return true;
    case ReplyKind::kFirmware:
      resync_.report_seen = true;  // the re-synchronising M115: its ok comes next
      return true;
    case ReplyKind::kCapability:
      return true;
    default:
      return false;
  }
}

void Protocol::finish_resync(TimeMs now) {
  // Two counts of the lines taken, both exact when nothing else went wrong. A lost ok makes
  // the second too small; a line lost whole (a receive buffer overflowing) makes no request
  // and the first too large. The smaller errs towards resending a line the firmware ran
  // rather than skipping one it did not.
  const auto in_flight_old = static_cast<long>(resync_.old_in_flight);
  const long by_refusals = in_flight_old - resync_.refusals;
  const long by_oks = resync_.oks - resync_.host_lines;
  const auto taken =
      static_cast<std::size_t>(std::clamp(std::min(by_refusals, by_oks), 0L, in_flight_old));
  std::vector<Sent> old = std::move(resync_.old);
  resync_ = {};
  history_.clear();
  acked_ = cursor_ = high_water_ = 0;
  if (firmware_.advanced_ok) buffer_free_ = 0;  // its B is stale: the next ok tells
  for (std::size_t i = 0; i < taken; ++i) {
    if (old[i].job_index >= 0) {
      resyncs_without_progress_ = 0;
      probes_without_progress_ = 0;
      job_acked_ = std::max(job_acked_, old[i].job_index + 1);
      emit({EventKind::kLineAcked, {}, old[i].number, old[i].job_index});
    }
  }
  emit({EventKind::kMessage,
        fmt::format("re-synchronised: the printer took {} of the {} lines in flight{}", taken,
                    in_flight_old,
                    by_oks == by_refusals
                        ? std::string()
                        : fmt::format(" (the counts disagree: {} by its requests, {} by its "
                                      "oks; the smaller is taken)",
                                      by_refusals, by_oks))});
  for (std::size_t i = taken; i < old.size(); ++i) {
    const Sent& s = old[i];
    if (s.renumbers || (s.probe && s.job_index < 0)) continue;  // a new probe goes if needed
    if (s.job_index >= 0 && state_ == ProtocolState::kCancelling) continue;
    append_numbered(s.command, s.job_index, s.capture);
  }
  last_progress_ = now;
  pump(now);
}

}  // namespace rolypoly::printer
