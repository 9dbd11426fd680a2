// The Marlin model on a pseudo-terminal, in real time: the wire's speed each way, the
// printer's thread, and re-enumeration behind a stable link.
#include "printer/emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void sleep_us(long us) {
  timespec ts{us / 1000000, (us % 1000000) * 1000};
  nanosleep(&ts, nullptr);
}

}  // namespace

Emulator::Emulator(EmulatorConfig config) : config_(std::move(config)), model_(config_) {}

Emulator::~Emulator() { stop(); }

Status Emulator::open_pty() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0) {
    if (fd >= 0) ::close(fd);
    return make_error(ErrorCode::kDevice,
                      fmt::format("cannot open a pseudo-terminal: {}", std::strerror(errno)));
  }
  char name[128];
  if (ptsname_r(fd, name, sizeof name) != 0) {
    ::close(fd);
    return make_error(ErrorCode::kDevice, "ptsname failed");
  }
  termios tio{};
  tcgetattr(fd, &tio);
  cfmakeraw(&tio);
  tcsetattr(fd, TCSANOW, &tio);
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  // A host the test forks must not inherit the printer's end: closing it would not hang up.
  fcntl(fd, F_SETFD, FD_CLOEXEC);
  if (!config_.link_path.empty()) {
    // Replace the link in one step, as udev does: a host never sees it missing half-way.
    const std::string tmp = config_.link_path + ".new";
    ::unlink(tmp.c_str());
    if (::symlink(name, tmp.c_str()) != 0 ||
        ::rename(tmp.c_str(), config_.link_path.c_str()) != 0) {
      ::close(fd);
      return make_error(
          ErrorCode::kDevice,
          fmt::format("cannot link {} to {}: {}", config_.link_path, name, std::strerror(errno)));
    }
  }
  master_fd_ = fd;
  std::lock_guard<std::mutex> lock(mutex_);
  slave_path_ = name;
  return ok_status();
}

Status Emulator::start() {
  Status s = open_pty();
  if (!s.ok()) return s;
  thread_ = std::thread([this] { run(); });
  return ok_status();
}

std::string Emulator::port_path() const {
  if (!config_.link_path.empty()) return config_.link_path;
  std::lock_guard<std::mutex> lock(mutex_);
  return slave_path_;
}

std::map<std::string, std::string> Emulator::sd_files() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_.sd_files();
}

void Emulator::put_sd_file(const std::string& name, std::string content) {
  std::lock_guard<std::mutex> lock(mutex_);
  model_.put_sd_file(name, std::move(content));
}

void Emulator::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_fd_ >= 0) ::close(master_fd_);
  master_fd_ = -1;
  if (!config_.link_path.empty()) ::unlink(config_.link_path.c_str());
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
        // Unplugged: udev removes the by-id link before anything else can take the old name.
        if (!config_.link_path.empty()) ::unlink(config_.link_path.c_str());
        ::close(master_fd_);
        master_fd_ = -1;
        if (!model_.reenumerating()) return;
      }
    }
    if (master_fd_ < 0) {
      // Re-plugged: gone for a while, then back on a new pseudo-terminal, freshly booted.
      tx.clear();
      sleep_us(static_cast<long>(config_.reenumerate_delay_ms) * 1000);
      if (!open_pty().ok()) return;
      std::lock_guard<std::mutex> lock(mutex_);
      model_.reconnected();
      model_.reboot(now_ms());
      rx_clock = tx_clock = now_ms();
      continue;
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
