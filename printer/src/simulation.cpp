// The virtual-time harness (simulation.h).
#include "printer/simulation.h"

#include <algorithm>
#include <deque>

#include <fmt/format.h>

namespace rolypoly::printer {

std::vector<std::string> synthetic_job(int lines, unsigned seed) {
  std::vector<std::string> job;
  double e = 0;
  for (int i = 0; i < lines; ++i) {
    e += 0.01 * ((seed + i) % 7 + 1);
    if (i % 97 == 0) {
      job.push_back(fmt::format("M104 S{}", 200 + i % 10));
    } else if (i % 131 == 0) {
      job.push_back("M105");  // a job line that is also a probe: its ok acknowledges all before
    } else {
      job.push_back(fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f}", 50 + (i * 7 % 100) * 0.5,
                                50 + (i * 13 % 100) * 0.5, e));
    }
  }
  return job;
}

SimResult simulate(const EmulatorConfig& ec, const ProtocolConfig& pc,
                   const std::vector<std::string>& job, double bytes_per_ms, TimeMs limit_ms,
                   std::string* trace) {
  MarlinModel printer(ec);
  Protocol host(pc);
  std::deque<char> to_printer, to_host;
  SimResult r;
  double credit_in = 0, credit_out = 0;
  bool started = false;
  TimeMs grace_end = -1, started_at = 0;
  host.connect(0);
  for (TimeMs t = 0; t < limit_ms; ++t) {
    {
      const std::string out = host.take_output();
      if (trace && !out.empty()) *trace += fmt::format("@{} > {}", t, out);
      for (char c : out) to_printer.push_back(c);
    }
    credit_in = std::min(credit_in + bytes_per_ms, 4096.0);
    std::string chunk;
    while (!to_printer.empty() && credit_in >= 1) {
      chunk.push_back(to_printer.front());
      to_printer.pop_front();
      credit_in -= 1;
    }
    if (to_printer.empty()) credit_in = std::min(credit_in, 1.0);
    const long overflow_before = printer.counts().rx_overflow_bytes;
    printer.receive(chunk, static_cast<double>(t));
    if (trace && printer.counts().rx_overflow_bytes != overflow_before) {
      *trace += fmt::format("@{} !! overflow {}\n", t,
                            printer.counts().rx_overflow_bytes - overflow_before);
    }
    printer.step(static_cast<double>(t));
    for (char c : printer.take_output(static_cast<double>(t))) to_host.push_back(c);
    credit_out = std::min(credit_out + bytes_per_ms, 4096.0);
    std::string back;
    while (!to_host.empty() && credit_out >= 1) {
      back.push_back(to_host.front());
      to_host.pop_front();
      credit_out -= 1;
    }
    if (to_host.empty()) credit_out = std::min(credit_out, 1.0);
    if (!back.empty()) host.receive(back, t);
    if (trace && !back.empty()) *trace += fmt::format("@{} < {}\n", t, back);
    host.tick(t);
    for (const Event& e : host.take_events()) {
      if (trace && e.kind != EventKind::kLineAcked)
        *trace += fmt::format("@{} ? {} {} {}\n", t, to_string(e.kind), e.text, e.number);
      if (e.kind == EventKind::kJobDone) {
        r.done = true;
        r.elapsed_ms = t - started_at;
      }
      if (e.kind == EventKind::kFailed || e.kind == EventKind::kReset) r.failure = e.text;
    }
    if (!started && host.state() == ProtocolState::kReady) {
      started = true;
      started_at = t;
      Status s = host.start_job(job, t);
      if (!s.ok()) r.failure = s.error().message;
    }
    if (!r.failure.empty()) break;
    if (r.done && grace_end < 0) grace_end = t + 10000;  // let the queue run out
    if (grace_end >= 0 && t >= grace_end) break;
  }
  if (!r.done && r.failure.empty()) {
    r.failure = fmt::format("stalled: state {}, {} of {} acknowledged", to_string(host.state()),
                            host.job_acked(), job.size());
  }
  for (const auto& c : printer.executed()) {
    if (c.rfind("M110", 0) == 0 || c == "M115" || c.rfind("M155", 0) == 0) continue;
    r.executed.push_back(c);
  }
  r.counts = printer.counts();
  r.host = host.counters();
  return r;
}

namespace {

// Why executed command i is not job line j.
std::string mismatch(const std::vector<std::string>& executed, std::size_t i,
                     const std::vector<std::string>& job, std::size_t j) {
  return fmt::format("executed command {} '{}' where the job has '{}' (job line {})", i,
                     executed[i], j < job.size() ? job[j] : "(end)", j);
}

// The end of a comparison that matched job lines up to j: all of them, or why not.
bool ran_whole_job(std::size_t j, const std::vector<std::string>& job, std::string& why) {
  if (j == job.size()) return true;
  why = fmt::format("only {} of {} job lines executed", j, job.size());
  return false;
}

}  // namespace

// Host M105s (polls, probes) are not job lines; job M105s are. Remove host ones by
// matching the job in order.
bool executes_exactly(const std::vector<std::string>& executed, const std::vector<std::string>& job,
                      std::string& why) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    if (j < job.size() && executed[i] == job[j]) {
      ++j;
    } else if (executed[i] != "M105") {
      why = mismatch(executed, i, job, j);
      return false;
    }
  }
  return ran_whole_job(j, job, why);
}

bool executes_in_order(const std::vector<std::string>& executed,
                       const std::vector<std::string>& job, long& reruns, std::string& why) {
  constexpr std::size_t kLookBack = 64;  // a window's worth, and more
  reruns = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    if (j < job.size() && executed[i] == job[j]) {
      ++j;
      continue;
    }
    if (executed[i] == "M105") continue;  // a host poll or probe
    // A stretch run again: the job a little earlier, from this command on (two commands
    // must agree: M104 S205 alone could be any of several).
    auto agrees_from = [&](std::size_t k) {
      for (std::size_t n = 0; n < 2 && i + n < executed.size() && k + n < job.size(); ++n) {
        if (executed[i + n] != job[k + n]) return false;
      }
      return true;
    };
    std::size_t k = j;
    while (k > 0 && j - k < kLookBack && !agrees_from(k - 1)) --k;
    if (k > 0 && agrees_from(k - 1)) {
      reruns += static_cast<long>(j - (k - 1));
      j = k;
      continue;
    }
    why = mismatch(executed, i, job, j);
    return false;
  }
  return ran_whole_job(j, job, why);
}

}  // namespace rolypoly::printer
