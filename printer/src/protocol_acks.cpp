// Acknowledgements: which line each ok answers (PROTOCOL.md, "Acknowledgements").
#include <algorithm>

#include <fmt/format.h>

#include "printer/protocol.h"

namespace rolypoly::printer {

void Protocol::handle_ok(const Reply& reply, TimeMs now) {
  ++counters_.oks;
  // Klipper answers M115 on its ok line: "ok FIRMWARE_NAME:Klipper FIRMWARE_VERSION:...".
  const std::size_t fw = reply.text.find("FIRMWARE_NAME:");
  if (fw != std::string_view::npos) {
    std::string_view name = reply.text.substr(fw + 14);
    name = name.substr(0, std::min(name.find(" FIRMWARE_VERSION"), name.find(" SOURCE_CODE_URL")));
    firmware_.name = std::string(name);
    apply_firmware_defaults();
  }
  last_progress_ = now;
  if (in_flight() > 0 && history_[acked_].capture) capture_lines_.emplace_back(reply.text);
  const bool with_temperatures = reply.temperatures.any();
  if (with_temperatures) {
    temperatures_ = reply.temperatures;
    Event e{EventKind::kTemperature, std::string(reply.text)};
    e.temperatures = reply.temperatures;
    emit(std::move(e));
  }
  // ADVANCED_OK's N is the last line the firmware took, in order: it holds every line up to
  // N, even ones we rewound over after a stale request. Do not send those again.
  auto ack_number = [&](long n) {
    if (history_.empty() || n < history_.front().number) return;
    const auto pos = static_cast<std::size_t>(n - history_.front().number);
    if (pos >= history_.size()) return;
    if (pos + 1 > cursor_) cursor_ = pos + 1;
    if (pos + 1 > acked_) ack_through(pos + 1, now);
  };
  if (reply.number >= 0) {
    firmware_.advanced_ok = true;
    if (reply.buffer_free >= 0) buffer_free_ = reply.buffer_free;
  }
  if (swallow_oks_ > 0 && !with_temperatures) {
    // This ok answers the error before it, not a command; its N still says where the
    // firmware is.
    --swallow_oks_;
    if (reply.number >= 0) ack_number(reply.number);
    return;
  }
  swallow_oks_ = 0;
  if (reply.number >= 0) {
    ack_number(reply.number);
    return;
  }
  // An ok without B (the answer of M105) leaves the last B stale: until the next one, assume
  // the queue full and let only the receive buffer take lines.
  if (firmware_.advanced_ok) buffer_free_ = 0;
  if (with_temperatures) {
    for (std::size_t i = acked_; i < cursor_; ++i) {
      if (history_[i].probe) {
        // M105 answers on its own ok line, and lines run in order: all before it are done.
        ack_through(i + 1, now);
        return;
      }
    }
  }
  if (in_flight() > 0) ack_through(acked_ + 1, now);
}

void Protocol::ack_through(std::size_t end, TimeMs now) {
  end = std::min(end, cursor_);
  for (std::size_t i = acked_; i < end; ++i) {
    const Sent& s = history_[i];
    if (rewind_number_ >= 0 && s.number >= rewind_number_) {
      stale_.clear();
      recovering_ = false;
    }
    if (!s.probe && !s.renumbers) {
      // A line the printer took: whatever recovery was going on got somewhere.
      probes_without_progress_ = 0;
      answered_since_progress_ = false;
    }
    if (s.job_index >= 0) {
      resyncs_without_progress_ = 0;
      job_acked_ = std::max(job_acked_, s.job_index + 1);
      emit({EventKind::kLineAcked, {}, s.number, s.job_index});
    }
    if (s.capture) {
      Event e{EventKind::kQueryDone, s.command, s.number};
      e.lines = std::move(capture_lines_);
      capture_lines_.clear();
      emit(std::move(e));
    }
    if (state_ == ProtocolState::kHandshake) finish_handshake_step(s, now);
  }
  acked_ = std::max(acked_, end);
}

void Protocol::finish_handshake_step(const Sent& s, TimeMs now) {
  if (s.command == "M110 N0" && !handshake_m115_sent_) {
    handshake_m115_sent_ = true;
    append_numbered("M115", -1);
  } else if (s.command == "M115") {
    state_ = ProtocolState::kReady;
    autoreport_ = firmware_.has("AUTOREPORT_TEMP") && config_.temperature_interval_s > 0;
    if (autoreport_) host_queue_.push_back(fmt::format("M155 S{}", config_.temperature_interval_s));
    next_temperature_poll_ = now + config_.temperature_interval_s * 1000;
    emit({EventKind::kConnected, firmware_.name});
  }
}

}  // namespace rolypoly::printer
