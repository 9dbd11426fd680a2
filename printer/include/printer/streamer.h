#pragma once
// Runs a Protocol over a SerialPort: writes what the engine sends, feeds it what the port
// reads, ticks its clock. Optionally logs the whole conversation ("> sent", "< received",
// with milliseconds since the start), in the format of the replayed test scripts.

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "printer/protocol.h"
#include "printer/serial_port.h"

namespace rolypoly::printer {

TimeMs monotonic_ms();

class ConversationLog {
 public:
  ConversationLog() = default;
  ~ConversationLog();
  Status open(const std::string& path);
  void sent(std::string_view bytes, TimeMs now);
  void received(std::string_view bytes, TimeMs now);
  void note(std::string_view text, TimeMs now);
  bool is_open() const { return file_ != nullptr; }

 private:
  void write_lines(char direction, std::string& partial, std::string_view bytes, TimeMs now);
  std::FILE* file_ = nullptr;
  std::string sent_partial_, received_partial_;
  TimeMs start_ = 0;
};

class Streamer {
 public:
  Streamer(SerialPort& port, Protocol& protocol, ConversationLog* log = nullptr)
      : port_(port), protocol_(protocol), log_(log) {}

  // One step: flush output, wait for input at most max_wait_ms (less when the engine has a
  // deadline), feed it, tick. Events go to on_event. A port failure is fed to the engine
  // (which fails the job) and returned.
  Status step(int max_wait_ms, const std::function<void(const Event&)>& on_event);

  // Connects and runs until the handshake ends (kReady) or fails.
  Status handshake(TimeMs timeout_ms, const std::function<void(const Event&)>& on_event);

  // Runs a job until it is done, cancelled or failed. `poll` runs between steps (it may
  // call pause/cancel/emergency_stop on the engine).
  Status run_job(std::vector<std::string> commands,
                 const std::function<void(const Event&)>& on_event,
                 const std::function<void()>& poll = {});

 private:
  Status flush();
  SerialPort& port_;
  Protocol& protocol_;
  ConversationLog* log_;
};

}  // namespace rolypoly::printer
