// `rolypoly print`, `rolypoly console` and `rolypoly printers` run as a user would, against the
// emulator on a pseudo-terminal: exit codes, the conversation log, the journal, exact resume,
// reconnection after a re-enumeration, prompts, the SD card and the console. Each test writes
// its own G-code, so the commands the printer must run are known without the code under test.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "printer/emulator.h"
#include "printer/job.h"
#include "printer/journal.h"

namespace rolypoly::printer {
namespace {

const std::filesystem::path kDir = [] {
  auto d =
      std::filesystem::temp_directory_path() / fmt::format("rolypoly_print_cli_{}", ::getpid());
  std::filesystem::create_directories(d);
  return d;
}();

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A job and the commands in it, written without comments on the command lines so that the
// expected sequence is the file's non-comment lines.
struct TestJob {
  std::string path;
  std::vector<std::string> commands;
};

TestJob write_job(const std::string& name, int layers, const std::vector<std::string>& extra = {},
                  bool estimate = true) {
  std::vector<std::string> lines = {"; generated for the print command test",
                                    "M140 S60",
                                    "M104 S200",
                                    "G28",
                                    "M190 S60",
                                    "M109 S200",
                                    "G90",
                                    "M82",
                                    "G92 E0"};
  double e = 0;
  for (int l = 0; l < layers; ++l) {
    lines.push_back(";LAYER_CHANGE");
    lines.push_back(fmt::format(";Z:{:.2f}", 0.2 * (l + 1)));
    lines.push_back(fmt::format("G1 Z{:.2f} F7800", 0.2 * (l + 1)));
    for (int i = 0; i < 60; ++i) {
      e += 0.05;
      lines.push_back(
          fmt::format("G1 X{:.3f} Y{:.3f} E{:.5f}", 100.0 + i % 20, 100.0 + l + i * 0.1, e));
    }
    if (l == layers / 2) lines.insert(lines.end(), extra.begin(), extra.end());
  }
  lines.insert(lines.end(), {"M104 S0", "M140 S0", "M84"});
  if (estimate) lines.push_back("; estimated printing time (normal mode) = 2m 5s");
  TestJob job;
  job.path = (kDir / name).string();
  std::ofstream out(job.path);
  for (const std::string& l : lines) {
    out << l << "\n";
    if (!l.empty() && l[0] != ';') job.commands.push_back(l);
  }
  return job;
}

struct Child {
  pid_t pid = -1;
  std::string stderr_path, stdout_path;
};

Child spawn(const std::vector<std::string>& args, const std::string& tag,
            const std::string& stdin_text = {}) {
  Child c;
  c.stderr_path = (kDir / (tag + ".stderr")).string();
  c.stdout_path = (kDir / (tag + ".stdout")).string();
  const std::string in_path = (kDir / (tag + ".stdin")).string();
  std::ofstream(in_path) << stdin_text;
  c.pid = fork();
  if (c.pid == 0) {
    const int in = open(stdin_text.empty() ? "/dev/null" : in_path.c_str(), O_RDONLY);
    dup2(in, 0);
    const int err = open(c.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(err, 2);
    const int out = open(c.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    setenv("XDG_STATE_HOME", kDir.c_str(), 1);
    std::vector<char*> argv;
    std::string cli = ROLYPOLY_CLI_PATH;
    argv.push_back(cli.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(cli.c_str(), argv.data());
    _exit(127);
  }
  return c;
}

int wait_exit(const Child& c) {
  int status = 0;
  waitpid(c.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool is_host_command(const std::string& c) {
  for (const char* w :
       {"M110", "M115", "M105", "M155", "M73 ", "M876", "M27", "M20", "M23", "M24", "M28", "M29"}) {
    if (c.rfind(w, 0) == 0 && (c.size() == std::string(w).size() ||
                               c[std::string(w).size()] == ' ' || std::string(w).back() == ' ')) {
      return true;
    }
  }
  return false;
}

std::vector<std::string> job_commands_executed(const Emulator& e, std::size_t from = 0) {
  std::vector<std::string> out;
  auto all = e.executed();
  for (std::size_t i = from; i < all.size(); ++i) {
    if (!is_host_command(all[i])) out.push_back(all[i]);
  }
  return out;
}

std::vector<std::string> slice(const std::vector<std::string>& v, std::size_t from,
                               std::size_t to = std::string::npos) {
  to = std::min(to, v.size());
  return std::vector<std::string>(v.begin() + static_cast<long>(std::min(from, to)),
                                  v.begin() + static_cast<long>(to));
}

// The wire's use from the conversation log: every byte sent (each `>` line and its newline),
// 10 bits a byte, over what `baud` carries in the time the log spans (it opens as the
// session starts).
double wire_pct_from_log(const std::string& log, int baud) {
  std::istringstream in(log);
  std::string line;
  double bytes = 0, last_ms = 0;
  while (std::getline(in, line)) {
    const std::size_t mark = line.rfind("    # ");
    if (mark != std::string::npos && line.size() > mark + 6) {
      last_ms = std::max(last_ms, std::atof(line.c_str() + mark + 6));
    }
    if (line.rfind("> ", 0) == 0 && mark != std::string::npos)
      bytes += static_cast<double>(mark - 2 + 1);
  }
  return last_ms > 0 ? 100.0 * bytes * 10.0 / (baud * last_ms / 1000.0) : 0.0;
}

TEST(PrinterCli, PrintStreamsTheFileWritesLogJournalAndLiveFigures) {
  const TestJob job = write_job("clean.gcode", 20);
  EmulatorConfig ec;
  ec.baud = 250000;  // the emulator carries no more than the wire would
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  const std::string log = (kDir / "clean.log").string();
  Child c =
      spawn({"print", job.path, "--port", emulator.port_path(), "--baud", "250000", "--log", log},
            "clean");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_TRUE(job_commands_executed(emulator) == job.commands);
  const std::string conversation = read_file(log);
  EXPECT_NE(conversation.find("> N0 M110 N0*125"), std::string::npos);
  auto record = read_journal(job.path + ".journal");
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->outcome, "done");
  EXPECT_EQ(record->acknowledged, static_cast<std::int64_t>(job.commands.size()));
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("100.0 %"), std::string::npos) << err;
  EXPECT_NE(err.find("remaining"), std::string::npos) << err;
  EXPECT_NE(err.find("resends/min"), std::string::npos) << err;
  // The figure at the end against the same figure computed from the log.
  const std::size_t wire_at = err.rfind("; wire ");
  ASSERT_NE(wire_at, std::string::npos) << err;
  ASSERT_NE(err.find("% of 250000 baud", wire_at), std::string::npos) << err;
  const double reported = std::atof(err.c_str() + wire_at + 7);
  const double from_log = wire_pct_from_log(conversation, 250000);
  EXPECT_GT(from_log, 5.0) << conversation.substr(0, 400);
  EXPECT_LE(reported, 101.0);
  EXPECT_NEAR(reported, from_log, std::max(2.0, 0.1 * from_log)) << err;
  // M73: the printer's display got the progress, in order, 0 to 100.
  std::vector<int> percents;
  for (const std::string& cmd : emulator.executed()) {
    if (cmd.rfind("M73 P", 0) == 0) percents.push_back(std::stoi(cmd.substr(5)));
  }
  ASSERT_GE(percents.size(), 50u);
  EXPECT_EQ(percents.front(), 0);
  EXPECT_EQ(percents.back(), 100);
  EXPECT_TRUE(std::is_sorted(percents.begin(), percents.end()));
}

TEST(PrinterCli, AnEmptyJobIsRefused) {
  const std::string path = (kDir / "empty.gcode").string();
  std::ofstream(path) << "; only comments\n;LAYER_CHANGE\n\n";
  Child c = spawn({"print", path, "--port", "/dev/null"}, "empty");
  EXPECT_EQ(wait_exit(c), 3);
  EXPECT_NE(read_file(c.stderr_path).find("no G-code commands"), std::string::npos)
      << read_file(c.stderr_path);
}

TEST(PrinterCli, ABannerWaitingAtConnectIsReadBeforeTheFirstCommand) {
  const TestJob job = write_job("banner.gcode", 3);
  EmulatorConfig ec;
  ec.banner_at_start = true;
  ec.autoreport_temp = true;
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the banner is in the port
  const std::string log = (kDir / "banner.log").string();
  Child c = spawn({"print", job.path, "--port", emulator.port_path(), "--log", log}, "banner");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_TRUE(job_commands_executed(emulator) == job.commands);
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("Marlin 2.1.2.1 (rolypoly emulator) (send-ahead window)"), std::string::npos)
      << err;
  // One greeting, and auto-reports on (each ok paired with its own command).
  const std::string conversation = read_file(log);
  std::size_t greetings = 0;
  for (std::size_t at = 0; (at = conversation.find("> N0 M110 N0*125", at)) != std::string::npos;
       ++at) {
    ++greetings;
  }
  EXPECT_EQ(greetings, 2u) << "one for the session, one for the job\n" << conversation;
  EXPECT_NE(conversation.find("M155 S2"), std::string::npos) << conversation;
}

TEST(PrinterCli, ResetExitsSevenAndResumeFinishesExactlyFromTheFirstUnacknowledgedLine) {
  const TestJob job = write_job("reset.gcode", 20);
  EmulatorConfig ec;
  ec.faults.reset_after = 700;
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  Child c =
      spawn({"print", job.path, "--port", emulator.port_path(), "--no-display-progress"}, "reset");
  EXPECT_EQ(wait_exit(c), 7);
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("restarted"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume."), std::string::npos) << err;
  EXPECT_NE(err.find("seam"), std::string::npos) << "the hint says what the layer may show";
  auto record = read_journal(job.path + ".journal");
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->outcome, "failed");
  const auto before = job_commands_executed(emulator);
  EXPECT_EQ(before, slice(job.commands, 0, before.size()));
  EXPECT_EQ(record->acknowledged, static_cast<std::int64_t>(before.size()))
      << "the journal's first unacknowledged line is the first one the printer did not run";

  const std::size_t mark = emulator.executed().size();
  Child r = spawn(
      {"print", job.path, "--port", emulator.port_path(), "--resume", "--no-display-progress"},
      "resume");
  EXPECT_EQ(wait_exit(r), 0) << read_file(r.stderr_path);
  emulator.stop();
  const auto after = job_commands_executed(emulator, mark);
  // The restore preamble, then the file from the first unacknowledged line: no line of the
  // interrupted layer runs twice, none is skipped.
  const std::vector<std::string> rest = slice(job.commands, before.size());
  ASSERT_GE(after.size(), rest.size());
  EXPECT_EQ(slice(after, after.size() - rest.size()), rest);
  const auto preamble = slice(after, 0, after.size() - rest.size());
  EXPECT_NE(std::find(preamble.begin(), preamble.end(), "G28 X Y"), preamble.end());
  EXPECT_EQ(std::find(preamble.begin(), preamble.end(), "G28"), preamble.end()) << "never Z";
}

TEST(PrinterCli, ReconnectsAfterAReEnumerationAndResumes) {
  const TestJob job = write_job("replug.gcode", 20);
  EmulatorConfig ec;
  ec.link_path = (kDir / "printer_link").string();
  ec.faults.reenumerate_after = 600;
  ec.reenumerate_delay_ms = 500;
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  Child c = spawn({"print", job.path, "--port", emulator.port_path(), "--reconnect",
                   "--reconnect-wait", "20", "--no-display-progress"},
                  "replug");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_EQ(emulator.counts().reenumerations, 1);
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("the printer is back"), std::string::npos) << err;
  // Up to the re-plug the file's first k lines ran; after it, a restore preamble and the file
  // from the first unacknowledged line a <= k. Lines a..k ran but their oks were lost with
  // the cable: they run again (no host can tell), at most a window's worth.
  const auto all = job_commands_executed(emulator);
  std::size_t k = 0;
  while (k < all.size() && k < job.commands.size() && all[k] == job.commands[k]) ++k;
  ASSERT_GE(k, 595u);
  const std::vector<std::string> tail = slice(all, k);
  auto parsed = load_job(job.path);
  ASSERT_TRUE(parsed.ok());
  std::size_t a = 0;
  for (std::size_t back = 0; back <= 10 && back <= k && a == 0; ++back) {
    auto resumed = resume_from_command(*parsed, static_cast<std::int64_t>(k - back));
    if (resumed.ok() && resumed->job.commands == tail) a = k - back;
  }
  ASSERT_GT(a, 0u) << "the resumed part does not end with the rest of the file";
  EXPECT_LE(k - a, 8u) << "more lines ran twice than a window holds";
  std::printf("[ reconnect ] re-plugged after %zu lines; %zu acknowledged; %zu ran twice\n", k, a,
              k - a);
}

TEST(PrinterCli, APromptIsShownAndAnsweredAndThePauseDoesNotHoldTheJob) {
  // The block `rolypoly design --weight-pocket` inserts for an Ender-3 (M0).
  const TestJob job = write_job(
      "pocket.gcode", 4,
      {"; rolypoly: pause to insert the weight (12.7 mm steel ball, 8.42 g) into the base's cavity",
       "M117 Insert weight", "M0", "; rolypoly: end of pause"});
  Emulator emulator;
  ASSERT_TRUE(emulator.start().ok());
  Child c =
      spawn({"print", job.path, "--port", emulator.port_path(), "--answer", "continue"}, "pocket");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_TRUE(job_commands_executed(emulator) == job.commands);
  const auto all = emulator.executed();
  const auto m0 = std::find(all.begin(), all.end(), "M0");
  ASSERT_NE(m0, all.end());
  EXPECT_NE(std::find(m0, all.end(), "M876 S0"), all.end()) << "the answer went as M876 S0";
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("printer asks: M0 Stop"), std::string::npos) << err;
  EXPECT_NE(err.find("[0] Continue"), std::string::npos) << err;
  EXPECT_NE(err.find("insert the weight (12.7 mm steel ball, 8.42 g)"), std::string::npos) << err;
}

TEST(PrinterCli, APrusaPauseIsAHostPromptAnsweredByResuming) {
  const TestJob job = write_job("prusa_pause.gcode", 4,
                                {"; rolypoly: pause to insert the weight (two coins)", "M601"});
  EmulatorConfig ec;
  ec.firmware_name = "Prusa-Firmware 3.14.1";
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  Child c = spawn({"print", job.path, "--port", emulator.port_path(), "--answer", "Resume"},
                  "prusa_pause");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_TRUE(job_commands_executed(emulator) == job.commands);
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("printer asks: the printer paused the job"), std::string::npos) << err;
  EXPECT_NE(err.find("two coins"), std::string::npos) << err;
}

TEST(PrinterCli, NumberingAheadIsResynchronisedAndTheFileRunsExactly) {
  const TestJob job = write_job("ahead.gcode", 10);
  EmulatorConfig ec;
  ec.faults.numbering_ahead = 0.01;
  ec.seed = 3;
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  Child c =
      spawn({"print", job.path, "--port", emulator.port_path(), "--no-display-progress"}, "ahead");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  EXPECT_GE(emulator.counts().numbering_ahead, 3);
  EXPECT_TRUE(job_commands_executed(emulator) == job.commands);
  EXPECT_NE(read_file(c.stderr_path).find("re-synchronisations"), std::string::npos);
}

TEST(PrinterCli, AFirmwareAlwaysAheadGivesUpWithExitSevenAndAResumeHint) {
  const TestJob job = write_job("always_ahead.gcode", 2);
  EmulatorConfig ec;
  ec.faults.numbering_ahead = 1.0;
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  const auto start = std::chrono::steady_clock::now();
  Child c =
      spawn({"print", job.path, "--port", emulator.port_path(), "--timeout", "2"}, "always_ahead");
  EXPECT_EQ(wait_exit(c), 7);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  emulator.stop();
  const std::string err = read_file(c.stderr_path);
  EXPECT_NE(err.find("re-synchronisations did not help"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
}

TEST(PrinterCli, UploadsToTheSdCardVerifiesAndPrintsFromIt) {
  const TestJob job = write_job("sd.gcode", 3);
  Emulator emulator;
  ASSERT_TRUE(emulator.start().ok());
  Child up = spawn(
      {"print", job.path, "--port", emulator.port_path(), "--to-sd", "toy.gco", "--upload-only"},
      "sd_upload");
  EXPECT_EQ(wait_exit(up), 0) << read_file(up.stderr_path);
  // Marlin writes each command without its number and checksum, with CRLF.
  std::string expected;
  for (const std::string& cmd : job.commands) expected += cmd + "\r\n";
  const auto files = emulator.sd_files();
  ASSERT_EQ(files.count("TOY.GCO"), 1u);
  EXPECT_EQ(files.at("TOY.GCO"), expected);
  EXPECT_TRUE(job_commands_executed(emulator).empty()) << "an upload runs nothing";
  EXPECT_NE(read_file(up.stderr_path).find(fmt::format("{} bytes", expected.size())),
            std::string::npos);

  const std::size_t mark = emulator.executed().size();
  Child print =
      spawn({"print", "--from-sd", "TOY.GCO", "--port", emulator.port_path()}, "sd_print");
  EXPECT_EQ(wait_exit(print), 0) << read_file(print.stderr_path);
  emulator.stop();
  EXPECT_TRUE(job_commands_executed(emulator, mark) == job.commands);
  EXPECT_NE(read_file(print.stderr_path).find("bytes"), std::string::npos);

  Child missing =
      spawn({"print", "--from-sd", "NONE.GCO", "--port", emulator.port_path()}, "sd_missing");
  EXPECT_NE(wait_exit(missing), 0);
}

TEST(PrinterCli, InterruptWithoutATerminalCancelsSafely) {
  const TestJob job = write_job("cancel.gcode", 40);
  EmulatorConfig ec;
  ec.command_time_ms = 2;  // slow enough to interrupt mid-job
  Emulator emulator(ec);
  ASSERT_TRUE(emulator.start().ok());
  Child c = spawn({"print", job.path, "--port", emulator.port_path()}, "cancel");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (emulator.executed().size() < 200 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(c.pid, SIGINT);
  EXPECT_EQ(wait_exit(c), 8) << read_file(c.stderr_path);
  emulator.stop();
  auto executed = emulator.executed();
  ASSERT_GE(executed.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(executed.end() - 4, executed.end()),
            (std::vector<std::string>{"M104 S0", "M140 S0", "M107", "M84"}));
  auto record = read_journal(job.path + ".journal");
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->outcome, "cancelled");
}

TEST(PrinterCli, MissingPortIsADeviceError) {
  const TestJob job = write_job("noport.gcode", 1);
  Child c = spawn({"print", job.path, "--port", "/dev/does-not-exist"}, "noport");
  EXPECT_EQ(wait_exit(c), 6);
  EXPECT_NE(read_file(c.stderr_path).find("error:"), std::string::npos);
}

TEST(PrinterCli, ConsoleSendsLinesAndShowsTemperaturesAndPositionParsed) {
  Emulator emulator;
  ASSERT_TRUE(emulator.start().ok());
  Child c = spawn({"console", "--port", emulator.port_path()}, "console",
                  "M105\nG1 X5 Y6 Z0.3 F3000\nM114\nM9999\n");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  emulator.stop();
  const std::string out = read_file(c.stdout_path);
  EXPECT_NE(out.find("temperatures: hotend 20.0 °C (target 0.0 °C), bed 20.0 °C"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("position: X 5.00 mm, Y 6.00 mm, Z 0.30 mm"), std::string::npos) << out;
  const auto executed = emulator.executed();
  EXPECT_NE(std::find(executed.begin(), executed.end(), "G1 X5 Y6 Z0.3 F3000"), executed.end());
}

TEST(PrinterCli, PrintersListsPortsAsJson) {
  Child c = spawn({"printers", "--json"}, "printers");
  EXPECT_EQ(wait_exit(c), 0) << read_file(c.stderr_path);
  const std::string out = read_file(kDir / "printers.stdout");
  EXPECT_EQ(out.front(), '[') << out;
}

}  // namespace
}  // namespace rolypoly::printer
