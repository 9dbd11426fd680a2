#pragma once
// Private to the mesh readers (mesh/ and threemf/): one parser a format, a bounded line reader,
// locale-free number parsing and the wording of places in errors.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/result.h"
#include "mesh/read_limits.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::mesh::detail {

// Each parser takes the whole file; `name` is the file part of error places.
Result<TriangleMesh> parse_stl(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits);
Result<TriangleMesh> parse_obj(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits);
Result<TriangleMesh> parse_off(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits);
Result<TriangleMesh> parse_ply(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits);

// The limits the parsers apply: vertex indices are 32-bit, whatever the caller allows.
inline ReadLimits effective_limits(const ReadLimits& limits) {
  ReadLimits out = limits;
  if (out.max_vertices > UINT32_MAX) out.max_vertices = UINT32_MAX;
  return out;
}

// True when `bytes` begins like an ASCII STL: "solid", then text with facets.
bool looks_like_ascii_stl(std::string_view bytes);

// "toy.obj:12"
std::string where_line(std::string_view name, std::uint64_t line);
// "toy.stl: byte 84"
std::string where_byte(std::string_view name, std::uint64_t byte);
// A token from a file, quoted and made printable (cut to max_shown characters) for a
// message.
std::string quote_token(std::string_view token, std::size_t max_shown = 40);

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

// Whole-token parses (a leading '+' is accepted); false on anything else. parse_double
// accepts "nan" and "inf": callers check std::isfinite to give their own error.
bool parse_double(std::string_view token, double& out);
bool parse_uint(std::string_view token, std::uint64_t& out);
bool parse_int(std::string_view token, std::int64_t& out);

bool equals_ignoring_case(std::string_view a, std::string_view b);

// Lines of a text, each without its "\n" or "\r\n", at most max_line_bytes long.
class LineReader {
 public:
  LineReader(std::string_view text, std::size_t max_line_bytes)
      : text_(text), max_line_bytes_(max_line_bytes) {}

  // The next line; false at the end of the text or when the line is too long
  // (then too_long() is true and line_number() is that line's number).
  bool next(std::string_view& line);
  bool too_long() const { return too_long_; }
  std::uint64_t line_number() const { return line_number_; }  // 1-based, last line read
  std::size_t offset() const { return pos_; }                 // byte after the last line
  std::size_t remaining_bytes() const { return text_.size() - pos_; }

  // The kLimit error for a too long line.
  Error too_long_error(std::string_view name) const;

 private:
  std::string_view text_;
  std::size_t max_line_bytes_;
  std::size_t pos_ = 0;
  std::uint64_t line_number_ = 0;
  bool too_long_ = false;
};

// Whitespace-separated tokens of one line.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : rest_(line) {}
  bool next(std::string_view& token) {
    std::size_t i = 0;
    while (i < rest_.size() && is_blank(rest_[i])) ++i;
    if (i == rest_.size()) {
      rest_ = {};
      return false;
    }
    std::size_t j = i;
    while (j < rest_.size() && !is_blank(rest_[j])) ++j;
    token = rest_.substr(i, j - i);
    rest_.remove_prefix(j);
    return true;
  }

 private:
  std::string_view rest_;
};

// The kInvalidMesh error for a file that holds no triangles.
Error no_triangles_error(std::string_view name);

}  // namespace rolypoly::mesh::detail
