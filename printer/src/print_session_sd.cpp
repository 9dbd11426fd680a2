// The session's SD card side: upload with M28/M29 verified by M20, and printing a file of the
// card with M23/M24, progress from M27 (print_session.h).
#include <fmt/format.h>

#include "printer/print_session.h"
#include "printer/sd_card.h"

namespace rolypoly::printer {
namespace {

constexpr TimeMs kSdStatusEveryMs = 2000;

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) {
    if (l == "ok") continue;
    if (!out.empty()) out += "; ";
    out += l;
  }
  return out.empty() ? "nothing" : out;
}

}  // namespace

PrintSession PrintSession::for_sd_card(PrintOptions options) {
  PrintSession s(Job{}, std::move(options));
  s.sd_mode_ = true;
  return s;
}

Status PrintSession::run_until(const SessionHooks& hooks,
                               const std::function<bool(const Event&)>& done,
                               const std::function<bool()>& tick) {
  bool finished = false;
  Status result = ok_status();
  auto handler = [&](const Event& e) {
    on_event(e, hooks);
    if (done(e)) finished = true;
    switch (e.kind) {
      case EventKind::kCancelled:
      case EventKind::kReset:
      case EventKind::kFailed:
      case EventKind::kEmergencyStop:
        finished = true;
        result = protocol_->failure();
        break;
      default:
        break;
    }
  };
  while (!finished) {
    Status st = streamer_->step(20, handler);
    if (!st.ok() && !finished) return protocol_->failure().ok() ? st : protocol_->failure();
    const TimeMs now = monotonic_ms();
    const auto& c = protocol_->counters();
    if (meter_) meter_->sample(now, c.bytes_sent, c.resends - c.stale_resends_ignored);
    if (hooks.poll) hooks.poll();
    if (tick && tick()) finished = true;
  }
  return result;
}

Result<std::vector<std::string>> PrintSession::ask(const std::string& command,
                                                   const SessionHooks& hooks) {
  std::vector<std::string> answer;
  protocol_->query(command, monotonic_ms());
  Status s = run_until(hooks, [&](const Event& e) {
    if (e.kind != EventKind::kQueryDone || e.text != command) return false;
    answer = e.lines;
    return true;
  });
  if (!s.ok()) return s.error();
  return answer;
}

Status PrintSession::upload_to_sd(const std::string& name, const SessionHooks& hooks) {
  started_ = monotonic_ms();
  if (!meter_) meter_ = std::make_unique<ThroughputMeter>(options_.port_options.baud, started_);
  // While the firmware writes the file, every line the host sends goes into it: no polls.
  options_.protocol.temperature_interval_s = 0;
  if (!protocol_) {
    if (Status s = connect(hooks); !s.ok()) return s;
  }
  auto opened = ask("M28 " + name, hooks);
  if (!opened.ok()) return opened.error();
  bool writing = false;
  for (const std::string& l : *opened) writing |= l.find("Writing to file") != std::string::npos;
  if (!writing) {
    return make_error(
        ErrorCode::kProtocol,
        fmt::format("the printer did not open {} for writing: it said {}", name, joined(*opened)),
        options_.port.path);
  }
  std::vector<std::string> commands = original_.commands;
  commands.push_back("M29");
  if (Status s = protocol_->start_job(std::move(commands), monotonic_ms(), false); !s.ok()) {
    return s;
  }
  if (hooks.info) {
    hooks.info(fmt::format("writing {} lines to {} on the printer's card",
                           original_.commands.size(), name));
  }
  Status sent = run_until(hooks, [](const Event& e) { return e.kind == EventKind::kJobDone; });
  if (!sent.ok()) return sent;
  auto listing = ask("M20", hooks);
  if (!listing.ok()) return listing.error();
  const auto entry = find_file(parse_file_list(*listing), name);
  const UploadSizes expected = upload_sizes(original_.commands);
  if (!entry) {
    return make_error(ErrorCode::kProtocol,
                      fmt::format("after the upload the printer's card does not list {} (M20 "
                                  "said: {}); upload it again",
                                  name, joined(*listing)),
                      options_.port.path);
  }
  if (entry->size_bytes != expected.crlf && entry->size_bytes != expected.lf) {
    return make_error(
        ErrorCode::kProtocol,
        fmt::format("the printer's copy of {} has {} bytes, the {} lines sent make "
                    "{} (or {} with LF line ends): the copy is incomplete or "
                    "garbled; upload it again",
                    name, entry->size_bytes, original_.commands.size(), expected.crlf, expected.lf),
        options_.port.path);
  }
  if (hooks.info) {
    hooks.info(fmt::format("{} is on the printer's card: {} bytes, {} lines, as sent (M20)", name,
                           entry->size_bytes, original_.commands.size()));
  }
  return ok_status();
}

Status PrintSession::print_from_sd(const std::string& name, const SessionHooks& hooks) {
  sd_mode_ = true;
  started_ = monotonic_ms();
  if (!meter_) meter_ = std::make_unique<ThroughputMeter>(options_.port_options.baud, started_);
  if (!protocol_) {
    if (Status s = connect(hooks); !s.ok()) return s;
  }
  auto opened = ask("M23 " + name, hooks);
  if (!opened.ok()) return opened.error();
  std::optional<std::int64_t> size;
  for (const std::string& l : *opened) {
    if (auto n = parse_file_opened(l)) size = n;
  }
  if (!size) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("the printer's card has no file {} (M23 said: {}); `rolypoly "
                                  "print FILE --to-sd {}` puts it there",
                                  name, joined(*opened), name),
                      options_.port.path);
  }
  sd_total_ = *size;
  sd_done_ = 0;
  if (hooks.info)
    hooks.info(fmt::format("printing {} ({} bytes) from the printer's card", name, *size));
  protocol_->send_command("M24", monotonic_ms());
  bool done = false, started = false, cancel_sent = false, cancelled = false;
  TimeMs next_status = monotonic_ms() + kSdStatusEveryMs;
  auto on = [&](const Event& e) {
    if (e.kind == EventKind::kMessage && e.text.find("Done printing file") != std::string::npos) {
      sd_done_ = sd_total_;
      done = true;
    }
    if (e.kind != EventKind::kQueryDone || e.text != "M27") return done;
    if (cancel_sent) {
      cancelled = true;  // everything sent before this query is acknowledged
      return true;
    }
    for (const std::string& l : e.lines) {
      auto st = parse_sd_status(l);
      if (!st) continue;
      if (st->printing) {
        started = true;
        sd_done_ = st->done_bytes;
        if (st->total_bytes > 0) sd_total_ = st->total_bytes;
      } else if (started) {
        done = true;  // it finished between two reports
        sd_done_ = sd_total_;
      }
    }
    return done;
  };
  auto tick = [&] {
    const TimeMs now = monotonic_ms();
    if (cancel_requested_ && !cancel_sent) {
      // cancel() sent M524 and the safe-state commands; a last query tells when they are done.
      cancel_sent = true;
      protocol_->query("M27", now);
    } else if (!cancel_sent && now >= next_status) {
      next_status = now + kSdStatusEveryMs;
      protocol_->query("M27", now);
    }
    return false;
  };
  Status s = run_until(hooks, on, tick);
  if (!s.ok()) return s;
  if (cancelled) {
    return make_error(ErrorCode::kCancelled,
                      "the print from the card was cancelled (M524); heaters and motors are off");
  }
  return ok_status();
}

}  // namespace rolypoly::printer
