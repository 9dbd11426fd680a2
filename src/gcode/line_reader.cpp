#include "gcode/line_reader.h"

#include "gcode/line_blocks.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace rolypoly::gcode {
namespace {

// Where bytes come from: a file descriptor or a block of memory.
class Source {
 public:
  virtual ~Source() = default;
  // Up to n bytes into out; 0 at the end; -1 on error (errno set).
  virtual long read(char* out, std::size_t n) = 0;
};

class FileSource final : public Source {
 public:
  explicit FileSource(int fd) : fd_(fd) {}
  ~FileSource() override {
    if (fd_ >= 0) ::close(fd_);
  }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  long read(char* out, std::size_t n) override {
    for (;;) {
      const ssize_t got = ::read(fd_, out, n);
      if (got < 0 && errno == EINTR) continue;
      return static_cast<long>(got);
    }
  }

 private:
  int fd_;
};

class MemorySource final : public Source {
 public:
  explicit MemorySource(std::string_view text) : text_(text) {}
  long read(char* out, std::size_t n) override {
    const std::size_t take = std::min(n, text_.size());
    std::memcpy(out, text_.data(), take);
    text_.remove_prefix(take);
    return static_cast<long>(take);
  }

 private:
  std::string_view text_;
};

bool is_comment_start(const char* begin, const char* end) {
  for (const char* p = begin; p < end; ++p) {
    if (*p == ' ' || *p == '\t') continue;
    return *p == ';';
  }
  return false;
}

std::string_view strip_cr(const char* begin, const char* end) {
  if (end > begin && end[-1] == '\r') --end;
  return {begin, static_cast<std::size_t>(end - begin)};
}

// With `blocks`, every refill starts a new block of theirs (the partial line copied over)
// instead of moving the partial line to the start of the one buffer.
Status run(Source& source, std::uint64_t total_bytes, const std::string& name,
           const LineLimits& limits, const LineFn& on_line, const ProgressFn& progress,
           std::size_t* truncated_lines, detail::BlockSink* blocks = nullptr) {
  const std::size_t max_line = std::max<std::size_t>(limits.max_line_bytes, 16);
  const std::size_t chunk = std::max<std::size_t>(limits.chunk_bytes, 16);
  const std::size_t size = max_line + chunk;
  std::vector<char> buffer(blocks ? 0 : size);
  char* base = blocks ? blocks->next_block(nullptr, size) : buffer.data();
  if (base == nullptr) return make_error(ErrorCode::kCancelled, "stopped");
  std::size_t begin = 0, end = 0;
  std::uint64_t consumed = 0;
  std::uint64_t next_report = 0;
  std::size_t line_no = 0;
  std::size_t truncated = 0;
  bool skipping = false;  // inside the rest of an over-long comment line
  bool eof = false;

  // One line, or its first max_line bytes when it is an over-long comment.
  auto deliver = [&](const char* b, const char* e) -> Status {
    ++line_no;
    if (static_cast<std::size_t>(e - b) <= max_line) return on_line(strip_cr(b, e), line_no);
    if (!is_comment_start(b, e)) {
      return make_error(
          ErrorCode::kLimit,
          fmt::format("line longer than {} bytes: not G-code a slicer writes", max_line),
          fmt::format("line {}", line_no));
    }
    ++truncated;
    return on_line(std::string_view(b, max_line), line_no);
  };

  for (;;) {
    // Every complete line in the buffer.
    while (begin < end) {
      char* nl = static_cast<char*>(std::memchr(base + begin, '\n', end - begin));
      if (nl == nullptr) break;
      const std::size_t next = static_cast<std::size_t>(nl - base) + 1;
      if (skipping) {
        skipping = false;
      } else {
        Status s = deliver(base + begin, nl);
        if (!s.ok()) return s;
      }
      begin = next;
    }
    // A partial line longer than allowed: deliver its start, drop the rest.
    if (!skipping && end - begin > max_line) {
      Status s = deliver(base + begin, base + end);
      if (!s.ok()) return s;
      skipping = true;
    }
    if (skipping) begin = end;
    if (eof) {
      if (begin < end) {
        Status s = deliver(base + begin, base + end);
        if (!s.ok()) return s;
      }
      break;
    }
    // Keep the partial line, read the next chunk after it.
    if (blocks) {
      // A new block only once this one has lines in it (and not for a cut comment's rest).
      if (begin > 0) {
        char* next = blocks->next_block(base, size);
        if (next == nullptr) return make_error(ErrorCode::kCancelled, "stopped");
        if (end > begin) std::memmove(next, base + begin, end - begin);  // next may be this block
        base = next;
        end -= begin;
        begin = 0;
      }
    } else if (begin > 0) {
      std::memmove(base, base + begin, end - begin);
      end -= begin;
      begin = 0;
    }
    // In blocks, a chunk at a time: a block's lines are then about a chunk's worth.
    const long got = source.read(base + end, blocks ? std::min(chunk, size - end) : size - end);
    if (got < 0) {
      return make_error(ErrorCode::kIo, fmt::format("cannot read: {}", std::strerror(errno)), name);
    }
    if (got == 0) {
      eof = true;
      continue;
    }
    end += static_cast<std::size_t>(got);
    consumed += static_cast<std::uint64_t>(got);
    if (consumed > limits.max_file_bytes) {
      return make_error(
          ErrorCode::kLimit,
          fmt::format("file larger than the limit of {} bytes", limits.max_file_bytes), name);
    }
    if (progress && total_bytes > 0 && consumed >= next_report) {
      report_progress(progress, "reading G-code", static_cast<double>(consumed) / total_bytes);
      next_report = consumed + (std::uint64_t{8} << 20);
    }
  }
  if (blocks) blocks->next_block(base, 0);
  if (truncated_lines) *truncated_lines = truncated;
  if (progress) report_progress(progress, "reading G-code", 1.0);
  return ok_status();
}

// Opens the file with its checks; then `read(source, size)`.
template <class Read>
Status with_file(const std::filesystem::path& path, const LineLimits& limits, Read read) {
  const std::string name = path.string();
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return make_error(ErrorCode::kIo, fmt::format("cannot open: {}", std::strerror(errno)), name);
  }
  FileSource source(fd);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    return make_error(ErrorCode::kIo, fmt::format("cannot stat: {}", std::strerror(errno)), name);
  }
  if (S_ISDIR(st.st_mode)) return make_error(ErrorCode::kIo, "is a directory, not a file", name);
  const std::uint64_t size = S_ISREG(st.st_mode) ? static_cast<std::uint64_t>(st.st_size) : 0;
  if (size > limits.max_file_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("file of {} bytes is larger than the limit of {} bytes", size,
                                  limits.max_file_bytes),
                      name);
  }
#ifdef POSIX_FADV_SEQUENTIAL
  ::posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
  return read(source, size, name);
}

}  // namespace

Status read_lines(const std::filesystem::path& path, const LineLimits& limits,
                  const LineFn& on_line, const ProgressFn& progress, std::size_t* truncated_lines) {
  return with_file(path, limits, [&](Source& source, std::uint64_t size, const std::string& name) {
    return run(source, size, name, limits, on_line, progress, truncated_lines);
  });
}

Status detail::read_lines_in_blocks(const std::filesystem::path& path, const LineLimits& limits,
                                    const LineFn& on_line, BlockSink& sink,
                                    const ProgressFn& progress, std::size_t* truncated_lines) {
  return with_file(path, limits, [&](Source& source, std::uint64_t size, const std::string& name) {
    return run(source, size, name, limits, on_line, progress, truncated_lines, &sink);
  });
}

Status split_lines(std::string_view text, const LineLimits& limits, const LineFn& on_line,
                   std::size_t* truncated_lines) {
  MemorySource source(text);
  return run(source, text.size(), "<memory>", limits, on_line, {}, truncated_lines);
}

Status split_parsed_lines(std::string_view text, const LineLimits& limits,
                          const ParsedLineFn& on_line, std::size_t* truncated_lines) {
  ParsedLine parsed;
  return split_lines(
      text, limits,
      [&](std::string_view line, std::size_t number) {
        parsed.text = line;
        parsed.number = number;
        parse_gcode_line(line, parsed.parsed);
        return on_line(parsed);
      },
      truncated_lines);
}

Error placed_in(Error e, std::string_view name) {
  if (e.where.rfind("line ", 0) == 0) {
    e.where = fmt::format("{}:{}", name, e.where.substr(5));
  } else if (e.where.empty()) {
    e.where = std::string(name);
  }
  return e;
}

}  // namespace rolypoly::gcode
