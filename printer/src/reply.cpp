#include "printer/reply.h"

#include <array>
#include <charconv>
#include <cstddef>

namespace rolypoly::printer {
namespace {

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    char a = s[i];
    char b = prefix[i];
    if (a >= 'A' && a <= 'Z') a = static_cast<char>(a - 'A' + 'a');
    if (b >= 'A' && b <= 'Z') b = static_cast<char>(b - 'A' + 'a');
    if (a != b) return false;
  }
  return true;
}

bool contains_nocase(std::string_view s, std::string_view needle) {
  if (needle.size() > s.size()) return false;
  for (std::size_t i = 0; i + needle.size() <= s.size(); ++i) {
    if (starts_with_nocase(s.substr(i), needle)) return true;
  }
  return false;
}

std::string_view skip_spaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

// Parses a non-negative decimal integer at the start of s; the whole token must be digits.
std::optional<long> parse_number_token(std::string_view s) {
  s = skip_spaces(s);
  std::size_t n = 0;
  while (n < s.size() && s[n] >= '0' && s[n] <= '9') ++n;
  if (n == 0 || n > 12) return std::nullopt;
  // Anything after the number other than spaces means the line is garbled.
  for (std::size_t i = n; i < s.size(); ++i) {
    if (s[i] != ' ' && s[i] != '\t') return std::nullopt;
  }
  long value = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + n, value);
  if (ec != std::errc()) return std::nullopt;
  return value;
}

std::optional<double> parse_double_at(std::string_view s) {
  s = skip_spaces(s);
  std::size_t n = 0;
  while (n < s.size() && ((s[n] >= '0' && s[n] <= '9') || s[n] == '.' || s[n] == '-')) ++n;
  if (n == 0) return std::nullopt;
  double value = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + n, value);
  if (ec != std::errc()) return std::nullopt;
  return value;
}

// Value after `key` ("T:" → "210.1 /210.0") and the optional "/target".
void read_pair(std::string_view s, std::optional<double>& value, std::optional<double>& target) {
  value = parse_double_at(s);
  if (!value) return;
  std::size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  while (i < s.size() && s[i] != ' ' && s[i] != '/') ++i;
  while (i < s.size() && s[i] == ' ') ++i;
  if (i < s.size() && s[i] == '/') target = parse_double_at(s.substr(i + 1));
}

// ADVANCED_OK fields: "ok N12 P15 B3".
void read_ok_fields(std::string_view rest, Reply& reply) {
  while (!rest.empty()) {
    rest = skip_spaces(rest);
    if (rest.size() < 2) break;
    const char key = rest.front();
    std::size_t n = 1;
    while (n < rest.size() && rest[n] >= '0' && rest[n] <= '9') ++n;
    const bool numeric = n > 1 && (n == rest.size() || rest[n] == ' ');
    if (numeric) {
      long v = 0;
      std::from_chars(rest.data() + 1, rest.data() + n, v);
      if (key == 'N') reply.number = v;
      if (key == 'P') reply.planner_free = static_cast<int>(v);
      if (key == 'B') reply.buffer_free = static_cast<int>(v);
    }
    while (n < rest.size() && rest[n] != ' ') ++n;
    rest.remove_prefix(n);
  }
}

bool is_fatal_text(std::string_view line) {
  static constexpr std::array<std::string_view, 9> kFatal = {
      "Printer halted", "kill() called",  "Printer stopped due to errors",
      "MAXTEMP",        "MINTEMP",        "Thermal Runaway",
      "Heating failed", "Emergency stop", "Killed"};
  for (auto f : kFatal) {
    if (contains_nocase(line, f)) return true;
  }
  return false;
}

}  // namespace

Temperatures parse_temperatures(std::string_view line) {
  Temperatures t;
  for (std::size_t i = 0; i + 2 <= line.size(); ++i) {
    const bool boundary = i == 0 || line[i - 1] == ' ';
    if (!boundary) continue;
    std::string_view rest = line.substr(i);
    if (!t.hotend_c && (rest.starts_with("T:") || rest.starts_with("T0:"))) {
      read_pair(rest.substr(rest[1] == ':' ? 2 : 3), t.hotend_c, t.hotend_target_c);
    } else if (!t.bed_c && rest.starts_with("B:")) {
      read_pair(rest.substr(2), t.bed_c, t.bed_target_c);
    }
  }
  return t;
}

Position parse_position(std::string_view line) {
  Position p;
  const std::size_t count = line.find("Count");
  if (count != std::string_view::npos) line = line.substr(0, count);
  for (std::size_t i = 0; i + 2 <= line.size(); ++i) {
    const bool boundary = i == 0 || line[i - 1] == ' ';
    if (!boundary || line[i + 1] != ':') continue;
    std::optional<double>* axis = nullptr;
    switch (line[i]) {
      case 'X':
        axis = &p.x_mm;
        break;
      case 'Y':
        axis = &p.y_mm;
        break;
      case 'Z':
        axis = &p.z_mm;
        break;
      case 'E':
        axis = &p.e_mm;
        break;
      default:
        break;
    }
    if (axis && !*axis) *axis = parse_double_at(line.substr(i + 2));
  }
  return p;
}

Reply parse_reply(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ')) {
    line.remove_suffix(1);
  }
  Reply reply;
  reply.text = line;
  std::string_view s = skip_spaces(line);
  if (s.empty()) return reply;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80 || (u < 0x20 && c != '\t')) {
      reply.kind = ReplyKind::kUnknown;  // garbled on the wire
      return reply;
    }
  }

  if (s == "ok" || s.starts_with("ok ")) {
    reply.kind = ReplyKind::kOk;
    std::string_view rest = s.substr(2);
    reply.temperatures = parse_temperatures(rest);
    if (!reply.temperatures.any()) read_ok_fields(rest, reply);
    return reply;
  }
  if (starts_with_nocase(s, "resend:") || starts_with_nocase(s, "rs ") ||
      starts_with_nocase(s, "rs:")) {
    std::string_view rest = skip_spaces(s.substr(starts_with_nocase(s, "resend:") ? 7 : 3));
    if (!rest.empty() && (rest.front() == 'N' || rest.front() == 'n')) rest.remove_prefix(1);
    if (auto n = parse_number_token(rest)) {
      reply.kind = ReplyKind::kResend;
      reply.number = *n;
    } else {
      reply.kind = ReplyKind::kUnknown;
    }
    return reply;
  }
  if (s == "start") {
    reply.kind = ReplyKind::kStart;
    return reply;
  }
  if (s.starts_with("!!") || (starts_with_nocase(s, "error:") && is_fatal_text(s)) ||
      (!starts_with_nocase(s, "echo:") && is_fatal_text(s))) {
    reply.kind = ReplyKind::kFatal;
    return reply;
  }
  if (starts_with_nocase(s, "error:")) {
    reply.kind = ReplyKind::kError;
    if (contains_nocase(s, "checksum mismatch")) {
      reply.error = ErrorKind::kChecksum;
    } else if (contains_nocase(s, "Line Number is not Last Line Number") ||
               contains_nocase(s, "expected line")) {
      reply.error = ErrorKind::kLineNumber;
    } else if (contains_nocase(s, "No Checksum with line number") ||
               contains_nocase(s, "Missing checksum")) {
      reply.error = ErrorKind::kNoChecksum;
    } else if (contains_nocase(s, "No Line Number with checksum")) {
      reply.error = ErrorKind::kNoLineNumber;
    } else {
      reply.error = ErrorKind::kOther;
    }
    if (const std::size_t at = s.rfind("Last Line:"); at != std::string_view::npos) {
      if (auto n = parse_number_token(s.substr(at + 10))) reply.last_line = *n;
    }
    return reply;
  }
  if (contains_nocase(s, "busy:") || s == "wait") {
    reply.kind = ReplyKind::kBusy;
    return reply;
  }
  if (s.starts_with("//")) {
    std::string_view rest = skip_spaces(s.substr(2));
    if (rest.starts_with("action:")) {
      reply.kind = ReplyKind::kAction;
      rest.remove_prefix(7);
      std::size_t n = 0;
      while (n < rest.size() && rest[n] != ' ') ++n;
      reply.name = rest.substr(0, n);
      reply.argument = skip_spaces(rest.substr(n));
      return reply;
    }
    reply.kind = ReplyKind::kEcho;
    return reply;
  }
  if (s.starts_with("FIRMWARE_NAME:")) {
    reply.kind = ReplyKind::kFirmware;
    std::string_view rest = s.substr(14);
    const std::size_t end = rest.find(" SOURCE_CODE_URL");
    reply.name = end == std::string_view::npos ? rest : rest.substr(0, end);
    return reply;
  }
  if (s.starts_with("Cap:")) {
    std::string_view rest = s.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0) {
      reply.kind = ReplyKind::kUnknown;
      return reply;
    }
    reply.kind = ReplyKind::kCapability;
    reply.name = rest.substr(0, colon);
    reply.flag = rest.substr(colon + 1) == "1";
    return reply;
  }
  if (starts_with_nocase(s, "echo:")) {
    reply.kind = ReplyKind::kEcho;
    return reply;
  }
  reply.temperatures = parse_temperatures(s);
  if (reply.temperatures.any()) {
    reply.kind = ReplyKind::kTemperature;
    return reply;
  }
  reply.kind = ReplyKind::kUnknown;
  return reply;
}

}  // namespace rolypoly::printer
