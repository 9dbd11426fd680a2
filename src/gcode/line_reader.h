#pragma once
// Splits a text file into lines in constant memory: fixed-size chunks, one line at a time,
// never the whole file. Lines end in '\n' ('\r\n' too); the last may lack one.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string_view>

#include "core/progress.h"
#include "core/result.h"
#include "gcode/gcode_line.h"

namespace rolypoly::gcode {

struct LineLimits {
  std::size_t max_line_bytes = std::size_t{1} << 20;
  std::uint64_t max_file_bytes = std::uint64_t{1} << 36;  // 64 GiB
  std::size_t chunk_bytes = std::size_t{1} << 20;
};

// Called once a line, with the line (no terminator) and its 1-based number. A non-ok
// Status stops the reading and is returned.
using LineFn = std::function<Status(std::string_view line, std::size_t line_no)>;

// Memory: chunk_bytes + max_line_bytes. A comment line (first non-blank ';') longer than
// max_line_bytes is cut to its first max_line_bytes bytes (`truncated_lines` counts them);
// any other over-long line is a kLimit error, as is a file over max_file_bytes.
// `progress` sees ("reading G-code", fraction of the file).
Status read_lines(const std::filesystem::path& path, const LineLimits& limits,
                  const LineFn& on_line, const ProgressFn& progress = {},
                  std::size_t* truncated_lines = nullptr);

// A line split and parsed ahead: its text (no terminator), 1-based number and parse.
struct ParsedLine {
  std::string_view text;
  std::size_t number = 0;
  GcodeLine parsed;
};
// Called once a line, in order. The views are valid during the call only.
using ParsedLineFn = std::function<Status(const ParsedLine& line)>;

// read_lines with the reading, splitting and parsing (parse_gcode_line) on a second thread,
// handed over in batches of lines, so that the caller's thread only interprets. The same
// limits, errors and progress (reported from the reading thread); memory: read_lines' plus a
// few batches of parsed lines (about 10 MB).
Status read_parsed_lines(const std::filesystem::path& path, const LineLimits& limits,
                         const ParsedLineFn& on_line, const ProgressFn& progress = {},
                         std::size_t* truncated_lines = nullptr);

// The same rules over text already in memory.
Status split_lines(std::string_view text, const LineLimits& limits, const LineFn& on_line,
                   std::size_t* truncated_lines = nullptr);

// split_lines with every line parsed (parse_gcode_line), on the caller's thread: what
// read_parsed_lines does for a file.
Status split_parsed_lines(std::string_view text, const LineLimits& limits,
                          const ParsedLineFn& on_line, std::size_t* truncated_lines = nullptr);

// An error of the readers above placed in the file `name`: "line 12" becomes "name:12", an
// error without a place gets `name`.
Error placed_in(Error e, std::string_view name);

}  // namespace rolypoly::gcode
