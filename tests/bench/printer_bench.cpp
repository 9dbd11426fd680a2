// Streaming throughput through the emulator on a pseudo-terminal, with wire-speed emulation
// and instant execution: lines/s and wire utilisation (bits sent / baud / seconds) for the
// send-ahead window and for stop-and-wait, at 115200 and 250000 baud, in one run. The emulator
// has Marlin's default buffers (4 commands, 128-byte receive buffer) and answers 1 ms late
// (a USB frame), which puts stop-and-wait near the ~213 lines/s measured on real printers.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "printer/emulator.h"
#include "printer/job.h"
#include "printer/serial_port.h"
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
  const bool window = mode != 0;
  const auto& lines = segments();
  double seconds = 0, bytes = 0, sent_lines = 0;
  for (auto _ : state) {
    EmulatorConfig ec;
    ec.baud = baud;
    ec.advanced_ok = mode == 2;
    ec.reply_latency_ms = 1.0;  // a USB full-speed frame: what makes real round trips slower
    Emulator emulator(ec);
    if (!emulator.start().ok()) {
      state.SkipWithError("no pseudo-terminal");
      return;
    }
    auto port = open_serial_port(emulator.port_path(), {.baud = baud}, PortBackend::kTermios);
    if (!port.ok()) {
      state.SkipWithError(port.error().describe().c_str());
      return;
    }
    ProtocolConfig pc;
    pc.flow = window ? FlowMode::kWindow : FlowMode::kStopAndWait;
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
  state.SetLabel(mode == 0 ? "stop-and-wait" : mode == 1 ? "window" : "window, ADVANCED_OK");
}

BENCHMARK(BM_Stream)
    ->ArgNames({"baud", "mode"})
    ->Args({115200, 0})
    ->Args({115200, 1})
    ->Args({115200, 2})
    ->Args({250000, 0})
    ->Args({250000, 1})
    ->Args({250000, 2})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
