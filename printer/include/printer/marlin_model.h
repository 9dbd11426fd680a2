#pragma once
// A Marlin-like printer with no I/O, for tests and benchmarks: a command queue and a receive
// buffer of configurable size (bytes beyond it are lost, as on a real board), Marlin's
// line-number and checksum checks in Marlin's order, the emergency parser (M108, M112, M410,
// M876 as the bytes arrive), host prompts for M600/M0/M1, Prusa's M601, an SD card (M20,
// M23, M24, M25, M27, M28/M29, M524) and fault injection in both directions. It records every
// command it executed, so a test can prove the executed sequence is the file's, exactly.
// The pty Emulator (emulator.h) drives it in real time; tests can drive it in virtual time.

#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rolypoly::printer {

struct EmulatorFaults {
  // Probabilities, per line received or per reply sent.
  double corrupt_to_printer = 0;  // flip a byte of a received line (checksum error, resend)
  double corrupt_to_host = 0;     // flip a byte of a reply
  double lose_ok = 0;             // an ok never leaves the printer
  double resend_storm = 0;        // reject a good line and repeat the request 1 to 3 times
  double busy = 0;                // hold a command busy_ms, sending "echo:busy: processing"
  double numbering_ahead = 0;     // after a good line the firmware's count jumps 100-199 ahead
  int busy_ms = 30;
  // One-shot faults after this many executed commands (-1: never).
  long reset_after = -1;        // reboot: "start", queue and numbering lost
  long disconnect_after = -1;   // close the pseudo-terminal
  long reenumerate_after = -1;  // close it, reboot, and come back on a new one (USB re-plug)
  long fatal_after = -1;        // "Error:Printer halted. kill() called!"
};

struct EmulatorConfig {
  int command_buffer = 4;        // Marlin BUFSIZE
  int rx_buffer_bytes = 128;     // AVR Marlin receive ring
  int baud = 0;                  // 0: no wire emulation; else 10 bits a byte each way
  double command_time_ms = 0;    // execution time of each command
  double reply_latency_ms = 0;   // replies leave this much later (USB frames, firmware loop)
  int heat_time_ms = 0;          // M109/M190 duration, reporting temperatures each second
  bool advanced_ok = false;      // "ok N<n> P<p> B<b>"
  bool autoreport_temp = false;  // Cap:AUTOREPORT_TEMP
  bool drop_repeats = true;      // Marlin since 2022: a repeat of line N or N-1 is ignored
  bool ok_after_resend = true;   // Marlin since 2021
  bool host_prompts = true;      // Cap:PROMPT_SUPPORT: M600, M0, M1 ask through prompts
  bool banner_at_start = false;  // the boot banner already waits when the host opens the port
  int busy_interval_ms = 2000;   // "busy: paused for user" while a prompt waits
  double sd_line_time_ms = 0;    // extra time per SD line read (card access)
  std::string firmware_name = "Marlin 2.1.2.1 (rolypoly emulator)";
  // The pty Emulator: a stable path (a symlink) to the current pseudo-terminal, as udev's
  // /dev/serial/by-id/ is for a USB printer; it follows re-enumerations. Empty: none.
  std::string link_path;
  int reenumerate_delay_ms = 300;  // how long a re-plugged printer is gone
  EmulatorFaults faults;
  std::uint32_t seed = 1;
};

struct EmulatorCounts {
  long corrupt_to_printer = 0, corrupt_to_host = 0, lost_oks = 0, storms = 0, busy = 0;
  long numbering_ahead = 0, resets = 0, disconnects = 0, reenumerations = 0, fatal = 0;
  long rx_overflow_bytes = 0, errors_sent = 0, duplicates_dropped = 0, prompts = 0;
  long injected() const {
    return corrupt_to_printer + corrupt_to_host + lost_oks + storms + busy + numbering_ahead +
           resets + disconnects + reenumerations + fatal;
  }
};

class MarlinModel {
 public:
  explicit MarlinModel(const EmulatorConfig& config);
  // Bytes off the wire, one at a time into the receive buffer (lost when it is full), which
  // the firmware drains between bytes while its queue has room. The emergency parser sees
  // every byte, full buffer or not.
  void receive(std::string_view bytes, double now_ms);
  // Executes what is due; returns whether anything happened.
  bool step(double now_ms);
  // Replies whose latency has passed.
  std::string take_output(double now_ms);
  // The board boots again (a reset, or a re-plugged USB cable): queue, numbering, SD state,
  // temperatures lost; "start" and the banner are sent.
  void reboot(double now_ms);
  bool disconnected() const { return disconnected_; }
  // Set with disconnected(): the printer comes back (on a new port) after a re-plug.
  bool reenumerating() const { return reenumerating_; }
  void reconnected() { disconnected_ = reenumerating_ = false; }
  bool busy() const { return executing_ || !delayed_.empty() || sd_printing_; }
  const std::vector<std::string>& executed() const { return executed_; }
  const EmulatorCounts& counts() const { return counts_; }
  // Files on the emulated SD card, by 8.3 name (upper case), as the firmware wrote them.
  const std::map<std::string, std::string>& sd_files() const { return sd_files_; }
  void put_sd_file(const std::string& name, std::string content);

 private:
  bool chance(double p);
  void send(std::string line, double now);
  void send_ok(double now);
  void request_resend(const char* why, double now);
  void kill(double now);
  void drain(double now);
  void emergency_parse(char c, double now);
  void process_line(std::string line, double now);
  // Runs a command taken from the queue; commands from the SD card get no ok.
  void finish(const std::string& command, bool from_sd, double now);
  void start_pause(const std::string& word, bool from_sd, double now);
  void end_pause(double now);
  void sd_command(const std::string& word, const std::string& command, double now);
  void move(const std::string& word, const std::string& command);
  void feed_sd_line(double now);
  void one_shot_faults(double now);
  std::string temperatures() const;

  EmulatorConfig config_;
  std::mt19937 rng_;
  std::string rx_ring_, line_buf_, ep_line_;
  struct Queued {
    std::string command;
    bool from_sd;
  };
  std::deque<Queued> queue_;
  std::deque<std::pair<double, std::string>> delayed_;
  long last_n_ = 0;
  bool executing_ = false, killed_ = false, heating_ = false, disconnected_ = false;
  bool reenumerating_ = false;
  double exec_end_ = 0, next_report_ = 0, autoreport_ms_ = 0, next_autoreport_ = 0;
  long executed_count_ = 0;
  double hotend_ = 20, hotend_target_ = 0, bed_ = 20, bed_target_ = 0;
  long reset_after_, disconnect_after_, reenumerate_after_, fatal_after_;
  // A pause waiting for a person (M600, M0): released by M876 or M108.
  bool waiting_for_user_ = false, pause_from_sd_ = false;
  std::string pause_word_;
  double x_ = 0, y_ = 0, z_ = 0, e_ = 0;  // for M114
  double next_busy_ = 0;
  // SD card.
  std::map<std::string, std::string> sd_files_;
  std::string saving_name_;  // M28: lines are written to this file, not run
  bool saving_ = false;
  std::string sd_selected_;
  std::size_t sd_pos_ = 0;
  bool sd_printing_ = false;
  std::vector<std::string> executed_;
  EmulatorCounts counts_;
};

}  // namespace rolypoly::printer
