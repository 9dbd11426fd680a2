#pragma once
// Changing the E value of one G-code line and nothing else: the slicer's formatting,
// comments and other parameters stay byte for byte, so a corrected file differs from the
// original only in the numbers that had to change.

#include <optional>
#include <string>
#include <string_view>

namespace rolypoly::postprocess {

// Where the E parameter's number sits in a line: the code before any ';' comment, outside
// '(' comments and quoted strings. nullopt when the line has no E with a number.
struct NumberSpan {
  std::size_t begin = 0, end = 0;  // [begin, end) in the line
  int decimals = 0;                // digits after the '.'
};
std::optional<NumberSpan> find_e_value(std::string_view line);

// The line with its E number replaced by `value`, printed with max(span.decimals, 5)
// decimals (no exponent; "-0.00000" becomes "0.00000").
std::string with_e_value(std::string_view line, const NumberSpan& span, double value);

}  // namespace rolypoly::postprocess
