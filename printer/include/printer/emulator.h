#pragma once
// The Marlin model (marlin_model.h) on a pseudo-terminal, in real time, with wire-speed
// emulation: what tests and benchmarks stream to, over the same termios port a real printer
// is opened with. A re-enumeration closes the pseudo-terminal and opens a new one behind the
// same link_path, as a re-plugged USB printer comes back under /dev/serial/by-id/.

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/result.h"
#include "printer/marlin_model.h"

namespace rolypoly::printer {

class Emulator {
 public:
  explicit Emulator(EmulatorConfig config = {});
  ~Emulator();
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;

  // Opens the pseudo-terminal and starts the printer's thread.
  Status start();
  void stop();
  // What a host opens: link_path when set, else the slave side, e.g. "/dev/pts/7".
  std::string port_path() const;

  // Commands executed so far, without line numbers and checksums, in order.
  std::vector<std::string> executed() const;
  EmulatorCounts counts() const;
  std::map<std::string, std::string> sd_files() const;
  void put_sd_file(const std::string& name, std::string content);

 private:
  void run();
  Status open_pty();

  EmulatorConfig config_;
  MarlinModel model_;
  int master_fd_ = -1;
  std::string slave_path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;  // guards model_ and slave_path_
};

}  // namespace rolypoly::printer
