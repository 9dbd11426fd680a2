#pragma once
// Whole-file reads for the readers (meshes, 3MF, profiles, design.json). The library does
// file I/O only through its readers and writers.

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/result.h"

namespace rolypoly {

// Reads a regular file with one read. kLimit (before reading) when it is larger than
// `max_bytes`, kIo when it is missing, not a regular file or unreadable.
Result<std::string> read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes);

}  // namespace rolypoly
