#include "core/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace rolypoly {
namespace {

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

Error io_error(const std::string& what, const std::filesystem::path& path, int err) {
  return make_error(
      ErrorCode::kIo,
      fmt::format("{} ({}); check free space and permissions", what, std::strerror(err)),
      path.string());
}

}  // namespace

Result<AtomicFile> AtomicFile::create(const std::filesystem::path& target) {
  const std::string base = target.filename().string();
  if (base.empty() || base == "." || base == "..")
    return make_error(ErrorCode::kIo, "the output path names a folder, not a file",
                      target.string());
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  // A name of our own in the same folder (rename stays within one file system), created
  // exclusively with mode 0666 so that the umask applies as for any new file.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    std::filesystem::path temp = folder / fmt::format(".{}.{}-{}.tmp", base, ::getpid(), attempt);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return AtomicFile(target, std::move(temp), fd);
    if (errno != EEXIST) break;
  }
  return io_error("cannot create a file in the output folder; check that it exists and is writable",
                  target, errno);
}

AtomicFile::AtomicFile(std::filesystem::path target, std::filesystem::path temp, int fd)
    : target_(std::move(target)), temp_(std::move(temp)), fd_(fd) {
  buffer_.reserve(kBufferBytes);
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      temp_(std::move(other.temp_)),
      fd_(std::exchange(other.fd_, -1)),
      buffer_(std::move(other.buffer_)) {}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(temp_.c_str());
  fd_ = -1;
}

Status AtomicFile::flush() {
  std::size_t written = 0;
  while (written < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const Error e = io_error("cannot write the file", target_, n < 0 ? errno : ENOSPC);
      discard();
      return e;
    }
    written += static_cast<std::size_t>(n);
  }
  buffer_.clear();
  return ok_status();
}

Status AtomicFile::write(std::string_view bytes) {
  if (fd_ < 0)
    return make_error(ErrorCode::kIo, "write after the file was closed", target_.string());
  buffer_.append(bytes);
  if (buffer_.size() >= kBufferBytes) return flush();
  return ok_status();
}

Status AtomicFile::commit() {
  if (fd_ < 0)
    return make_error(ErrorCode::kIo, "commit after the file was closed", target_.string());
  if (Status s = flush(); !s.ok()) return s;
  // A replaced file keeps its mode; a new one keeps the umask's.
  if (struct stat st{}; ::stat(target_.c_str(), &st) == 0) ::fchmod(fd_, st.st_mode & 07777);
  if (::fsync(fd_) != 0) {
    const Error e = io_error("cannot flush the file", target_, errno);
    discard();
    return e;
  }
  if (::close(std::exchange(fd_, -1)) != 0) {
    const Error e = io_error("cannot close the file", target_, errno);
    ::unlink(temp_.c_str());
    return e;
  }
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    const Error e = io_error(
        "cannot replace the file; check that it is not a folder and that the folder is writable",
        target_, errno);
    ::unlink(temp_.c_str());
    return e;
  }
  return ok_status();
}

Status write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  Result<AtomicFile> file = AtomicFile::create(path);
  if (!file) return file.error();
  if (Status s = file->write(bytes); !s.ok()) return s;
  return file->commit();
}

}  // namespace rolypoly
