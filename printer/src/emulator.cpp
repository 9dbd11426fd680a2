#include "printer/emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <optional>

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
// never a line end, '*', ';', '(' or 'N'.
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

MarlinModel::MarlinModel(const EmulatorConfig& config)
    : config_(config),
      rng_(config.seed),
      reset_after_(config.faults.reset_after),
      disconnect_after_(config.faults.disconnect_after),
      fatal_after_(config.faults.fatal_after) {}

bool MarlinModel::chance(double p) {
  return p > 0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

std::string MarlinModel::temperatures() const {
  return fmt::format("T:{:.1f} /{:.1f} B:{:.1f} /{:.1f} @:0 B@:0", hotend_, hotend_target_, bed_,
                     bed_target_);
}

void MarlinModel::send(std::string s, double now) {
  if (s.size() > 1 && chance(config_.faults.corrupt_to_host)) {
    s[rng_() % (s.size() - 1)] = static_cast<char>(0x80 | (rng_() & 0x7f));
    ++counts_.corrupt_to_host;
  }
  delayed_.emplace_back(now + config_.reply_latency_ms, std::move(s));
}

void MarlinModel::send_ok(double now) {
  if (chance(config_.faults.lose_ok)) {
    ++counts_.lost_oks;
    return;
  }
  const int free_slots = config_.command_buffer - static_cast<int>(queue_.size());
  send(config_.advanced_ok ? fmt::format("ok N{} P15 B{}\n", last_n_, free_slots)
                           : std::string("ok\n"),
       now);
}

void MarlinModel::request_resend(const char* why, double now) {
  // Marlin empties its receive buffer: lines sent ahead vanish.
  rx_ring_.clear();
  line_buf_.clear();
  ++counts_.errors_sent;
  send(fmt::format("Error:{}, Last Line: {}\n", why, last_n_), now);
  send(fmt::format("Resend: {}\n", last_n_ + 1), now);
  if (config_.ok_after_resend) send("ok\n", now);
}

void MarlinModel::kill(double now) {
  killed_ = true;
  send("Error:Printer halted. kill() called!\n", now);
}

void MarlinModel::receive(std::string_view bytes, double now) {
  for (char c : bytes) {
    if (static_cast<int>(rx_ring_.size()) < config_.rx_buffer_bytes) {
      rx_ring_.push_back(c);
    } else {
      ++counts_.rx_overflow_bytes;
    }
    drain(now);
  }
}

void MarlinModel::drain(double now) {
  while (static_cast<int>(queue_.size()) < config_.command_buffer && !rx_ring_.empty() &&
         !disconnected_) {
    const char c = rx_ring_.front();
    rx_ring_.erase(0, 1);
    if (c == '\n' || c == '\r') {
      std::string line;
      line.swap(line_buf_);
      process_line(std::move(line), now);
    } else if (line_buf_.size() < 200) {
      line_buf_.push_back(c);
    }
  }
}

void MarlinModel::process_line(std::string line, double now) {
  const EmulatorFaults& f = config_.faults;
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  std::size_t start = 0;
  while (start < line.size() && line[start] == ' ') ++start;
  line.erase(0, start);
  if (line.empty()) return;
  if (line.find("M112") != std::string::npos) {  // the emergency parser acts at once
    executed_.push_back("M112");
    kill(now);
    return;
  }
  if (killed_) return;
  const std::size_t star = line.rfind('*');
  if (line[0] == 'N' && star != std::string::npos && star > 1 && chance(f.corrupt_to_printer)) {
    const std::size_t pos = 1 + rng_() % (star - 1);
    line[pos] = mutate(line[pos], rng_);
    ++counts_.corrupt_to_printer;
  }
  if (line[0] != 'N') {
    if (star != std::string::npos) {
      request_resend("No Line Number with checksum", now);  // Prusa's check
      return;
    }
    queue_.push_back(line);
    return;
  }
  long n = 0;
  std::size_t i = 1;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') n = n * 10 + (line[i++] - '0');
  const std::size_t m110 = line.find("M110");
  // Marlin's order: the line number first, then the checksum.
  if (m110 == std::string::npos && n != last_n_ + 1) {
    if (config_.drop_repeats && (n == last_n_ || n == last_n_ - 1)) {
      ++counts_.duplicates_dropped;
      return;
    }
    request_resend("Line Number is not Last Line Number+1", now);
    return;
  }
  if (star == std::string::npos) {
    request_resend("No Checksum with line number", now);
    return;
  }
  int given = -1;
  const std::string cs_text = line.substr(star + 1);
  auto [p, ec] = std::from_chars(cs_text.data(), cs_text.data() + cs_text.size(), given);
  if (ec != std::errc() || p != cs_text.data() + cs_text.size() ||
      given != checksum(std::string_view(line).substr(0, star))) {
    request_resend("checksum mismatch", now);
    return;
  }
  if (chance(f.resend_storm)) {
    ++counts_.storms;
    request_resend("checksum mismatch", now);
    const int echoes = 1 + static_cast<int>(rng_() % 3);
    for (int k = 0; k < echoes; ++k) request_resend("Line Number is not Last Line Number+1", now);
    return;
  }
  while (i < line.size() && line[i] == ' ') ++i;
  std::string body = line.substr(i, star - i);
  while (!body.empty() && body.back() == ' ') body.pop_back();
  last_n_ = n;
  if (m110 != std::string::npos) {
    // M110 N<x> sets the number; Marlin finds it anywhere in the line.
    const std::size_t arg = line.find(" N", m110);
    if (arg != std::string::npos && arg < star) {
      long v = 0;
      std::from_chars(line.data() + arg + 2, line.data() + star, v);
      last_n_ = v;
    }
  }
  queue_.push_back(std::move(body));
}

void MarlinModel::finish(const std::string& command, double now) {
  executed_.push_back(command);
  ++executed_count_;
  const std::string word = command_word(command);
  if (word == "M105") {
    if (chance(config_.faults.lose_ok)) {
      ++counts_.lost_oks;
    } else {
      send(fmt::format("ok {}\n", temperatures()), now);
    }
  } else if (word == "M115") {
    send(fmt::format("FIRMWARE_NAME:{} SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin "
                     "PROTOCOL_VERSION:1.0 MACHINE_TYPE:rolypoly emulator EXTRUDER_COUNT:1\n",
                     config_.firmware_name),
         now);
    send("Cap:EMERGENCY_PARSER:1\n", now);
    send(fmt::format("Cap:AUTOREPORT_TEMP:{}\n", config_.autoreport_temp ? 1 : 0), now);
    send(fmt::format("Cap:ADVANCED_OK:{}\n", config_.advanced_ok ? 1 : 0), now);
    send_ok(now);
  } else {
    if (word == "M104" || word == "M109") hotend_target_ = word_value(command, 'S').value_or(0);
    if (word == "M140" || word == "M190") bed_target_ = word_value(command, 'S').value_or(0);
    if (word == "M109") hotend_ = hotend_target_;
    if (word == "M190") bed_ = bed_target_;
    if (word == "M155") autoreport_ms_ = word_value(command, 'S').value_or(0) * 1000.0;
    send_ok(now);
  }
  if (executed_count_ == reset_after_) {
    reset_after_ = -1;
    ++counts_.resets;
    queue_.clear();
    rx_ring_.clear();
    line_buf_.clear();
    last_n_ = 0;
    executing_ = false;
    autoreport_ms_ = 0;
    send("start\n", now);
    send("echo: External Reset\n", now);
  }
  if (executed_count_ == fatal_after_) {
    fatal_after_ = -1;
    ++counts_.fatal;
    kill(now);
  }
  if (executed_count_ == disconnect_after_) {
    disconnect_after_ = -1;
    ++counts_.disconnects;
    disconnected_ = true;
  }
}

bool MarlinModel::step(double now) {
  if (disconnected_) return false;
  bool progressed = false;
  for (bool again = true; again && !disconnected_;) {
    again = false;
    drain(now);
    if (killed_ || queue_.empty()) break;
    if (!executing_) {
      executing_ = true;
      exec_end_ = now + config_.command_time_ms;
      const std::string word = command_word(queue_.front());
      heating_ = (word == "M109" || word == "M190") && config_.heat_time_ms > 0;
      if (heating_) {
        exec_end_ += config_.heat_time_ms;
        next_report_ = now;
      }
      if (chance(config_.faults.busy)) {
        ++counts_.busy;
        exec_end_ += config_.faults.busy_ms;
        send("echo:busy: processing\n", now);
      }
    }
    if (heating_ && now >= next_report_ && now < exec_end_) {
      next_report_ = now + std::min(1000.0, config_.heat_time_ms / 3.0 + 1);
      send(fmt::format("{} W:?\n", temperatures()), now);
    }
    if (now >= exec_end_) {
      const std::string command = queue_.front();
      queue_.pop_front();
      executing_ = false;
      finish(command, now);
      progressed = again = true;
    }
  }
  if (autoreport_ms_ > 0 && now >= next_autoreport_ && !killed_) {
    next_autoreport_ = now + autoreport_ms_;
    send(fmt::format(" {}\n", temperatures()), now);
  }
  return progressed;
}

std::string MarlinModel::take_output(double now) {
  std::string out;
  while (!delayed_.empty() && delayed_.front().first <= now) {
    out += delayed_.front().second;
    delayed_.pop_front();
  }
  return out;
}

Emulator::Emulator(EmulatorConfig config) : config_(std::move(config)), model_(config_) {}

Emulator::~Emulator() { stop(); }

Status Emulator::start() {
  master_fd_ = posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0 || grantpt(master_fd_) != 0 || unlockpt(master_fd_) != 0) {
    return {StatusCode::kDevice,
            fmt::format("cannot open a pseudo-terminal: {}", std::strerror(errno))};
  }
  char name[128];
  if (ptsname_r(master_fd_, name, sizeof name) != 0) return {StatusCode::kDevice, "ptsname failed"};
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
  return model_.executed();
}

EmulatorCounts Emulator::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_.counts();
}

void Emulator::run() {
  const double bytes_per_ms = config_.baud > 0 ? config_.baud / 10.0 / 1000.0 : 0.0;
  double rx_clock = now_ms(), tx_clock = now_ms();
  std::string tx;
  while (!stop_) {
    const double now = now_ms();
    bool progressed = false;
    bool busy = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // The wire into the printer: at most baud/10 bytes a second.
      std::size_t allowed = 4096;
      if (bytes_per_ms > 0) {
        allowed = static_cast<std::size_t>(std::min(4096.0, (now - rx_clock) * bytes_per_ms));
      }
      if (allowed > 0) {
        char buf[4096];
        const ssize_t got = ::read(master_fd_, buf, allowed);
        if (got > 0) {
          progressed = true;
          model_.receive(std::string_view(buf, static_cast<std::size_t>(got)), now);
        }
        if (bytes_per_ms > 0) {
          if (got > 0 && static_cast<std::size_t>(got) == allowed) {
            rx_clock += static_cast<double>(got) / bytes_per_ms;
          } else {
            rx_clock = now;  // the wire idled: no credit is banked
          }
        }
      }
      progressed |= model_.step(now);
      tx += model_.take_output(now);
      busy = model_.busy();
      if (model_.disconnected()) {
        ::close(master_fd_);
        master_fd_ = -1;
        return;
      }
    }
    // The wire back to the host.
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
      const bool waiting = bytes_per_ms > 0 || !tx.empty() || busy;
      const int r = ::poll(&p, 1, waiting ? 0 : 1);
      if (r > 0 && (p.revents & POLLHUP)) {
        sleep_us(2000);  // no host has the port open
      } else if (waiting) {
        sleep_us(100);
      }
    }
  }
}

}  // namespace rolypoly::printer
