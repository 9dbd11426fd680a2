#pragma once
// The protocol engine against the Marlin model in virtual time: no pseudo-terminal and no real
// clock, so long seeded runs with every fault class take seconds and replay exactly. The wire
// carries bytes_per_ms each way. For tests (ProtocolSim) and the fault soak benchmark.

#include <cstdint>
#include <string>
#include <vector>

#include "printer/marlin_model.h"
#include "printer/protocol.h"

namespace rolypoly::printer {

struct SimResult {
  bool done = false;
  std::string failure;
  std::vector<std::string>
      executed;  // the firmware's, host handshake lines (M110, M115, M155) removed
  EmulatorCounts counts;
  Protocol::Counters host;
  TimeMs elapsed_ms = 0;  // virtual time the job took
};

// Connects, runs `job`, and lets the printer's queue run out; `trace`, when given, receives
// the whole conversation with virtual times.
SimResult simulate(const EmulatorConfig& printer_config, const ProtocolConfig& host_config,
                   const std::vector<std::string>& job, double bytes_per_ms,
                   TimeMs limit_ms = 20'000'000, std::string* trace = nullptr);

// Whether `executed` is `job` exactly, host M105s (polls, probes) aside; else why not.
bool executes_exactly(const std::vector<std::string>& executed, const std::vector<std::string>& job,
                      std::string& why);

// Whether `executed` runs `job` in order with nothing skipped, allowing stretches run again
// (the host resent lines the firmware had run: it could not tell); `reruns` counts the lines
// run twice. Else why not.
bool executes_in_order(const std::vector<std::string>& executed,
                       const std::vector<std::string>& job, long& reruns, std::string& why);

// Moves, an M104 now and then, and job M105s (whose "ok T:" acknowledges all before it).
std::vector<std::string> synthetic_job(int lines, unsigned seed);

}  // namespace rolypoly::printer
