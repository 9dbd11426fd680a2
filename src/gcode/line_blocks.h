#pragma once
// Internal to the gcode library (line_reader.cpp, parsed_line_reader.cpp): read_lines with
// the lines left where they were read. The reader fills one block after another; the views
// it hands out stay valid until the block is handed on, so that a reader on another thread
// can keep them (read_parsed_lines) without copying each line.

#include <cstddef>
#include <filesystem>

#include "gcode/line_reader.h"

namespace rolypoly::gcode::detail {

class BlockSink {
 public:
  virtual ~BlockSink() = default;
  // The block every view given since the last call points into is done with: return the next
  // one, of at least `bytes` bytes, or nullptr to stop (the reading then ends with kCancelled).
  // `current` is nullptr on the first call.
  virtual char* next_block(char* current, std::size_t bytes) = 0;
};

// read_lines with the blocks of `sink` (each max_line_bytes + chunk_bytes long), the partial
// line at a block's end copied to the start of the next. The last block is handed on with
// next_block(current, 0) once every line was delivered (its result is then ignored).
Status read_lines_in_blocks(const std::filesystem::path& path, const LineLimits& limits,
                            const LineFn& on_line, BlockSink& sink, const ProgressFn& progress,
                            std::size_t* truncated_lines);

}  // namespace rolypoly::gcode::detail
