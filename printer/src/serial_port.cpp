#include "printer/serial_port.h"

#include <asm/termbits.h>  // struct termios2, BOTHER: custom rates such as 250000
#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

// <termios.h> clashes with <asm/termbits.h>; the few calls we need go through ioctl.
struct StandardRate {
  int baud;
  unsigned code;
};
constexpr StandardRate kRates[] = {{9600, B9600},      {19200, B19200},   {38400, B38400},
                                   {57600, B57600},    {115200, B115200}, {230400, B230400},
                                   {460800, B460800},  {500000, B500000}, {921600, B921600},
                                   {1000000, B1000000}};

std::string errno_text() { return std::strerror(errno); }

// Raw 8N1, no flow control, custom or standard speed, HUPCL as asked.
Status configure_fd(int fd, int baud, bool hangup_on_close, bool is_pty) {
  struct termios2 tio {};
  if (ioctl(fd, TCGETS2, &tio) != 0) {
    return make_error(ErrorCode::kDevice,
                      fmt::format("cannot read the port settings: {}", errno_text()));
  }
  tio.c_iflag &= ~static_cast<tcflag_t>(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL |
                                        IXON | IXOFF | IXANY);
  tio.c_oflag &= ~static_cast<tcflag_t>(OPOST);
  tio.c_lflag &= ~static_cast<tcflag_t>(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS | CBAUD);
  tio.c_cflag |= CS8 | CREAD | CLOCAL;
  if (hangup_on_close) {
    tio.c_cflag |= HUPCL;
  } else {
    tio.c_cflag &= ~static_cast<tcflag_t>(HUPCL);
  }
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  unsigned code = BOTHER;
  for (const auto& r : kRates) {
    if (r.baud == baud) code = r.code;
  }
  tio.c_cflag |= code;
  tio.c_ispeed = tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0 && !is_pty) {
    return make_error(ErrorCode::kDevice,
                      fmt::format("cannot set {} baud: {}", baud, errno_text()));
  }
  return ok_status();
}

Status lock_fd(int fd, const std::string& path) {
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return make_error(
        ErrorCode::kDevice,
        fmt::format("{} is in use by another program (locked); close it there first", path));
  }
  if (ioctl(fd, TIOCEXCL) != 0) {
    return make_error(ErrorCode::kDevice,
                      fmt::format("cannot open {} exclusively: {}", path, errno_text()));
  }
  return ok_status();
}

Result<std::size_t> poll_read(int fd, char* buffer, std::size_t capacity, int timeout_ms,
                              const std::string& path) {
  pollfd p{fd, POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n < 0) {
    if (errno == EINTR) return std::size_t{0};
    return make_error(ErrorCode::kDevice, fmt::format("{}: poll failed: {}", path, errno_text()));
  }
  if (n == 0) return std::size_t{0};
  const ssize_t got = ::read(fd, buffer, capacity);
  if (got > 0) return static_cast<std::size_t>(got);
  if (got < 0 && (errno == EAGAIN || errno == EINTR)) return std::size_t{0};
  return make_error(ErrorCode::kDevice,
                    fmt::format("{} closed or unplugged{}", path,
                                got < 0 ? std::string(": ") + errno_text() : std::string()));
}

Status write_all(int fd, std::string_view bytes, int timeout_ms, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      return make_error(ErrorCode::kDevice,
                        fmt::format("{}: write failed: {}", path, errno_text()));
    }
    pollfd p{fd, POLLOUT, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) return make_error(ErrorCode::kTimeout, fmt::format("{}: write timed out", path));
    if (r < 0 && errno != EINTR) {
      return make_error(ErrorCode::kDevice, fmt::format("{}: poll failed: {}", path, errno_text()));
    }
    if (p.revents & (POLLERR | POLLHUP)) {
      return make_error(ErrorCode::kDevice, fmt::format("{} closed or unplugged", path));
    }
  }
  return ok_status();
}

class TermiosPort final : public SerialPort {
 public:
  TermiosPort(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  ~TermiosPort() override {
    // TIOCNXCL so that the next open (ours, after a resume) is not refused.
    ioctl(fd_, TIOCNXCL);
    ::close(fd_);
  }
  Result<std::size_t> read(char* buffer, std::size_t capacity, int timeout_ms) override {
    return poll_read(fd_, buffer, capacity, timeout_ms, path_);
  }
  Status write(std::string_view bytes, int timeout_ms) override {
    return write_all(fd_, bytes, timeout_ms, path_);
  }
  const std::string& path() const override { return path_; }
  const char* backend() const override { return "termios"; }

 private:
  std::string path_;
  int fd_;
};

class LibserialportPort final : public SerialPort {
 public:
  LibserialportPort(std::string path, sp_port* port, int fd)
      : path_(std::move(path)), port_(port), fd_(fd) {}
  ~LibserialportPort() override {
    ioctl(fd_, TIOCNXCL);
    sp_close(port_);
    sp_free_port(port_);
  }
  Result<std::size_t> read(char* buffer, std::size_t capacity, int timeout_ms) override {
    return poll_read(fd_, buffer, capacity, timeout_ms, path_);
  }
  Status write(std::string_view bytes, int timeout_ms) override {
    return write_all(fd_, bytes, timeout_ms, path_);
  }
  const std::string& path() const override { return path_; }
  const char* backend() const override { return "libserialport"; }

 private:
  std::string path_;
  sp_port* port_;
  int fd_;
};

Result<std::unique_ptr<SerialPort>> open_termios(const std::string& path,
                                                 const PortOptions& options) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return make_error(ErrorCode::kDevice, fmt::format("cannot open {}: {}", path, errno_text()));
  }
  if (options.exclusive) {
    Status s = lock_fd(fd, path);
    if (!s.ok()) {
      ::close(fd);
      return s.error();
    }
  }
  const bool is_pty = path.rfind("/dev/pts/", 0) == 0 || path.rfind("/tmp/", 0) == 0;
  Status s = configure_fd(fd, options.baud, options.hangup_on_close, is_pty);
  if (!s.ok()) {
    ioctl(fd, TIOCNXCL);
    ::close(fd);
    return s.error();
  }
  return std::unique_ptr<SerialPort>(new TermiosPort(path, fd));
}

Result<std::unique_ptr<SerialPort>> open_libserialport(const std::string& path,
                                                       const PortOptions& options) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) {
    return make_error(ErrorCode::kDevice,
                      fmt::format("{}: not a serial port libserialport knows", path));
  }
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    char* msg = sp_last_error_message();
    Error e =
        make_error(ErrorCode::kDevice, fmt::format("cannot open {}: {}", path, msg ? msg : "?"));
    sp_free_error_message(msg);
    sp_free_port(port);
    return e;
  }
  int fd = -1;
  sp_get_port_handle(port, &fd);
  auto fail = [&](const Status& s) -> Result<std::unique_ptr<SerialPort>> {
    sp_close(port);
    sp_free_port(port);
    return s.error();
  };
  if (options.exclusive) {
    Status s = lock_fd(fd, path);
    if (!s.ok()) return fail(s);
  }
  sp_set_bits(port, 8);
  sp_set_parity(port, SP_PARITY_NONE);
  sp_set_stopbits(port, 1);
  sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE);
  sp_set_dtr(port, SP_DTR_ON);
  // libserialport 0.1.1 sets the rate through termios, where 250000 needs termios2; set it
  // (and clear HUPCL, which it leaves on) ourselves on its descriptor.
  Status s = configure_fd(fd, options.baud, options.hangup_on_close, false);
  if (!s.ok()) {
    ioctl(fd, TIOCNXCL);
    return fail(s);
  }
  const int flags = fcntl(fd, F_GETFL);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  return std::unique_ptr<SerialPort>(new LibserialportPort(path, port, fd));
}

}  // namespace

bool is_standard_baud(int baud) {
  for (const auto& r : kRates) {
    if (r.baud == baud) return true;
  }
  return false;
}

Result<std::unique_ptr<SerialPort>> open_serial_port(const std::string& path,
                                                     const PortOptions& options,
                                                     PortBackend backend) {
  if (options.baud <= 0)
    return make_error(ErrorCode::kInvalidArgument, "the baud rate must be positive");
  if (backend == PortBackend::kAuto) {
    // libserialport 0.1.1 refuses pseudo-terminals (no /sys/class/tty entry): ask it first.
    sp_port* probe = nullptr;
    const bool known = sp_get_port_by_name(path.c_str(), &probe) == SP_OK &&
                               sp_get_port_transport(probe) != SP_TRANSPORT_NATIVE
                           ? true
                           : false;
    if (probe) sp_free_port(probe);
    backend = known ? PortBackend::kLibserialport : PortBackend::kTermios;
  }
  return backend == PortBackend::kLibserialport ? open_libserialport(path, options)
                                                : open_termios(path, options);
}

}  // namespace rolypoly::printer
