#include "core/file_bytes.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "unique_fd.h"

namespace rolypoly {

Result<std::string> read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes) {
  const std::string where = path.string();
  const UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot open the file ({}); check the path and permissions",
                                  std::strerror(err)),
                      where);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot stat the file ({})", std::strerror(errno)), where);
  }
  // A fifo or a device could be endless: only regular files are read.
  if (!S_ISREG(st.st_mode)) {
    return make_error(ErrorCode::kIo, "not a regular file; give the path of a file", where);
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file has {} bytes, more than the limit of {} bytes; "
                                  "simplify the mesh or raise the limit",
                                  size, max_bytes),
                      where);
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd.get(), bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      return make_error(ErrorCode::kIo,
                        fmt::format("cannot read the file ({})", std::strerror(errno)), where);
    }
    if (n == 0) break;  // the file shrank while we read it
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

}  // namespace rolypoly
