#pragma once
// One line of G-code, parsed: the command word (G1, M862.3, T0, or a Klipper-style extended
// command such as EXCLUDE_OBJECT_START), its parameters, the optional line number and
// checksum of the serial protocol, and the comment.
//
// Safe for untrusted input: parse_gcode_line never throws, never allocates, never reads
// outside `text`, and turns anything it does not understand into kError with a column.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rolypoly::gcode {

enum class LineKind {
  kEmpty,     // blank, or only a comment
  kCommand,   // a letter and a number: G1, M83, T0, M862.3
  kExtended,  // an upper-case word: START_PRINT, EXCLUDE_OBJECT_START NAME=cube
  kError,     // malformed: see `error` and `error_column`
};

struct GcodeLine {
  LineKind kind = LineKind::kEmpty;
  char letter = 0;   // upper-case command letter: 'G', 'M', 'T', ...
  int number = -1;   // 1 in G1
  int subcode = -1;  // 3 in M862.3; -1 when absent

  std::optional<std::int64_t> line_number;  // N123
  std::optional<int> checksum;              // *57
  bool checksum_ok = false;                 // XOR of the bytes before '*' equals checksum

  // Views into the parsed text: valid while that text lives.
  std::string_view comment;  // after the first ';', trimmed; empty when none
  std::string_view text;     // free text of M117-like commands, arguments of extended ones
  std::string_view name;     // the word of an extended command

  const char* error = nullptr;   // static message when kind == kError
  std::size_t error_column = 0;  // 1-based column of the offending byte

  // Parameters, by upper-case letter. A letter may be present without a numeric value
  // ("G28 X Y", or a quoted string as in M862.3 P "MK3S").
  std::uint32_t present = 0;
  std::uint32_t numeric = 0;
  std::array<double, 26> values{};

  bool is(char l, int n) const { return kind == LineKind::kCommand && letter == l && number == n; }
  bool has(char l) const { return (present >> index(l)) & 1u; }
  bool has_value(char l) const { return (numeric >> index(l)) & 1u; }
  // The numeric value, or `fallback` when absent or without a number.
  double value_or(char l, double fallback) const {
    return has_value(l) ? values[index(l)] : fallback;
  }
  std::optional<double> value(char l) const {
    if (!has_value(l)) return std::nullopt;
    return values[index(l)];
  }

 private:
  static unsigned index(char l) { return static_cast<unsigned>(l - 'A') % 26u; }
};

// Parses one line, without its line terminator (a trailing '\r' is ignored). Numbers are
// decimal without exponent ("X1E2" is X=1, E=2), locale-independent; lower-case letters
// are read as upper case; parenthesised comments are skipped. Values are finite.
GcodeLine parse_gcode_line(std::string_view text);

// The same into `out`, reused line after line: every field is reset except `values`, whose
// entries are only meaningful where `numeric` says so.
void parse_gcode_line(std::string_view text, GcodeLine& out);

}  // namespace rolypoly::gcode
