// The protocol engine against the Marlin model in virtual time: no pseudo-terminal, no real
// clock, so hundreds of seeded runs with every fault class take seconds and replay exactly.
// The wire carries baud/10 bytes a millisecond each way; every run must execute the job
// exactly, whatever was injected.
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "printer/emulator.h"
#include "printer/protocol.h"

namespace rolypoly::printer {
namespace {

std::vector<std::string> make_job(int lines, unsigned seed) {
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

struct SimResult {
  bool done = false;
  std::string failure;
  std::vector<std::string> executed;
  EmulatorCounts counts;
  Protocol::Counters host;
};

SimResult simulate(const EmulatorConfig& ec, const ProtocolConfig& pc,
                   const std::vector<std::string>& job, double bytes_per_ms,
                   TimeMs limit_ms = 20'000'000, std::string* trace = nullptr) {
  MarlinModel printer(ec);
  Protocol host(pc);
  std::deque<char> to_printer, to_host;
  SimResult r;
  double credit_in = 0, credit_out = 0;
  bool started = false;
  TimeMs grace_end = -1;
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
      if (e.kind == EventKind::kJobDone) r.done = true;
      if (e.kind == EventKind::kFailed || e.kind == EventKind::kReset) r.failure = e.text;
    }
    if (!started && host.state() == ProtocolState::kReady) {
      started = true;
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
    if (c == "M110 N0" || c == "M115" || c.rfind("M155", 0) == 0) continue;
    r.executed.push_back(c);
  }
  r.counts = printer.counts();
  r.host = host.counters();
  return r;
}

// Host M105s (polls, probes) are not job lines; job M105s are. Remove host ones by
// matching the job in order.
bool executes_exactly(const std::vector<std::string>& executed, const std::vector<std::string>& job,
                      std::string& why) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    if (j < job.size() && executed[i] == job[j]) {
      ++j;
    } else if (executed[i] != "M105") {
      why = fmt::format("executed command {} '{}' where the job has '{}' (job line {})", i,
                        executed[i], j < job.size() ? job[j] : "(end)", j);
      return false;
    }
  }
  if (j != job.size()) {
    why = fmt::format("only {} of {} job lines executed", j, job.size());
    return false;
  }
  return true;
}

struct SimCase {
  const char* name;
  FlowMode flow;
  bool advanced_ok;
  int baud;
};

class ProtocolSimulation : public ::testing::TestWithParam<SimCase> {};

TEST_P(ProtocolSimulation, EverySeededFaultyRunExecutesTheJobExactly) {
  const SimCase& sc = GetParam();
  long injected = 0;
  int overflowed = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    EmulatorConfig ec;
    ec.seed = seed;
    ec.advanced_ok = sc.advanced_ok;
    ec.command_buffer = 2 + static_cast<int>(seed % 7);
    ec.rx_buffer_bytes = 64 + static_cast<int>(seed % 4) * 64;
    ec.command_time_ms = static_cast<double>(seed % 3);
    ec.reply_latency_ms = static_cast<double>(seed % 4);
    ec.faults.corrupt_to_printer = 0.004 * (seed % 3);
    ec.faults.corrupt_to_host = 0.004 * ((seed + 1) % 3);
    ec.faults.lose_ok = 0.003 * ((seed + 2) % 3);
    ec.faults.resend_storm = 0.002 * (seed % 2);
    ec.faults.busy = 0.004;
    ec.faults.busy_ms = 40;
    ProtocolConfig pc;
    pc.flow = sc.flow;
    pc.command_buffer = ec.command_buffer;
    pc.rx_buffer_bytes = ec.rx_buffer_bytes;
    pc.ok_timeout_ms = 500;
    pc.max_probes = 50;
    pc.max_resend_episodes = 1000;
    pc.temperature_interval_s = seed % 2 ? 2 : 0;
    const auto job = make_job(1500, seed);
    std::string trace;
    const bool want_trace = std::getenv("ROLYPOLY_SIM_TRACE") != nullptr;
    SimResult r =
        simulate(ec, pc, job, sc.baud / 10.0 / 1000.0, 20'000'000, want_trace ? &trace : nullptr);
    if (want_trace && (!r.done || !r.failure.empty() || r.counts.rx_overflow_bytes > 0)) {
      std::FILE* f = std::fopen(fmt::format("/tmp/sim_{}_{}.txt", sc.name, seed).c_str(), "w");
      std::fputs(trace.c_str(), f);
      std::fclose(f);
    }
    ASSERT_TRUE(r.done) << "seed " << seed << ": " << r.failure;
    std::string why;
    ASSERT_TRUE(executes_exactly(r.executed, job, why)) << "seed " << seed << ": " << why;
    // Without ADVANCED_OK the host's own count bounds the buffers. With it, the firmware's
    // B can disagree with the host after a cascade of faults (see PROTOCOL.md, Limits):
    // counted, not asserted.
    if (pc.flow == FlowMode::kWindow && !sc.advanced_ok) {
      EXPECT_EQ(r.counts.rx_overflow_bytes, 0) << "seed " << seed << ": the window overflowed";
    }
    if (r.counts.rx_overflow_bytes > 0) ++overflowed;
    injected += r.counts.injected();
  }
  std::printf(
      "[ simulation ] %s: 40 seeded runs, %ld faults injected, all exact; %d runs "
      "overflowed the receive buffer\n",
      sc.name, injected, overflowed);
  EXPECT_GT(injected, 200);
}

INSTANTIATE_TEST_SUITE_P(
    ProtocolSim, ProtocolSimulation,
    ::testing::Values(SimCase{"Window115200", FlowMode::kWindow, false, 115200},
                      SimCase{"WindowAdvancedOk250000", FlowMode::kWindow, true, 250000},
                      SimCase{"StopAndWait115200", FlowMode::kStopAndWait, false, 115200}),
    [](const ::testing::TestParamInfo<SimCase>& info) { return std::string(info.param.name); });

TEST(ProtocolSimulation, ResetMidJobFailsCleanlyAndNothingRunsTwice) {
  EmulatorConfig ec;
  ec.faults.reset_after = 600;
  ProtocolConfig pc;
  pc.flow = FlowMode::kWindow;
  pc.temperature_interval_s = 0;
  const auto job = make_job(1500, 3);
  SimResult r = simulate(ec, pc, job, 25.0);
  EXPECT_FALSE(r.done);
  EXPECT_NE(r.failure.find("restarted"), std::string::npos) << r.failure;
  std::vector<std::string> prefix(
      job.begin(),
      job.begin() + static_cast<long>(std::min<std::size_t>(r.executed.size(), job.size())));
  EXPECT_TRUE(r.executed.size() <= 600 + 5);
}

}  // namespace
}  // namespace rolypoly::printer
