#include "printer/throughput.h"

#include <algorithm>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

constexpr TimeMs kSampleEveryMs = 250;
constexpr TimeMs kKeepMs = 6 * 60 * 1000;  // the last minute and the five before it
constexpr TimeMs kMinuteMs = 60 * 1000;
constexpr TimeMs kWarnAgainMs = 5 * 60 * 1000;
constexpr double kBitsPerByte = 10;  // 8N1: a start bit, eight data bits, a stop bit

}  // namespace

ThroughputMeter::ThroughputMeter(int baud, TimeMs start)
    : baud_(std::max(1, baud)), start_(start), latest_{start, 0, 0} {
  samples_.push_back(latest_);
}

void ThroughputMeter::sample(TimeMs now, std::int64_t bytes_sent, std::int64_t resend_requests) {
  latest_ = {now, bytes_sent, resend_requests};
  if (now - samples_.back().t >= kSampleEveryMs) samples_.push_back(latest_);
  while (samples_.size() > 2 && now - samples_[1].t > kKeepMs) samples_.pop_front();
}

const ThroughputMeter::Sample& ThroughputMeter::at(TimeMs t) const {
  const Sample* best = &samples_.front();
  for (const Sample& s : samples_) {
    if (s.t > t) break;
    best = &s;
  }
  return *best;
}

double ThroughputMeter::utilisation_pct(TimeMs now) const {
  const Sample& then = at(now - kWindowMs);
  const double seconds = static_cast<double>(latest_.t - then.t) / 1000.0;
  if (seconds <= 0) return 0;
  return 100.0 * static_cast<double>(latest_.bytes - then.bytes) * kBitsPerByte / (baud_ * seconds);
}

double ThroughputMeter::resends_per_min(TimeMs now) const {
  return static_cast<double>(latest_.resends - at(now - kMinuteMs).resends);
}

double ThroughputMeter::overall_utilisation_pct(TimeMs now) const {
  const double seconds = static_cast<double>(now - start_) / 1000.0;
  if (seconds <= 0) return 0;
  return 100.0 * static_cast<double>(latest_.bytes) * kBitsPerByte / (baud_ * seconds);
}

double ThroughputMeter::overall_resends_per_min(TimeMs now) const {
  const double minutes = static_cast<double>(now - start_) / 60000.0;
  if (minutes <= 0) return 0;
  return static_cast<double>(latest_.resends) / minutes;
}

std::optional<std::string> ThroughputMeter::climb_warning(TimeMs now) {
  if (last_warning_ >= 0 && now - last_warning_ < kWarnAgainMs) return std::nullopt;
  const Sample& minute_ago = at(now - kMinuteMs);
  const std::int64_t last_minute = latest_.resends - minute_ago.resends;
  if (static_cast<double>(last_minute) < kWarnPerMin) return std::nullopt;
  const Sample& before = at(now - kMinuteMs - 5 * kMinuteMs);
  const double before_minutes = static_cast<double>(minute_ago.t - before.t) / 60000.0;
  const double before_rate =
      before_minutes > 0.5
          ? static_cast<double>(minute_ago.resends - before.resends) / before_minutes
          : 0.0;
  if (static_cast<double>(last_minute) < 3 * before_rate) return std::nullopt;
  last_warning_ = now;
  return fmt::format(
      "resend requests are climbing: {} in the last minute ({:.1f}/min before); a failing or "
      "long USB cable, a loose connector or electrical noise (motor wires alongside) is the "
      "usual cause",
      last_minute, before_rate);
}

}  // namespace rolypoly::printer
