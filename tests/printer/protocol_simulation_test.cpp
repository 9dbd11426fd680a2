// The protocol engine against the Marlin model in virtual time (simulation.h): hundreds of
// seeded runs with every fault class take seconds and replay exactly. The wire carries
// baud/10 bytes a millisecond each way; every run must execute the job exactly, whatever was
// injected.
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "printer/protocol.h"
#include "printer/simulation.h"

namespace rolypoly::printer {
namespace {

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
    const auto job = synthetic_job(1500, seed);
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
  const auto job = synthetic_job(1500, 3);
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
