#include "mesh/file_bytes.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <utility>

namespace rolypoly::mesh {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Closes a file descriptor on every path out of a function.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

}  // namespace

Result<std::string> read_file_bytes(const std::filesystem::path& path, std::uint64_t max_bytes) {
  const std::string where = path.string();
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    return make_error(
        ErrorCode::kIo,
        fmt::format("cannot open the file ({}); check the path and permissions", errno_text(err)),
        where);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    return make_error(ErrorCode::kIo, fmt::format("cannot stat the file ({})", errno_text(errno)),
                      where);
  }
  // A fifo or a device could be endless: only regular files are read.
  if (!S_ISREG(st.st_mode)) {
    return make_error(ErrorCode::kIo, "not a regular file; give the path of a mesh file", where);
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
      return make_error(ErrorCode::kIo, fmt::format("cannot read the file ({})", errno_text(errno)),
                        where);
    }
    if (n == 0) break;  // the file shrank while we read it
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::string where = path.string();
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path folder = path.parent_path();
  const std::string base = path.filename().string();
  if (base.empty()) {
    return make_error(ErrorCode::kIo, "the output path names a folder, not a file", where);
  }
  // A name of our own in the same folder (so rename stays within one file system), created
  // exclusively with mode 0666 so that the umask applies as for any new file.
  std::filesystem::path temp;
  int raw_fd = -1;
  for (int attempt = 0; attempt < 100 && raw_fd < 0; ++attempt) {
    temp = folder / fmt::format(".{}.tmp-{}-{}", base, ::getpid(), counter++);
    raw_fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (raw_fd < 0 && errno != EEXIST) break;
  }
  if (raw_fd < 0) {
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot create a file in the output folder ({}); check that "
                                  "the folder exists and is writable",
                                  errno_text(errno)),
                      where);
  }
  Fd fd(raw_fd);
  auto fail = [&](const char* what, int err) {
    ::close(fd.release());
    ::unlink(temp.c_str());
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot {} the file ({}); check free space and permissions", what,
                                  errno_text(err)),
                      where);
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd.get(), bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return fail("write", n < 0 ? errno : ENOSPC);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd.get()) != 0) return fail("flush", errno);
  if (::close(fd.release()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return make_error(ErrorCode::kIo, fmt::format("cannot close the file ({})", errno_text(err)),
                      where);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot replace the file ({}); check that it is not a folder "
                                  "and that the folder is writable",
                                  errno_text(err)),
                      where);
  }
  return ok_status();
}

}  // namespace rolypoly::mesh
