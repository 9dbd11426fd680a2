#pragma once
// Live figures of the serial line a user can read: wire utilisation (bits the host sent over
// what the baud rate carries) in the last seconds, resend requests per minute, and a warning
// when that rate climbs — a failing cable, a loose connector, a motor's noise on the line.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "printer/protocol.h"

namespace rolypoly::printer {

class ThroughputMeter {
 public:
  ThroughputMeter(int baud, TimeMs start);
  // The engine's cumulative counters at `now` (call often; samples are kept every 250 ms).
  void sample(TimeMs now, std::int64_t bytes_sent, std::int64_t resend_requests);

  // Over the last `window_ms` (5 s), in percent of the wire.
  double utilisation_pct(TimeMs now) const;
  // Resend requests in the last minute (or the rate so far, in the first minute).
  double resends_per_min(TimeMs now) const;
  // Since the start.
  double overall_utilisation_pct(TimeMs now) const;
  double overall_resends_per_min(TimeMs now) const;

  // A warning, at most once in five minutes, when the last minute brought at least
  // warn_per_min resend requests and three times the rate of the five minutes before it.
  std::optional<std::string> climb_warning(TimeMs now);

  static constexpr TimeMs kWindowMs = 5000;
  static constexpr double kWarnPerMin = 10;

 private:
  struct Sample {
    TimeMs t;
    std::int64_t bytes, resends;
  };
  // The last sample at or before t (the first one when t is earlier).
  const Sample& at(TimeMs t) const;

  int baud_;
  TimeMs start_;
  std::deque<Sample> samples_;
  Sample latest_;
  TimeMs last_warning_ = -1;
};

}  // namespace rolypoly::printer
