#include "printer/streamer.h"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>

namespace rolypoly::printer {

TimeMs monotonic_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

ConversationLog::~ConversationLog() {
  if (file_) std::fclose(file_);
}

Status ConversationLog::open(const std::string& path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) return make_error(ErrorCode::kIo, fmt::format("cannot write the log {}", path));
  start_ = monotonic_ms();
  return ok_status();
}

void ConversationLog::write_lines(char direction, std::string& partial, std::string_view bytes,
                                  TimeMs now) {
  if (!file_) return;
  for (char c : bytes) {
    if (c == '\n') {
      fmt::print(file_, "{} {}    # {} ms\n", direction, partial, now - start_);
      partial.clear();
    } else if (c != '\r') {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7f) {
        partial += fmt::format("\\x{:02x}", u);
      } else {
        partial.push_back(c);
      }
    }
  }
  std::fflush(file_);
}

void ConversationLog::sent(std::string_view bytes, TimeMs now) {
  write_lines('>', sent_partial_, bytes, now);
}
void ConversationLog::received(std::string_view bytes, TimeMs now) {
  write_lines('<', received_partial_, bytes, now);
}
void ConversationLog::note(std::string_view text, TimeMs now) {
  if (!file_) return;
  fmt::print(file_, "# {} ({} ms)\n", text, now - start_);
  std::fflush(file_);
}

Status Streamer::flush() {
  std::string out = protocol_.take_output();
  if (out.empty()) return ok_status();
  if (log_) log_->sent(out, monotonic_ms());
  Status s = port_.write(out);
  if (!s.ok()) protocol_.disconnected(s.error().message);
  return s;
}

Status Streamer::step(int max_wait_ms, const std::function<void(const Event&)>& on_event) {
  Status s = flush();
  TimeMs now = monotonic_ms();
  if (s.ok()) {
    const TimeMs deadline = protocol_.next_deadline();
    const TimeMs wait = std::clamp<TimeMs>(deadline - now, 0, max_wait_ms);
    char buf[4096];
    auto got = port_.read(buf, sizeof buf, static_cast<int>(wait));
    now = monotonic_ms();
    if (!got.ok()) {
      s = got.error();
      protocol_.disconnected(s.error().message);
    } else if (*got > 0) {
      const std::string_view bytes(buf, *got);
      if (log_) log_->received(bytes, now);
      protocol_.receive(bytes, now);
    }
    protocol_.tick(now);
    if (s.ok()) s = flush();
  }
  for (const Event& e : protocol_.take_events()) {
    if (log_ && e.kind != EventKind::kLineAcked && e.kind != EventKind::kTemperature) {
      log_->note(fmt::format("{}: {} {}", to_string(e.kind), e.text, e.number), now);
    }
    if (on_event) on_event(e);
  }
  return s;
}

Status Streamer::handshake(TimeMs timeout_ms, const std::function<void(const Event&)>& on_event) {
  protocol_.connect(monotonic_ms());
  const TimeMs end = monotonic_ms() + timeout_ms;
  while (protocol_.state() == ProtocolState::kHandshake) {
    Status s = step(50, on_event);
    if (!s.ok()) return s;
    if (monotonic_ms() > end) {
      return make_error(ErrorCode::kTimeout,
                        "the printer did not answer the handshake (M110, M115)");
    }
  }
  if (protocol_.state() != ProtocolState::kReady) return protocol_.failure();
  return ok_status();
}

Status Streamer::run_job(std::vector<std::string> commands,
                         const std::function<void(const Event&)>& on_event,
                         const std::function<void()>& poll) {
  Status s = protocol_.start_job(std::move(commands), monotonic_ms());
  if (!s.ok()) return s;
  bool finished = false;
  Status result = ok_status();
  auto handler = [&](const Event& e) {
    if (on_event) on_event(e);
    switch (e.kind) {
      case EventKind::kJobDone:
        finished = true;
        break;
      case EventKind::kCancelled:
      case EventKind::kReset:
      case EventKind::kFailed:
      case EventKind::kEmergencyStop:
        finished = true;
        result = protocol_.failure();
        break;
      default:
        break;
    }
  };
  while (!finished) {
    Status st = step(20, handler);
    if (!st.ok()) return protocol_.failure().ok() ? st : protocol_.failure();
    if (poll) poll();
  }
  // Let an emergency stop's bytes leave.
  Status f = flush();
  (void)f;
  return result;
}

}  // namespace rolypoly::printer
