#include "postprocess/e_word.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace rolypoly::postprocess {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::optional<NumberSpan> find_e_value(std::string_view line) {
  bool in_paren = false, in_quote = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quote) {
      if (c == '"') in_quote = false;
      continue;
    }
    if (in_paren) {
      if (c == ')') in_paren = false;
      continue;
    }
    if (c == ';') return std::nullopt;
    if (c == '(') {
      in_paren = true;
      continue;
    }
    if (c == '"') {
      in_quote = true;
      continue;
    }
    if (c != 'E' && c != 'e') continue;
    // A parameter letter follows a blank, the start, or the previous parameter's number.
    if (i > 0) {
      const char p = line[i - 1];
      if (std::isalpha(static_cast<unsigned char>(p))) continue;
    }
    std::size_t j = i + 1;
    while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
    const std::size_t begin = j;
    if (j < line.size() && (line[j] == '-' || line[j] == '+')) ++j;
    std::size_t digits = 0;
    while (j < line.size() && is_digit(line[j])) ++j, ++digits;
    int decimals = 0;
    if (j < line.size() && line[j] == '.') {
      ++j;
      while (j < line.size() && is_digit(line[j])) ++j, ++decimals, ++digits;
    }
    if (digits == 0) return std::nullopt;
    return NumberSpan{begin, j, decimals};
  }
  return std::nullopt;
}

std::string with_e_value(std::string_view line, const NumberSpan& span, double value) {
  const int decimals = std::max(span.decimals, 5);
  std::string number = fmt::format("{:.{}f}", value, decimals);
  if (number.find_first_not_of("-0.") == std::string::npos && number.front() == '-')
    number.erase(0, 1);
  std::string out;
  out.reserve(line.size() + 8);
  out.append(line.substr(0, span.begin));
  out.append(number);
  out.append(line.substr(span.end));
  return out;
}

}  // namespace rolypoly::postprocess
