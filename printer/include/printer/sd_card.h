#pragma once
// What the host reads and writes on the printer's SD card: 8.3 file names, the listing of
// M20, the answers of M23 and M27, and the size a firmware gives an uploaded file (Marlin's
// CardReader::write_command stores each command without its number and checksum, with CRLF).
// Parsers never throw and read nothing outside their input.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace rolypoly::printer {

// A DOS 8.3 name for the card, upper case: `requested` checked (letters, digits, '_', '-';
// up to 8 before the dot, up to 3 after), or, when empty, one made from the file's stem
// ("toy_v2.gcode" → "TOY_V2.GCO").
Result<std::string> sd_file_name(std::string_view requested, std::string_view source_path);

struct SdEntry {
  std::string name;  // as listed (8.3, maybe with a path)
  std::int64_t size_bytes = -1;
  std::string long_name;
};
// The lines between "Begin file list" and "End file list" of M20.
std::vector<SdEntry> parse_file_list(const std::vector<std::string>& lines);
// The entry whose name is `name` (case-insensitive, with or without a leading '/').
std::optional<SdEntry> find_file(const std::vector<SdEntry>& list, std::string_view name);

// "File opened: TOY.GCO Size: 48213" → 48213.
std::optional<std::int64_t> parse_file_opened(std::string_view line);
// "SD printing byte 1234/48213" → {1234, 48213}; "Not SD printing" → {-1, -1}.
struct SdStatus {
  bool printing = false;
  std::int64_t done_bytes = 0, total_bytes = 0;
};
std::optional<SdStatus> parse_sd_status(std::string_view line);

// The bytes a firmware writes for these commands: with CRLF after each (Marlin) and with LF.
struct UploadSizes {
  std::int64_t crlf = 0, lf = 0;
};
UploadSizes upload_sizes(const std::vector<std::string>& commands);

}  // namespace rolypoly::printer
