#pragma once
// The report rolypoly writes into a G-code file's header: comment lines between two
// markers, placed right after the slicer's own leading comments, so that a person opening
// the file, OctoPrint's file list or a later `rolypoly postprocess` finds it at the top.
//
//   ; rolypoly postprocess begin (rolypoly 0.3.0)
//   ; rolypoly: verdict = rights itself
//   ; rolypoly: mass = 72.79 g
//   ...
//   ; rolypoly: body_hash = fnv1a64:0123456789abcdef
//   ; rolypoly postprocess end
//
// body_hash is the hash of every line outside the block: a second run that finds it equal
// knows the file is exactly what it wrote, and changes nothing.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/fnv1a.h"
#include "core/result.h"

namespace rolypoly::postprocess {

inline constexpr std::string_view kBlockBegin = "; rolypoly postprocess begin";
inline constexpr std::string_view kBlockEnd = "; rolypoly postprocess end";
inline constexpr std::string_view kEntryPrefix = "; rolypoly: ";

using ReportEntries = std::vector<std::pair<std::string, std::string>>;  // key, value

// The block, every line ended by '\n'. Keys and values must not hold line breaks.
std::string format_block(const ReportEntries& entries, std::string_view version);

// Follows a file line by line: which lines belong to an old block (to be dropped), and
// where the slicer's leading comments end (where the block goes).
class BlockTracker {
 public:
  enum class Kind { kHeader, kOldBlock, kBody };
  Kind classify(std::string_view line);

 private:
  bool in_block_ = false;
  bool in_body_ = false;
};

// FNV-1a over every line outside a block, each followed by '\n'.
class BodyHash {
 public:
  void add_line(std::string_view line);
  std::uint64_t value() const { return hash_.value(); }
  static std::string text(std::uint64_t h);  // "fnv1a64:<16 hex>"

 private:
  Fnv1a64 hash_;
};

struct BlockScan {
  std::optional<ReportEntries> entries;  // the block's, when the file has one
  std::uint64_t body_hash = 0;           // of every line outside it
};
// Reads the whole file once, in constant memory. Errors: kIo, kLimit as gcode::read_lines.
Result<BlockScan> scan_block(const std::filesystem::path& path);

std::optional<std::string> entry(const ReportEntries& entries, std::string_view key);

}  // namespace rolypoly::postprocess
