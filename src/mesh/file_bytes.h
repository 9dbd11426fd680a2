#pragma once
// Whole-file reads and atomic writes for the readers and writers (mesh, threemf). The
// library does file I/O only through its readers and writers.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"

namespace rolypoly::mesh {

// Reads a regular file with one read. kLimit (before reading) when it is larger than
// `max_bytes`, kIo when it is missing, not a regular file or unreadable.
Result<std::string> read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes);

// Writes `bytes` to a new temporary file next to `path`, flushes it to disk and renames it
// over `path`. On failure the temporary file is removed and `path` is untouched.
Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace rolypoly::mesh
