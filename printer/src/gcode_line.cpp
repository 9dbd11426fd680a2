#include "printer/gcode_line.h"

#include <fmt/format.h>

namespace rolypoly::printer {

std::string strip_comment(std::string_view line) {
  std::string out;
  out.reserve(line.size());
  bool in_paren = false;
  for (char c : line) {
    if (in_paren) {
      if (c == ')') in_paren = false;
      continue;
    }
    if (c == ';') break;
    if (c == '(') {
      in_paren = true;
      continue;
    }
    out.push_back(c);
  }
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  std::size_t begin = 0;
  while (begin < out.size() && is_space(out[begin])) ++begin;
  std::size_t end = out.size();
  while (end > begin && is_space(out[end - 1])) --end;
  return out.substr(begin, end - begin);
}

std::uint8_t checksum(std::string_view bytes) {
  std::uint8_t cs = 0;
  for (char c : bytes) cs ^= static_cast<std::uint8_t>(c);
  return cs;
}

std::string frame_line(long number, std::string_view command) {
  std::string body = fmt::format("N{} {}", number, command);
  const unsigned cs = checksum(body);
  return fmt::format("{}*{}\n", body, cs);
}

Status check_sendable(std::string_view command, long number_hint) {
  if (command.empty()) return make_error(ErrorCode::kInvalidArgument, "empty command");
  for (char c : command) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      return make_error(ErrorCode::kInvalidArgument,
                        "command holds a non-ASCII or control byte; firmware reads ASCII only");
    }
    if (c == '*') {
      return make_error(ErrorCode::kInvalidArgument,
                        "command holds '*', which ends the checksummed part");
    }
  }
  const std::size_t framed = frame_line(number_hint, command).size();
  if (framed > kMaxFramedBytes) {
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("command is {} bytes framed, over the {}-byte line limit of Marlin and "
                    "Prusa firmware; shorten it",
                    framed, kMaxFramedBytes));
  }
  return ok_status();
}

std::string command_word(std::string_view command) {
  // A letter and its number: "G1X10" and "g1 x10" both give "G1".
  std::string word;
  for (char c : command) {
    if (word.empty()) {
      if (c == ' ' || c == '\t') continue;
      word.push_back(c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c);
      continue;
    }
    if ((c >= '0' && c <= '9') || c == '.') {
      word.push_back(c);
    } else {
      break;
    }
  }
  return word;
}

}  // namespace rolypoly::printer
