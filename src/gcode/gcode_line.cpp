#include "gcode/gcode_line.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <cstring>

#include "core/text.h"

namespace rolypoly::gcode {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
// The digit's value, or more than 9 for any other byte.
unsigned digit_value(char c) { return static_cast<unsigned>(static_cast<unsigned char>(c)) - '0'; }
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }
bool is_lower(char c) { return c >= 'a' && c <= 'z'; }
bool is_letter(char c) { return is_upper(c) || is_lower(c); }
char to_upper(char c) { return is_lower(c) ? static_cast<char>(c - 'a' + 'A') : c; }

// Commands whose argument is free text (Marlin): select/write/delete files, messages.
bool takes_text(char letter, int number) {
  if (letter != 'M') return false;
  switch (number) {
    case 23:
    case 28:
    case 30:
    case 32:
    case 33:
    case 117:
    case 118:
    case 928:
      return true;
    default:
      return false;
  }
}

// Values beyond this are not G-code a printer could execute; refusing them keeps every
// later sum finite.
constexpr double kMaxMagnitude = 1e12;

// Writes straight into the caller's GcodeLine (no copy of its 26 values per line).
struct Parser {
  std::string_view s;
  GcodeLine& out;
  std::size_t i = 0;

  bool fail(const char* message, std::size_t at) {
    out.kind = LineKind::kError;
    out.error = message;
    out.error_column = at + 1;
    return false;
  }

  void skip_spaces() {
    while (i < s.size()) {
      if (is_space(s[i])) {
        ++i;
      } else if (s[i] == '(') {  // (parenthesised comment)
        while (i < s.size() && s[i] != ')') ++i;
        if (i < s.size()) ++i;
      } else {
        break;
      }
    }
  }

  // [+-]? digits [. digits] with at least one digit; no exponent. The scan works on locals (not
  // the members, which stores through `out` would make the compiler reload): it is the larger
  // part of a line's parse.
  bool number(double& value) {
    const char* const b = s.data();
    const std::size_t n = s.size();
    std::size_t k = i;
    bool negative = false;
    if (k < n && (b[k] == '+' || b[k] == '-')) {
      negative = b[k] == '-';
      ++k;
    }
    const std::size_t digits_start = k;
    // At most 16 digits are taken here: a 16th leaves the fast path.
    std::uint64_t mantissa = 0;
    unsigned d = 0;
    for (const std::size_t stop = std::min(n, k + 16); k < stop && (d = digit_value(b[k])) <= 9;
         ++k)
      mantissa = mantissa * 10 + d;
    std::size_t digits = k - digits_start, fraction_digits = 0;
    if (digits <= 15 && k < n && b[k] == '.') {
      const std::size_t fraction_start = ++k;
      for (const std::size_t stop = std::min(n, k + 16 - digits);
           k < stop && (d = digit_value(b[k])) <= 9; ++k)
        mantissa = mantissa * 10 + d;
      fraction_digits = k - fraction_start;
      digits += fraction_digits;
    }
    double v = 0.0;
    if (digits <= 15 && (k >= n || (!is_digit(b[k]) && b[k] != '.'))) {
      if (digits == 0) return false;
      // Clinger's fast path: an integer below 2^53 divided by an exact power of ten is
      // correctly rounded (W. D. Clinger, "How to read floating point numbers accurately",
      // PLDI 1990).
      static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                          1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
      v = static_cast<double>(mantissa) / kPow10[fraction_digits];
    } else {
      // Long numbers: finish the scan and let fast_float round them.
      while (k < n && is_digit(b[k])) ++k;
      if (k < n && b[k] == '.') {
        ++k;
        while (k < n && is_digit(b[k])) ++k;
      }
      const auto r =
          fast_float::from_chars(b + digits_start, b + k, v, fast_float::chars_format::fixed);
      if (r.ptr != b + k) return false;
    }
    if (!(v <= kMaxMagnitude)) return false;
    value = negative ? -v : v;
    i = k;
    return true;
  }

  // The common line, most of a sliced file: G<n> and then " <LETTER><number>" to its end,
  // nothing else (no comment, checksum, quote, parenthesis, lower case, tab, '\r' or second
  // space). Parsed exactly as parse() would; false for any other line, with `out` unchanged but
  // for entries of `values`, which parse() then rewrites where it finds numbers.
  bool fast_command() {
    const char* const b = s.data();
    const std::size_t n = s.size();
    if (n < 2 || b[0] != 'G') return false;
    std::size_t k = 1;
    unsigned command = 0, d = 0;
    for (; k < n && k < 7 && (d = digit_value(b[k])) <= 9; ++k) command = command * 10 + d;
    if (k == 1 || command > 100000 || (k < n && b[k] != ' ')) return false;
    std::uint32_t present = 0;
    while (k < n) {
      // b[k] is the space before a parameter.
      if (k + 1 >= n || !is_upper(b[k + 1])) return false;
      const unsigned bit = static_cast<unsigned>(b[k + 1] - 'A');
      i = k + 2;
      double v = 0.0;
      if (!number(v)) return false;
      k = i;
      if (k < n && b[k] != ' ') return false;
      present |= 1u << bit;
      out.values[bit] = v;
    }
    out.kind = LineKind::kCommand;
    out.letter = 'G';
    out.number = static_cast<int>(command);
    out.present = out.numeric = present;
    return true;
  }

  bool unsigned_integer(std::int64_t& value) {
    const std::size_t start = i;
    value = 0;
    while (i < s.size() && is_digit(s[i])) {
      if (value > 100'000'000'000'000LL) return false;
      value = value * 10 + (s[i] - '0');
      ++i;
    }
    return i > start;
  }

  // Where the command part ends: the first ';' outside a quoted string. Also finds the
  // checksum '*' (the last one outside quotes, followed by digits and spaces only).
  std::size_t command_end(std::size_t& star) const {
    star = std::string_view::npos;
    const char* const b = s.data();
    const void* semi = std::memchr(b, ';', s.size());
    std::size_t end =
        semi ? static_cast<std::size_t>(static_cast<const char*>(semi) - b) : s.size();
    // Quoted strings are rare (M862.3 P "MK3S"): only then scan byte by byte.
    if (end > 0 && std::memchr(b, '"', end) != nullptr) {
      bool quoted = false;
      end = s.size();
      for (std::size_t k = 0; k < s.size(); ++k) {
        const char c = s[k];
        if (c == '"') quoted = !quoted;
        if (quoted) continue;
        if (c == ';') {
          end = k;
          break;
        }
        if (c == '*') star = k;
      }
      return end;
    }
    if (end > 0) {
      // The checksum is the last '*'.
      for (const void* p = std::memchr(b, '*', end); p != nullptr;) {
        star = static_cast<std::size_t>(static_cast<const char*>(p) - b);
        p = std::memchr(b + star + 1, '*', end - star - 1);
      }
    }
    return end;
  }

  bool parse() {
    // A trailing '\r' (CRLF files) is not part of the line.
    while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);

    std::size_t star = std::string_view::npos;
    const std::size_t end = command_end(star);
    if (end < s.size()) out.comment = trim(s.substr(end + 1));

    std::size_t body_end = end;
    if (star != std::string_view::npos && star < end) {
      std::size_t k = star + 1;
      int sum = 0;
      std::size_t digits = 0;
      while (k < end && is_digit(s[k]) && digits < 4) sum = sum * 10 + (s[k] - '0'), ++k, ++digits;
      std::size_t rest = k;
      while (rest < end && is_space(s[rest])) ++rest;
      if (digits > 0 && rest == end) {
        unsigned char x = 0;
        for (std::size_t b = 0; b < star; ++b) x ^= static_cast<unsigned char>(s[b]);
        out.checksum = sum;
        out.checksum_ok = x == sum;
        body_end = star;
      }
    }
    s = s.substr(0, body_end);

    skip_spaces();
    if (i >= s.size()) return true;  // empty or comment only

    // Optional line number of the serial protocol.
    if ((s[i] == 'N' || s[i] == 'n') && i + 1 < s.size() && is_digit(s[i + 1])) {
      ++i;
      std::int64_t n = 0;
      if (!unsigned_integer(n)) return fail("line number too large", i);
      out.line_number = n;
      skip_spaces();
      if (i >= s.size()) return true;
    }

    const std::size_t word_start = i;
    const char c = s[i];
    if (c == '_') return extended(word_start);  // Klipper's _MACROS
    if (!is_letter(c)) {
      if (static_cast<unsigned char>(c) >= 0x80 || static_cast<unsigned char>(c) < 0x20) {
        return fail("not G-code text (binary or non-ASCII byte)", i);
      }
      return fail("expected a command such as G1 or M104", i);
    }
    if (i + 1 < s.size() && is_digit(s[i + 1])) return command(word_start);
    return extended(word_start);
  }

  bool command(std::size_t word_start) {
    out.kind = LineKind::kCommand;
    out.letter = to_upper(s[i]);
    ++i;
    std::int64_t n = 0;
    if (!unsigned_integer(n) || n > 100000) return fail("command number out of range", word_start);
    out.number = static_cast<int>(n);
    if (i < s.size() && s[i] == '.' && i + 1 < s.size() && is_digit(s[i + 1])) {
      ++i;
      std::int64_t sub = 0;
      if (!unsigned_integer(sub) || sub > 100000) return fail("subcode out of range", i);
      out.subcode = static_cast<int>(sub);
    }
    if (i < s.size() && !is_space(s[i]) && !is_letter(s[i]) && s[i] != '(') {
      return fail("unexpected character after the command number", i);
    }
    if (takes_text(out.letter, out.number)) {
      out.text = trim(s.substr(i));
      return true;
    }
    return parameters();
  }

  bool parameters() {
    for (;;) {
      skip_spaces();
      if (i >= s.size()) return true;
      const char c = s[i];
      if (!is_letter(c)) {
        if (static_cast<unsigned char>(c) >= 0x80 || static_cast<unsigned char>(c) < 0x20) {
          return fail("not G-code text (binary or non-ASCII byte)", i);
        }
        return fail("expected a parameter letter", i);
      }
      const unsigned bit = static_cast<unsigned>(to_upper(c) - 'A');
      ++i;
      out.present |= 1u << bit;
      // PrusaSlicer writes M862.3 P "MK3S": a string after spaces belongs to the letter.
      std::size_t after = i;
      while (after < s.size() && is_space(s[after])) ++after;
      if (after < s.size() && s[after] == '"') i = after;
      if (i < s.size() && s[i] == '"') {  // quoted string, "" is an escaped quote
        ++i;
        for (;;) {
          if (i >= s.size()) return fail("unterminated string", i);
          if (s[i] == '"') {
            if (i + 1 < s.size() && s[i + 1] == '"') {
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          ++i;
        }
        continue;
      }
      const std::size_t value_start = i;
      double v = 0.0;
      if (number(v)) {
        out.numeric |= 1u << bit;
        out.values[bit] = v;
        if (i < s.size() && !is_space(s[i]) && !is_letter(s[i]) && s[i] != '(') {
          return fail("malformed number", value_start);
        }
      } else if (i < s.size() && !is_space(s[i]) && !is_letter(s[i]) && s[i] != '(') {
        return fail("malformed number", value_start);
      }
    }
  }

  // Klipper-style: an upper-case word of letters, digits and '_' (START_PRINT, SET_FAN).
  bool extended(std::size_t word_start) {
    std::size_t k = i;
    bool has_lower = false;
    while (k < s.size() && (is_letter(s[k]) || is_digit(s[k]) || s[k] == '_')) {
      has_lower = has_lower || is_lower(s[k]);
      ++k;
    }
    if (has_lower || k - word_start < 2 || (k < s.size() && !is_space(s[k]))) {
      return fail("expected a command such as G1 or M104", word_start);
    }
    out.kind = LineKind::kExtended;
    out.name = s.substr(word_start, k - word_start);
    out.text = trim(s.substr(k));
    for (char t : out.text) {
      if (static_cast<unsigned char>(t) < 0x20 && !is_space(t)) {
        return fail("not G-code text (binary or non-ASCII byte)", k);
      }
    }
    return true;
  }
};

}  // namespace

GcodeLine parse_gcode_line(std::string_view text) {
  GcodeLine out;
  Parser p{text, out};
  if (!p.fast_command()) p.i = 0, p.parse();
  return out;
}

void parse_gcode_line(std::string_view text, GcodeLine& out) {
  out.kind = LineKind::kEmpty;
  out.letter = 0;
  out.number = -1;
  out.subcode = -1;
  out.line_number.reset();
  out.checksum.reset();
  out.checksum_ok = false;
  out.comment = {};
  out.text = {};
  out.name = {};
  out.error = nullptr;
  out.error_column = 0;
  out.present = 0;
  out.numeric = 0;
  Parser p{text, out};
  if (!p.fast_command()) p.i = 0, p.parse();
}

}  // namespace rolypoly::gcode
