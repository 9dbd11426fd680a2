#pragma once
// What the benchmarks that run real files share: where the large shared mesh is, where the
// benchmarks keep what they make, and quoting for the shell.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace rolypoly::bench {

// ../shared/meshes/bunny_576k.stl, or in the folder ROLYPOLY_MESHES names (a worktree's
// ../shared is not the checkout's).
inline std::filesystem::path bunny_path() {
  if (const char* dir = std::getenv("ROLYPOLY_MESHES"); dir != nullptr && dir[0] != '\0')
    return std::filesystem::path(dir) / "bunny_576k.stl";
  return std::filesystem::path(ROLYPOLY_SHARED_MESHES_DIR) / "bunny_576k.stl";
}

// $ROLYPOLY_BENCH_CACHE, else bench_cache/ beside the binary.
inline std::filesystem::path cache_dir() {
  if (const char* dir = std::getenv("ROLYPOLY_BENCH_CACHE"); dir != nullptr && *dir != '\0')
    return dir;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (ec ? std::filesystem::current_path() : exe.parent_path()) / "bench_cache";
}

inline std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace rolypoly::bench
