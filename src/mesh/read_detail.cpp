#include "mesh/read_detail.h"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <charconv>
#include <cstring>

namespace rolypoly::mesh::detail {

std::string where_line(std::string_view name, std::uint64_t line) {
  return fmt::format("{}:{}", name, line);
}

std::string where_byte(std::string_view name, std::uint64_t byte) {
  return fmt::format("{}: byte {}", name, byte);
}

std::string quote_token(std::string_view token, std::size_t max_shown) {
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (token.size() > max_shown) out += "...";
  out += "'";
  return out;
}

bool parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = fast_float::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool parse_uint(std::string_view token, std::uint64_t& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool parse_int(std::string_view token, std::int64_t& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i];
    char y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size() || too_long_) return false;
  const char* begin = text_.data() + pos_;
  const std::size_t left = text_.size() - pos_;
  const void* nl = std::memchr(begin, '\n', left);
  const std::size_t length =
      nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin) : left;
  ++line_number_;
  if (length > max_line_bytes_) {
    too_long_ = true;
    return false;
  }
  line = std::string_view(begin, length);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ += nl ? length + 1 : length;
  return true;
}

Error LineReader::too_long_error(std::string_view name) const {
  return make_error(ErrorCode::kLimit,
                    fmt::format("the line is longer than the limit of {} bytes; the file is "
                                "probably not a text mesh file (or raise the limit)",
                                max_line_bytes_),
                    where_line(name, line_number_));
}

Error no_triangles_error(std::string_view name) {
  return make_error(ErrorCode::kInvalidMesh,
                    "the file holds no triangles; export the mesh again with its faces",
                    std::string(name));
}

}  // namespace rolypoly::mesh::detail
