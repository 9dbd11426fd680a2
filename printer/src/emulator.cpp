#include "printer/emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <algorithm>
#include <deque>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "printer/gcode_line.h"

namespace rolypoly::printer {
namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void sleep_us(long us) {
  timespec ts{0, us * 1000};
  nanosleep(&ts, nullptr);
}

// A different printable byte that keeps the corruption detectable by the XOR checksum:
// never a line end, '*', ';' or '('.
char mutate(char c, std::mt19937& rng) {
  for (;;) {
    const char r = static_cast<char>('!' + rng() % 90);
    if (r != c && r != '*' && r != ';' && r != '(' && r != 'N') return r;
  }
}

std::optional<double> word_value(const std::string& command, char letter) {
  for (std::size_t i = 0; i + 1 < command.size(); ++i) {
    if (command[i] == letter && (i == 0 || command[i - 1] == ' ')) {
      double v = 0;
      auto [p, ec] = std::from_chars(command.data() + i + 1, command.data() + command.size(), v);
      if (ec == std::errc()) return v;
    }
  }
  return std::nullopt;
}

}  // namespace

Emulator::Emulator(EmulatorConfig config) : config_(std::move(config)) {}

Emulator::~Emulator() { stop(); }

Status Emulator::start() {
  master_fd_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0 || grantpt(master_fd_) != 0 || unlockpt(master_fd_) != 0) {
    return {StatusCode::kDevice, fmt::format("cannot open a pseudo-terminal: {}", std::strerror(errno))};
  }
  char name[128];
  if (ptsname_r(master_fd_, name, sizeof name) != 0) {
    return {StatusCode::kDevice, "ptsname failed"};
  }
  slave_path_ = name;
  termios tio{};
  tcgetattr(master_fd_, &tio);
  cfmakeraw(&tio);
  tcsetattr(master_fd_, TCSANOW, &tio);
  fcntl(master_fd_, F_SETFL, fcntl(master_fd_, F_GETFL) | O_NONBLOCK);
  thread_ = std::thread([this] { run(); });
  return {};
}

void Emulator::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_fd_ >= 0) ::close(master_fd_);
  master_fd_ = -1;
}

std::vector<std::string> Emulator::executed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return executed_;
}

EmulatorCounts Emulator::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

void Emulator::run() {
  const EmulatorFaults& f = config_.faults;
  std::mt19937 rng(config_.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto chance = [&](double p) { return p > 0 && uniform(rng) < p; };
  const double bytes_per_ms = config_.baud > 0 ? config_.baud / 10.0 / 1000.0 : 0.0;

  std::string rx_ring;   // the firmware's serial receive buffer
  std::string line_buf;  // the line being assembled
  std::deque<std::string> queue;
  std::string tx;
  std::deque<std::pair<double, std::string>> delayed;  // replies waiting out the latency
  long last_n = 0;
  double rx_clock = now_ms(), tx_clock = now_ms();
  bool executing = false, killed = false, heating = false;
  double exec_end = 0, next_report = 0, autoreport_ms = 0, next_autoreport = 0;
  long executed_count = 0;
  double hotend = 20, hotend_target = 0, bed = 20, bed_target = 0;
  long reset_after = f.reset_after, disconnect_after = f.disconnect_after,
       fatal_after = f.fatal_after;

  auto count = [&](long EmulatorCounts::*field) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++(counts_.*field);
  };
  auto send = [&](std::string s) {
    if (s.size() > 1 && chance(f.corrupt_to_host)) {
      s[rng() % (s.size() - 1)] = static_cast<char>(0x80 | (rng() & 0x7f));
      count(&EmulatorCounts::corrupt_to_host);
    }
    if (config_.reply_latency_ms > 0) {
      delayed.emplace_back(now_ms() + config_.reply_latency_ms, std::move(s));
    } else {
      tx += s;
    }
  };
  auto temps = [&] {
    return fmt::format("T:{:.1f} /{:.1f} B:{:.1f} /{:.1f} @:0 B@:0", hotend, hotend_target, bed,
                       bed_target);
  };
  auto send_ok = [&] {
    if (chance(f.lose_ok)) {
      count(&EmulatorCounts::lost_oks);
      return;
    }
    const int free_slots = config_.command_buffer - static_cast<int>(queue.size());
    send(config_.advanced_ok ? fmt::format("ok N{} P15 B{}\n", last_n, free_slots)
                             : std::string("ok\n"));
  };
  auto request_resend = [&](const char* why) {
    // Marlin empties its receive buffer: lines sent ahead vanish.
    rx_ring.clear();
    line_buf.clear();
    count(&EmulatorCounts::errors_sent);
    send(fmt::format("Error:{}, Last Line: {}\n", why, last_n));
    send(fmt::format("Resend: {}\n", last_n + 1));
    if (config_.ok_after_resend) send("ok\n");
  };
  auto kill = [&] {
    killed = true;
    send("Error:Printer halted. kill() called!\n");
  };

  auto process_line = [&](std::string line) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    std::size_t start = 0;
    while (start < line.size() && line[start] == ' ') ++start;
    line.erase(0, start);
    if (line.empty()) return;
    if (line.find("M112") != std::string::npos) {  // emergency parser: at once
      std::lock_guard<std::mutex> lock(mutex_);
      executed_.push_back("M112");
      kill();
      return;
    }
    if (killed) return;
    const std::size_t star = line.rfind('*');
    if (line[0] == 'N' && star != std::string::npos && star > 1 &&
        chance(f.corrupt_to_printer)) {
      const std::size_t pos = 1 + rng() % (star - 1);
      line[pos] = mutate(line[pos], rng);
      count(&EmulatorCounts::corrupt_to_printer);
    }
    if (line[0] != 'N') {
      if (star != std::string::npos) {
        request_resend("No Line Number with checksum");  // Prusa's check
        return;
      }
      queue.push_back(line);
      return;
    }
    long n = 0;
    std::size_t i = 1;
    while (i < line.size() && line[i] >= '0' && line[i] <= '9') n = n * 10 + (line[i++] - '0');
    const std::size_t m110 = line.find("M110");
    if (m110 == std::string::npos && n != last_n + 1) {
      if (config_.drop_repeats && (n == last_n || n == last_n - 1)) {
        count(&EmulatorCounts::duplicates_dropped);
        return;
      }
      request_resend("Line Number is not Last Line Number+1");
      return;
    }
    if (star == std::string::npos) {
      request_resend("No Checksum with line number");
      return;
    }
    int given = -1;
    const std::string cs_text = line.substr(star + 1);
    auto [p, ec] = std::from_chars(cs_text.data(), cs_text.data() + cs_text.size(), given);
    if (ec != std::errc() || p != cs_text.data() + cs_text.size() ||
        given != checksum(std::string_view(line).substr(0, star))) {
      request_resend("checksum mismatch");
      return;
    }
    if (chance(f.resend_storm)) {
      count(&EmulatorCounts::storms);
      request_resend("checksum mismatch");
      const int echoes = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < echoes; ++k) request_resend("Line Number is not Last Line Number+1");
      return;
    }
    while (i < line.size() && line[i] == ' ') ++i;
    std::string body = line.substr(i, star - i);
    while (!body.empty() && body.back() == ' ') body.pop_back();
    if (m110 != std::string::npos) {
      const std::size_t arg = line.find(" N", m110);
      last_n = n;
      if (arg != std::string::npos && arg < star) {
        long v = 0;
        std::from_chars(line.data() + arg + 2, line.data() + star, v);
        last_n = v;
      }
    } else {
      last_n = n;
    }
    queue.push_back(std::move(body));
  };

  auto finish = [&](const std::string& command) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      executed_.push_back(command);
    }
    ++executed_count;
    const std::string word = command_word(command);
    if (word == "M105") {
      if (chance(f.lose_ok)) {
        count(&EmulatorCounts::lost_oks);
      } else {
        send(fmt::format("ok {}\n", temps()));
      }
    } else if (word == "M115") {
      send(fmt::format("FIRMWARE_NAME:{} SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin "
                       "PROTOCOL_VERSION:1.0 MACHINE_TYPE:rolypoly emulator EXTRUDER_COUNT:1\n",
                       config_.firmware_name));
      send("Cap:EMERGENCY_PARSER:1\n");
      send(fmt::format("Cap:AUTOREPORT_TEMP:{}\n", config_.autoreport_temp ? 1 : 0));
      send(fmt::format("Cap:ADVANCED_OK:{}\n", config_.advanced_ok ? 1 : 0));
      send_ok();
    } else {
      if (word == "M104" || word == "M109") hotend_target = word_value(command, 'S').value_or(0);
      if (word == "M140" || word == "M190") bed_target = word_value(command, 'S').value_or(0);
      if (word == "M109") hotend = hotend_target;
      if (word == "M190") bed = bed_target;
      if (word == "M155") autoreport_ms = word_value(command, 'S').value_or(0) * 1000.0;
      send_ok();
    }
    if (executed_count == reset_after) {
      reset_after = -1;
      count(&EmulatorCounts::resets);
      queue.clear();
      rx_ring.clear();
      line_buf.clear();
      last_n = 0;
      executing = false;
      send("start\n");
      send("echo: External Reset\n");
    }
    if (executed_count == fatal_after) {
      fatal_after = -1;
      count(&EmulatorCounts::fatal);
      kill();
    }
  };

  while (!stop_) {
    const double now = now_ms();
    bool progressed = false;

    // The firmware takes bytes from its receive buffer into lines while its queue has room.
    auto drain = [&] {
      while (static_cast<int>(queue.size()) < config_.command_buffer && !rx_ring.empty()) {
        const char c = rx_ring.front();
        rx_ring.erase(0, 1);
        if (c == '\n' || c == '\r') {
          std::string line;
          line.swap(line_buf);
          process_line(std::move(line));
        } else if (line_buf.size() < 200) {
          line_buf.push_back(c);
        }
      }
    };

    // The wire into the printer: at most baud/10 bytes a second, into a bounded buffer that
    // the firmware drains between bytes as long as its queue has room.
    {
      std::size_t allowed = 4096;
      if (bytes_per_ms > 0) {
        allowed = static_cast<std::size_t>(std::min(4096.0, (now - rx_clock) * bytes_per_ms));
      }
      if (allowed > 0) {
        char buf[4096];
        const ssize_t got = ::read(master_fd_, buf, allowed);
        if (got > 0) {
          progressed = true;
          for (ssize_t k = 0; k < got; ++k) {
            if (static_cast<int>(rx_ring.size()) < config_.rx_buffer_bytes) {
              rx_ring.push_back(buf[k]);
            } else {
              count(&EmulatorCounts::rx_overflow_bytes);
            }
            drain();
          }
        }
        if (bytes_per_ms > 0) {
          if (got > 0 && static_cast<std::size_t>(got) == allowed) {
            rx_clock += static_cast<double>(got) / bytes_per_ms;
          } else {
            rx_clock = now;  // the wire idled: no credit is banked
          }
        }
      }
    }

    for (bool again = true; again;) {
      again = false;
      drain();
      // Execute.
      if (!killed && !queue.empty()) {
        const double t = now_ms();
        if (!executing) {
          executing = true;
          exec_end = t + config_.command_time_ms;
          const std::string word = command_word(queue.front());
          heating = (word == "M109" || word == "M190") && config_.heat_time_ms > 0;
          if (heating) {
            exec_end += config_.heat_time_ms;
            next_report = t;
          }
          if (chance(f.busy)) {
            count(&EmulatorCounts::busy);
            exec_end += f.busy_ms;
            send("echo:busy: processing\n");
          }
        }
        if (heating && t >= next_report && t < exec_end) {
          next_report = t + std::min(1000.0, config_.heat_time_ms / 3.0 + 1);
          send(fmt::format("{} W:?\n", temps()));
        }
        if (t >= exec_end) {
          const std::string command = queue.front();
          queue.pop_front();
          executing = false;
          finish(command);
          progressed = again = true;
          if (executed_count == disconnect_after) {
            count(&EmulatorCounts::disconnects);
            ::close(master_fd_);
            master_fd_ = -1;
            return;
          }
        }
      }
    }

    if (autoreport_ms > 0 && now >= next_autoreport && !killed) {
      next_autoreport = now + autoreport_ms;
      send(fmt::format(" {}\n", temps()));
    }

    // The wire back to the host.
    while (!delayed.empty() && delayed.front().first <= now) {
      tx += delayed.front().second;
      delayed.pop_front();
    }
    if (!tx.empty()) {
      std::size_t allowed = tx.size();
      if (bytes_per_ms > 0) {
        allowed = std::min(allowed, static_cast<std::size_t>((now - tx_clock) * bytes_per_ms));
      }
      if (allowed > 0) {
        const ssize_t n = ::write(master_fd_, tx.data(), allowed);
        if (n > 0) {
          tx.erase(0, static_cast<std::size_t>(n));
          if (bytes_per_ms > 0) tx_clock += static_cast<double>(n) / bytes_per_ms;
          progressed = true;
        }
      }
    } else {
      tx_clock = now;
    }

    if (!progressed) {
      pollfd p{master_fd_, POLLIN, 0};
      const bool waiting_on_wire = bytes_per_ms > 0 || !tx.empty() || executing || !delayed.empty();
      const int r = ::poll(&p, 1, waiting_on_wire ? 0 : 1);
      if (r > 0 && (p.revents & POLLHUP)) {
        sleep_us(2000);  // no host has the port open
      } else if (waiting_on_wire) {
        sleep_us(100);
      }
    }
  }
}

}  // namespace rolypoly::printer
