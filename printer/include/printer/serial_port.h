#pragma once
// A serial port behind a small interface. Two backends: POSIX termios (pseudo-terminals,
// Klipper's /tmp/printer, anything libserialport refuses) and libserialport (USB and
// native UARTs). Both open exclusively (TIOCEXCL and flock) and leave DTR alone on close,
// so closing does not reboot an Arduino-style board, unless asked.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "core/result.h"

namespace rolypoly::printer {

struct PortOptions {
  int baud = 115200;
  bool hangup_on_close = false;  // drop DTR on close (resets most boards)
  bool exclusive = true;         // refuse a port another program holds
};

enum class PortBackend { kAuto, kTermios, kLibserialport };

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Reads what is available, waiting at most timeout_ms; 0 bytes on timeout. A closed or
  // unplugged port is a kDevice error.
  virtual Result<std::size_t> read(char* buffer, std::size_t capacity, int timeout_ms) = 0;
  // Writes all bytes or fails (kDevice, or kTimeout after timeout_ms without progress).
  virtual Status write(std::string_view bytes, int timeout_ms = 5000) = 0;
  virtual const std::string& path() const = 0;
  virtual const char* backend() const = 0;
};

// kAuto: libserialport for ports it knows (USB, native), termios for the rest (pty).
Result<std::unique_ptr<SerialPort>> open_serial_port(const std::string& path,
                                                     const PortOptions& options,
                                                     PortBackend backend = PortBackend::kAuto);

// The termios speed for a standard rate; 250000 and other custom rates use termios2.
bool is_standard_baud(int baud);

}  // namespace rolypoly::printer
