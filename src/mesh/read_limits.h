#pragma once
// Safety limits for reading untrusted mesh files. Each one, when exceeded, gives its own
// ErrorCode::kLimit error before anything of that size is allocated.

#include <cstddef>
#include <cstdint>

namespace rolypoly::mesh {

struct ReadLimits {
  std::uint64_t max_file_bytes = 1ull << 31;  // 2 GiB, also the cap on a 3MF archive
  std::uint64_t max_triangles = 20'000'000;
  std::uint64_t max_vertices = 20'000'000;
  std::size_t max_line_bytes = 1 << 16;  // text formats (ASCII STL, OBJ, OFF, ASCII PLY)
};

}  // namespace rolypoly::mesh
