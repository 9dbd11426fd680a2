// End-to-end runs over a real pseudo-terminal: a sliced G-code file (prusa-slicer, from a
// cube; a generated file when the slicer is missing) streamed to the Marlin-like emulator
// with each fault class injected many times. The emulator's executed sequence must equal
// the file's commands exactly, every time.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "printer/emulator.h"
#include "printer/job.h"
#include "printer/journal.h"
#include "printer/serial_port.h"
#include "printer/streamer.h"

namespace rolypoly::printer {
namespace {

std::filesystem::path temp_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() /
                              fmt::format("rolypoly_printer_test_{}", ::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string generated_gcode(int layers) {
  std::string g = "M140 S60\nM104 S200\nG28\nM190 S60\nM109 S200\nG90\nM82\nG92 E0\n";
  double e = 0;
  for (int l = 0; l < layers; ++l) {
    g += fmt::format(";LAYER_CHANGE\n;Z:{:.2f}\nG1 Z{:.2f} F7800\n", 0.2 * (l + 1), 0.2 * (l + 1));
    for (int i = 0; i < 100; ++i) {
      e += 0.05;
      g += fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f} ; segment\n", 100.0 + (i % 20),
                       100 + l + i * 0.1, e);
    }
  }
  g += "M104 S0\nM140 S0\nM84\n";
  return g;
}

// A real slicer's output: a 20 mm cube sliced by prusa-slicer with its default profile.
const Job& test_job() {
  static const Job job = [] {
    const auto dir = temp_dir();
    const auto stl = dir / "cube.stl";
    {
      std::ofstream o(stl);
      const double v[8][3] = {{0, 0, 0},  {20, 0, 0},  {20, 20, 0},  {0, 20, 0},
                              {0, 0, 20}, {20, 0, 20}, {20, 20, 20}, {0, 20, 20}};
      const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                            {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
      o << "solid cube\n";
      for (const auto& t : f) {
        o << " facet normal 0 0 0\n  outer loop\n";
        for (int k : t) o << fmt::format("   vertex {} {} {}\n", v[k][0], v[k][1], v[k][2]);
        o << "  endloop\n endfacet\n";
      }
      o << "endsolid cube\n";
    }
    const auto gcode = dir / "cube.gcode";
    const std::string cmd =
        fmt::format("prusa-slicer --export-gcode --center 100,100 -o '{}' '{}' >/dev/null 2>&1",
                    gcode.string(), stl.string());
    if (std::system(cmd.c_str()) == 0) {
      auto job = load_job(gcode.string());
      if (job.ok() && job->commands.size() > 2000) return std::move(job).value();
    }
    return parse_job(generated_gcode(40)).value();
  }();
  return job;
}

// Host-inserted commands the emulator also executes.
std::vector<std::string> without_host_commands(const std::vector<std::string>& executed) {
  std::vector<std::string> out;
  for (const auto& c : executed) {
    if (c.rfind("M110", 0) == 0 || c == "M115" || c == "M105" || c.rfind("M155", 0) == 0) continue;
    out.push_back(c);
  }
  return out;
}

ProtocolConfig test_protocol() {
  ProtocolConfig c;
  c.ok_timeout_ms = 250;  // a premature probe is harmless: a fresh numbered M105
  c.long_ok_timeout_ms = 3000;
  c.handshake_retry_ms = 500;
  c.max_probes = 40;
  return c;
}

struct PrintRun {
  Status status = ok_status();
  std::vector<std::string> executed;  // host commands removed
  EmulatorCounts counts;
  Protocol::Counters protocol;
  std::int64_t acked = 0;
};

Status stream(Emulator& emulator, const ProtocolConfig& pc, const Job& job, PrintRun& run,
              JournalWriter* journal = nullptr) {
  auto port = open_serial_port(emulator.port_path(), {.baud = 115200}, PortBackend::kTermios);
  if (!port.ok()) return port.error();
  Protocol protocol(pc);
  Streamer streamer(**port, protocol);
  Status s = streamer.handshake(20000, {});
  if (!s.ok()) return s;
  std::int64_t last_journal = 0;
  s = streamer.run_job(job.commands, [&](const Event& e) {
    if (e.kind == EventKind::kLineAcked && journal && e.job_index + 1 - last_journal >= 50) {
      last_journal = e.job_index + 1;
      const int layer = layer_of(job, e.job_index);
      journal->ack(last_journal, layer, state_before(job, last_journal).z);
    }
  });
  run.protocol = protocol.counters();
  run.acked = protocol.job_acked();
  if (journal) {
    journal->ack(protocol.job_acked(), layer_of(job, protocol.job_acked()),
                 state_before(job, protocol.job_acked()).z);
    journal->end(s.ok() ? "done" : "failed", s.error().message);
  }
  return s;
}

PrintRun print_with(const EmulatorConfig& ec, const ProtocolConfig& pc, const Job& job) {
  Emulator emulator(ec);
  PrintRun run;
  run.status = emulator.start();
  if (!run.status.ok()) return run;
  run.status = stream(emulator, pc, job, run);
  // The emulator executes the last command before its ok leaves: nothing is pending now.
  emulator.stop();
  run.executed = without_host_commands(emulator.executed());
  run.counts = emulator.counts();
  return run;
}

TEST(EmulatorEndToEnd, TestFileIsARealMultiThousandLineJob) {
  const Job& job = test_job();
  EXPECT_GT(job.commands.size(), 2000u);
  EXPECT_GT(job.layers.size(), 10u);
  for (const auto& c : job.commands) {
    const std::string w = c.substr(0, c.find(' '));
    ASSERT_TRUE(w != "M105" && w != "M115" && w != "M155") << "the filter would hide " << c;
  }
}

TEST(EmulatorEndToEnd, CleanWindowedRunExecutesTheFileExactly) {
  const Job& job = test_job();
  PrintRun run = print_with({}, test_protocol(), job);
  ASSERT_TRUE(run.status.ok()) << run.status.error().message;
  EXPECT_EQ(run.executed, job.commands);
  EXPECT_EQ(run.counts.rx_overflow_bytes, 0) << "the window overflowed the receive buffer";
  EXPECT_EQ(run.protocol.resends, 0);
}

TEST(EmulatorEndToEnd, CleanStopAndWaitRunExecutesTheFileExactly) {
  const Job& job = test_job();
  ProtocolConfig pc = test_protocol();
  pc.flow = FlowMode::kStopAndWait;
  PrintRun run = print_with({}, pc, job);
  ASSERT_TRUE(run.status.ok()) << run.status.error().message;
  EXPECT_EQ(run.executed, job.commands);
}

TEST(EmulatorEndToEnd, AdvancedOkRunExecutesTheFileExactly) {
  const Job& job = test_job();
  EmulatorConfig ec;
  ec.advanced_ok = true;
  ec.command_buffer = 8;
  PrintRun run = print_with(ec, test_protocol(), job);
  ASSERT_TRUE(run.status.ok()) << run.status.error().message;
  EXPECT_EQ(run.executed, job.commands);
  EXPECT_EQ(run.counts.rx_overflow_bytes, 0);
}

struct FaultCase {
  const char* name;
  EmulatorFaults faults;
  FlowMode flow;
  long EmulatorCounts::*counter;
  long at_least;
};

class EmulatorFaultClass : public ::testing::TestWithParam<FaultCase> {};

TEST_P(EmulatorFaultClass, ExecutedSequenceEqualsTheFile) {
  const FaultCase& fc = GetParam();
  const Job& job = test_job();
  EmulatorConfig ec;
  ec.faults = fc.faults;
  ec.seed = 7;
  ProtocolConfig pc = test_protocol();
  pc.flow = fc.flow;
  pc.max_resend_episodes = 1000;  // keep the window: this test is about recovery
  PrintRun run = print_with(ec, pc, job);
  ASSERT_TRUE(run.status.ok()) << run.status.error().message;
  EXPECT_EQ(run.executed.size(), job.commands.size());
  EXPECT_TRUE(run.executed == job.commands) << "the executed sequence differs from the file";
  EXPECT_GE(run.counts.*fc.counter, fc.at_least) << "too few faults injected";
  std::printf(
      "[ faults ] %s: %ld injected (%ld to printer, %ld to host, %ld lost ok, %ld storms, "
      "%ld busy); host: %lld resends, %lld stale ignored, %lld probes\n",
      fc.name, run.counts.injected(), run.counts.corrupt_to_printer, run.counts.corrupt_to_host,
      run.counts.lost_oks, run.counts.storms, run.counts.busy,
      static_cast<long long>(run.protocol.resends),
      static_cast<long long>(run.protocol.stale_resends_ignored),
      static_cast<long long>(run.protocol.probes));
}

EmulatorFaults faults(double to_printer, double to_host, double lose_ok, double storm,
                      double busy) {
  EmulatorFaults f;
  f.corrupt_to_printer = to_printer;
  f.corrupt_to_host = to_host;
  f.lose_ok = lose_ok;
  f.resend_storm = storm;
  f.busy = busy;
  f.busy_ms = 5;
  return f;
}

INSTANTIATE_TEST_SUITE_P(
    EmulatorFaults, EmulatorFaultClass,
    ::testing::Values(FaultCase{"CorruptToPrinterWindow", faults(0.01, 0, 0, 0, 0),
                                FlowMode::kWindow, &EmulatorCounts::corrupt_to_printer, 20},
                      FaultCase{"CorruptToPrinterStopAndWait", faults(0.01, 0, 0, 0, 0),
                                FlowMode::kStopAndWait, &EmulatorCounts::corrupt_to_printer, 20},
                      FaultCase{"CorruptToHost", faults(0, 0.01, 0, 0, 0), FlowMode::kWindow,
                                &EmulatorCounts::corrupt_to_host, 20},
                      FaultCase{"LostOk", faults(0, 0, 0.006, 0, 0), FlowMode::kWindow,
                                &EmulatorCounts::lost_oks, 20},
                      FaultCase{"ResendStorms", faults(0, 0, 0, 0.006, 0), FlowMode::kWindow,
                                &EmulatorCounts::storms, 20},
                      FaultCase{"Busy", faults(0, 0, 0, 0, 0.01), FlowMode::kWindow,
                                &EmulatorCounts::busy, 20},
                      FaultCase{"AllAtOnce", faults(0.005, 0.005, 0.003, 0.003, 0.005),
                                FlowMode::kWindow, &EmulatorCounts::corrupt_to_printer, 10}),
    [](const ::testing::TestParamInfo<FaultCase>& info) { return std::string(info.param.name); });

// A reset or an unplugged cable ends the job with a clear error; the journal then names the
// layer, and resuming from it finishes the file exactly: the rest of the file after the
// restore preamble, with nothing skipped.
void check_interrupted_then_resumed(EmulatorFaults interrupt, ErrorCode expected,
                                    bool same_emulator) {
  const Job& job = test_job();
  const std::string journal_path =
      (temp_dir() / fmt::format("journal_{}.txt", static_cast<int>(expected))).string();
  EmulatorConfig ec;
  ec.faults = interrupt;
  auto first = std::make_unique<Emulator>(ec);
  ASSERT_TRUE(first->start().ok());
  PrintRun run;
  {
    JournalWriter journal;
    ASSERT_TRUE(
        journal.open(journal_path, "cube.gcode", static_cast<std::int64_t>(job.commands.size()))
            .ok());
    Status s = stream(*first, test_protocol(), job, run, &journal);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, expected) << s.error().message;
    EXPECT_FALSE(s.error().message.empty());
  }
  const auto before = without_host_commands(first->executed());
  ASSERT_LE(before.size(), job.commands.size());
  EXPECT_TRUE(std::equal(before.begin(), before.end(), job.commands.begin()))
      << "what ran before the interruption is not a prefix of the file";

  auto record = read_journal(journal_path);
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->outcome, "failed");
  EXPECT_LE(record->acknowledged, static_cast<std::int64_t>(before.size()));
  EXPECT_GT(record->acknowledged, 0);

  auto resumed = resume_from_layer(job, record->layer, record->z_mm);
  ASSERT_TRUE(resumed.ok()) << resumed.error().describe();
  EXPECT_LE(resumed->skipped, static_cast<std::int64_t>(before.size())) << "a line was skipped";

  std::unique_ptr<Emulator> second_owner;
  Emulator* second = first.get();
  if (!same_emulator) {
    first->stop();
    second_owner = std::make_unique<Emulator>(EmulatorConfig{});
    ASSERT_TRUE(second_owner->start().ok());
    second = second_owner.get();
  }
  const std::size_t already = second->executed().size();
  PrintRun again;
  Status s = stream(*second, test_protocol(), resumed->job, again);
  ASSERT_TRUE(s.ok()) << s.error().message;
  second->stop();
  auto all = second->executed();
  const auto after = without_host_commands(
      std::vector<std::string>(all.begin() + static_cast<std::ptrdiff_t>(already), all.end()));
  EXPECT_EQ(after.size(), resumed->job.commands.size());
  const auto mismatch = std::mismatch(after.begin(), after.end(), resumed->job.commands.begin(),
                                      resumed->job.commands.end());
  EXPECT_TRUE(mismatch.first == after.end() && mismatch.second == resumed->job.commands.end())
      << "the resumed job did not run exactly; first difference at command "
      << (mismatch.first - after.begin());
}

TEST(EmulatorEndToEnd, ResetEndsWithAClearErrorAndTheJournalResumes) {
  EmulatorFaults f;
  f.reset_after = 1700;
  check_interrupted_then_resumed(f, ErrorCode::kProtocol, true);
}

TEST(EmulatorEndToEnd, DisconnectEndsWithAClearErrorAndTheJournalResumes) {
  EmulatorFaults f;
  f.disconnect_after = 2300;
  check_interrupted_then_resumed(f, ErrorCode::kDevice, false);
}

TEST(EmulatorEndToEnd, FatalErrorHaltsTheJob) {
  const Job& job = test_job();
  EmulatorConfig ec;
  ec.faults.fatal_after = 500;
  PrintRun run = print_with(ec, test_protocol(), job);
  ASSERT_FALSE(run.status.ok());
  EXPECT_EQ(run.status.error().code, ErrorCode::kProtocol);
  EXPECT_NE(run.status.error().message.find("halted"), std::string::npos)
      << run.status.error().message;
  EXPECT_LE(run.executed.size(), 500u);
}

TEST(SerialPortTermios, OpensExclusively) {
  Emulator emulator;
  ASSERT_TRUE(emulator.start().ok());
  auto a = open_serial_port(emulator.port_path(), {}, PortBackend::kTermios);
  ASSERT_TRUE(a.ok()) << a.error().describe();
  auto b = open_serial_port(emulator.port_path(), {}, PortBackend::kTermios);
  EXPECT_FALSE(b.ok());
  a = make_error(ErrorCode::kDevice, "closed");
  auto c = open_serial_port(emulator.port_path(), {}, PortBackend::kTermios);
  EXPECT_TRUE(c.ok()) << "closing must release the port";
}

TEST(SerialPortTermios, AutoBackendTakesPseudoTerminals) {
  Emulator emulator;
  ASSERT_TRUE(emulator.start().ok());
  auto a = open_serial_port(emulator.port_path(), {.baud = 250000});
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_STREQ((*a)->backend(), "termios");
}

}  // namespace
}  // namespace rolypoly::printer
