#pragma once
// Writing a file so that a reader never sees half of it and a failure loses nothing: a
// complete new copy in the same folder, flushed, then renamed over the target. A process
// killed mid-write leaves the target as it was (and a hidden temporary beside it).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"

namespace rolypoly::report {

Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// The streaming form, for files too large to hold in memory (a G-code rewrite).
class AtomicFile {
 public:
  // Creates ".<name>.XXXXXX" beside `target`. Errors: kIo when the folder is not writable.
  static Result<AtomicFile> create(const std::filesystem::path& target);

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary unless committed

  Status write(std::string_view bytes);  // buffered
  Status flush();  // what was written is in the temporary, for reading it back
  // Flushes, syncs, gives the temporary the target's permissions (0644 for a new file) and
  // renames it over the target. The object is spent afterwards.
  Status commit();
  // Gives up: the temporary is removed, the target untouched.
  void discard();
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  AtomicFile(std::filesystem::path target, std::filesystem::path temp, int fd);

  std::filesystem::path target_, temp_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace rolypoly::report
