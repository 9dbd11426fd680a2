#pragma once
// Writing a file so that a reader never sees half of it and a failure loses nothing: a
// complete new copy in the same folder, flushed and synced, then renamed over the target. A
// process killed mid-write leaves the target as it was (and a hidden temporary beside it).
// The one writer of every output file of the library (meshes, 3MF, design.json, reports,
// rewritten G-code).
//
// Permissions: a replaced file keeps its own mode; a new file gets 0666 less the umask, as
// any new file would.

#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"

namespace rolypoly {

// The streaming form, for files too large to hold in memory (a G-code rewrite).
class AtomicFile {
 public:
  // Creates ".<name>.<pid>-<n>.tmp" beside `target`. Errors: kIo when the folder is not
  // writable or `target` names a folder.
  static Result<AtomicFile> create(const std::filesystem::path& target);

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary unless committed

  Status write(std::string_view bytes);  // buffered
  Status flush();  // what was written is in the temporary, for reading it back
  // Flushes, syncs, gives the temporary its mode (see above) and renames it over the target.
  // The object is spent afterwards.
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

// The whole file at once.
Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace rolypoly
