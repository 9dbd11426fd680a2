#pragma once
// Classification of one line a printer sent. Safe for untrusted input: never throws, never
// reads outside the view; garbage classifies as kUnknown.

#include <optional>
#include <string_view>

namespace rolypoly::printer {

struct Temperatures {
  std::optional<double> hotend_c, hotend_target_c;
  std::optional<double> bed_c, bed_target_c;
  bool any() const { return hotend_c.has_value() || bed_c.has_value(); }
};

enum class ReplyKind {
  kEmpty,
  kOk,           // "ok", "ok N12 P15 B3", "ok T:20 /0 B:20 /0"
  kResend,       // "Resend: 12", "Resend:12", "rs 12", "rs N12"
  kError,        // a recoverable "Error:" (checksum, line number), usually before a resend
  kFatal,        // the printer halted: kill(), MAXTEMP, thermal runaway, ...
  kBusy,         // "echo:busy: processing" and other busy states
  kTemperature,  // a temperature report without ok (auto-report or heat-up wait)
  kStart,        // "start": the firmware booted
  kAction,       // "//action:pause" and friends
  kFirmware,     // "FIRMWARE_NAME:..." (M115)
  kCapability,   // "Cap:NAME:0/1" (M115)
  kEcho,         // "echo:..." (including "echo:Unknown command:")
  kUnknown,
};

enum class ErrorKind { kNone, kChecksum, kLineNumber, kNoChecksum, kNoLineNumber, kOther };

struct Reply {
  ReplyKind kind = ReplyKind::kEmpty;
  std::string_view text;  // the line without its line ending
  long number = -1;       // kResend: the line asked for; kOk: N of ADVANCED_OK, else -1
  int planner_free = -1;  // ADVANCED_OK P
  int buffer_free = -1;   // ADVANCED_OK B
  ErrorKind error = ErrorKind::kNone;
  long last_line = -1;  // kError: the "Last Line: <n>" the firmware names, else -1
  Temperatures temperatures;
  std::string_view name;      // kAction: "pause"; kCapability: "AUTOREPORT_TEMP"; kFirmware: name
  std::string_view argument;  // kAction: what follows the name ("prompt_begin M0 Stop")
  bool flag = false;          // kCapability: enabled
};

Reply parse_reply(std::string_view line);

// Reads " T:210.1 /210.0 B:60.2 /60.0 @:0" anywhere in a line; empty when none.
Temperatures parse_temperatures(std::string_view line);

// M114's answer, "X:10.00 Y:20.00 Z:0.30 E:1.23 Count X:800 Y:1600 Z:120": the axes before
// "Count" (the stepper counts after it are not millimetres). Empty when the line has none.
struct Position {
  std::optional<double> x_mm, y_mm, z_mm, e_mm;
  bool any() const { return x_mm || y_mm || z_mm || e_mm; }
};
Position parse_position(std::string_view line);

}  // namespace rolypoly::printer
