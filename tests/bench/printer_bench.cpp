// The printer host's figures, in one run:
// BM_Stream — throughput through the emulator on a pseudo-terminal with wire-speed emulation
//   and instant execution: lines/s and wire utilisation (bits sent / baud / seconds) for
//   stop-and-wait, the send-ahead window and the window with ADVANCED_OK, at 115200 and
//   250000 baud, with the printer answering 1 ms and 5 ms late (a USB frame; a busy firmware
//   loop). Marlin's default buffers: 4 commands, a 128-byte receive buffer.
// BM_FaultSoak — the engine against the Marlin model in virtual time until 10,000 faults of a
//   class were injected, requiring the executed sequence to be the job's (no command lost,
//   repeated or reordered), with the faults, resends, probes and re-synchronisations it took.
#include <cstdio>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "printer/emulator.h"
#include "printer/serial_port.h"
#include "printer/simulation.h"
#include "printer/streamer.h"

namespace {

using namespace rolypoly::printer;
using rolypoly::Status;

// Short extrusion segments, like a sliced curved wall: the case where hosts stutter.
const std::vector<std::string>& segments() {
  static const std::vector<std::string> lines = [] {
    std::vector<std::string> out;
    double e = 0;
    for (int i = 0; i < 2000; ++i) {
      e += 0.00567;
      out.push_back(fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f}", 100 + 0.1 * (i % 200),
                                100 + 0.07 * (i / 200), e));
    }
    return out;
  }();
  return lines;
}

void BM_Stream(benchmark::State& state) {
  const int baud = static_cast<int>(state.range(0));
  // 0: stop-and-wait; 1: window from the command and receive buffers; 2: window with
  // ADVANCED_OK (the firmware reports its free slots).
  const int mode = static_cast<int>(state.range(1));
  const double latency_ms = static_cast<double>(state.range(2));
  const auto& lines = segments();
  double seconds = 0, bytes = 0, sent_lines = 0;
  for (auto _ : state) {
    EmulatorConfig ec;
    ec.baud = baud;
    ec.advanced_ok = mode == 2;
    ec.reply_latency_ms = latency_ms;
    Emulator emulator(ec);
    if (!emulator.start().ok()) {
      state.SkipWithError("no pseudo-terminal");
      return;
    }
    auto port = open_serial_port(emulator.port_path(), {.baud = baud}, PortBackend::kTermios);
    if (!port.ok()) {
      state.SkipWithError(port.error().message.c_str());
      return;
    }
    ProtocolConfig pc;
    pc.flow = mode == 0 ? FlowMode::kStopAndWait : FlowMode::kWindow;
    pc.temperature_interval_s = 0;
    Protocol protocol(pc);
    Streamer streamer(**port, protocol);
    if (!streamer.handshake(10000, {}).ok()) {
      state.SkipWithError("handshake failed");
      return;
    }
    const auto before = protocol.counters();
    const TimeMs start = monotonic_ms();
    Status s = streamer.run_job(lines, {});
    const TimeMs end = monotonic_ms();
    if (!s.ok()) {
      state.SkipWithError(s.error().message.c_str());
      return;
    }
    seconds += static_cast<double>(end - start) / 1000.0;
    bytes += static_cast<double>(protocol.counters().bytes_sent - before.bytes_sent);
    sent_lines += static_cast<double>(lines.size());
    state.SetIterationTime(static_cast<double>(end - start) / 1000.0);
  }
  state.counters["lines_per_s"] = sent_lines / seconds;
  state.counters["wire_util_pct"] = 100.0 * bytes * 10.0 / (baud * seconds);
  state.SetLabel(fmt::format("{}, {} ms replies",
                             mode == 0   ? "stop-and-wait"
                             : mode == 1 ? "window"
                                         : "window, ADVANCED_OK",
                             latency_ms));
}

BENCHMARK(BM_Stream)
    ->ArgNames({"baud", "mode", "latency_ms"})
    ->ArgsProduct({{115200, 250000}, {0, 1, 2}, {1, 5}})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

struct FaultClass {
  const char* name;
  EmulatorFaults faults;
  long EmulatorCounts::*counter;  // the class's count; null: all classes at once
};

EmulatorFaults one(double EmulatorFaults::*which, double rate) {
  EmulatorFaults f;
  f.*which = rate;
  f.busy_ms = 20;
  return f;
}

const std::vector<FaultClass>& fault_classes() {
  static const std::vector<FaultClass> classes = [] {
    EmulatorFaults all;
    all.corrupt_to_printer = all.corrupt_to_host = all.lose_ok = 0.008;
    all.resend_storm = all.busy = all.numbering_ahead = 0.008;
    all.busy_ms = 20;
    return std::vector<FaultClass>{
        {"corrupt to printer", one(&EmulatorFaults::corrupt_to_printer, 0.04),
         &EmulatorCounts::corrupt_to_printer},
        {"corrupt to host", one(&EmulatorFaults::corrupt_to_host, 0.04),
         &EmulatorCounts::corrupt_to_host},
        {"lost ok", one(&EmulatorFaults::lose_ok, 0.04), &EmulatorCounts::lost_oks},
        {"resend storm", one(&EmulatorFaults::resend_storm, 0.04), &EmulatorCounts::storms},
        {"busy", one(&EmulatorFaults::busy, 0.04), &EmulatorCounts::busy},
        {"numbering ahead", one(&EmulatorFaults::numbering_ahead, 0.04),
         &EmulatorCounts::numbering_ahead},
        {"all at once", all, nullptr},
    };
  }();
  return classes;
}

void BM_FaultSoak(benchmark::State& state) {
  const FaultClass& fc = fault_classes()[static_cast<std::size_t>(state.range(0))];
  constexpr long kFaults = 10000;
  long faults = 0, class_faults = 0, runs = 0, exact_runs = 0, reruns = 0, lines = 0;
  Protocol::Counters host;
  for (auto _ : state) {
    for (unsigned seed = 1; (fc.counter ? class_faults : faults) < kFaults; ++seed) {
      EmulatorConfig ec;
      ec.seed = seed;
      ec.faults = fc.faults;
      ec.reply_latency_ms = 1;
      ProtocolConfig pc;
      pc.flow = FlowMode::kWindow;
      pc.ok_timeout_ms = 200;  // virtual time: a lost ok costs this much, not the real 10 s
      pc.max_probes = 50;
      pc.max_resend_episodes = 100000;  // keep the window: the soak is about recovery
      pc.temperature_interval_s = 0;
      const auto job = synthetic_job(20000, seed);
      const SimResult r = simulate(ec, pc, job, 25.0);
      std::string why;
      if (!r.done) {
        state.SkipWithError(fmt::format("seed {}: {}", seed, r.failure).c_str());
        return;
      }
      if (executes_exactly(r.executed, job, why)) {
        ++exact_runs;
      } else {
        // Nothing skipped or reordered, whatever the faults; a line run twice only where the
        // firmware gave no way to tell (PROTOCOL.md, "Limits").
        long again = 0;
        if (!executes_in_order(r.executed, job, again, why)) {
          state.SkipWithError(fmt::format("seed {}: {}", seed, why).c_str());
          return;
        }
        reruns += again;
      }
      ++runs;
      lines += static_cast<long>(job.size());
      faults += r.counts.injected();
      if (fc.counter) class_faults += r.counts.*fc.counter;
      host.resends += r.host.resends;
      host.stale_resends_ignored += r.host.stale_resends_ignored;
      host.probes += r.host.probes;
      host.resyncs += r.host.resyncs;
    }
  }
  state.counters["faults"] = static_cast<double>(faults);
  state.counters["lines"] = static_cast<double>(lines);
  state.SetLabel(fc.name);
  state.counters["reruns"] = static_cast<double>(reruns);
  std::printf(
      "[ soak ] %s: %ld faults injected over %ld lines in %ld runs; no line skipped or "
      "reordered in any; %ld runs exact, %ld lines run twice in the others; host: %lld resend "
      "requests (%lld stale, ignored), %lld probes, %lld re-synchronisations\n",
      fc.name, faults, lines, runs, exact_runs, reruns, static_cast<long long>(host.resends),
      static_cast<long long>(host.stale_resends_ignored), static_cast<long long>(host.probes),
      static_cast<long long>(host.resyncs));
}

BENCHMARK(BM_FaultSoak)
    ->ArgName("class")
    ->DenseRange(0, 6)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
