#pragma once
// Writing a file so that a reader never sees half of it and a failure loses nothing: a
// complete new copy in the same folder, flushed, then renamed over the target.

#include <filesystem>
#include <string_view>

#include "core/result.h"

namespace rolypoly::report {

Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace rolypoly::report
