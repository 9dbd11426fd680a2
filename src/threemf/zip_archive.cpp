#include "threemf/zip_archive.h"

#include <fmt/format.h>
#include <zip.h>

#include <cassert>
#include <cstdio>

#include "core/text.h"

namespace rolypoly::threemf {
namespace {

// Names that could address something outside the archive if anyone extracted it: we never
// do, but such names only come from crafted files.
bool is_safe_entry_name(std::string_view name) {
  if (name.empty() || name.front() == '/' || name.front() == '\\') return false;
  if (name.size() >= 2 && name[1] == ':') return false;  // "C:..."
  std::size_t start = 0;
  while (start <= name.size()) {
    std::size_t end = name.find_first_of("/\\", start);
    if (end == std::string_view::npos) end = name.size();
    if (name.substr(start, end - start) == "..") return false;
    start = end + 1;
  }
  return name.find('\0') == std::string_view::npos;
}

std::string zip_error_text(zip_error_t* error) {
  std::string text = zip_error_strerror(error);
  zip_error_fini(error);
  return text;
}

// A fixed timestamp (2020-01-01) for reproducible archives.
constexpr time_t kFixedTime = 1577836800;

}  // namespace

void ZipReader::Closer::operator()(zip* archive) const { zip_discard(archive); }

ZipReader::ZipReader(ZipReader&&) noexcept = default;
ZipReader& ZipReader::operator=(ZipReader&&) noexcept = default;
ZipReader::~ZipReader() = default;

Result<ZipReader> ZipReader::open(std::string_view bytes, std::string_view name,
                                  const ZipLimits& limits) {
  const std::string where(name);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  if (!source) {
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot read the archive ({})", zip_error_text(&error)), where);
  }
  zip_t* archive = zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error);
  if (!archive) {
    zip_source_free(source);
    return make_error(ErrorCode::kParse,
                      fmt::format("not a readable zip archive ({}); a 3MF file is a zip "
                                  "archive: export it again",
                                  zip_error_text(&error)),
                      where);
  }
  zip_error_fini(&error);
  ZipReader reader;
  reader.archive_.reset(archive);
  reader.name_ = where;
  reader.limits_ = limits;
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  if (count < 0 || static_cast<std::uint64_t>(count) > limits.max_entries) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the archive has {} entries, more than the limit of {}", count,
                                  limits.max_entries),
                      where);
  }
  reader.names_.reserve(static_cast<std::size_t>(count));
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* entry = zip_get_name(archive, static_cast<zip_uint64_t>(i), ZIP_FL_ENC_GUESS);
    if (!entry) {
      return make_error(ErrorCode::kParse,
                        fmt::format("entry {} of the archive has no readable name", i), where);
    }
    if (!is_safe_entry_name(entry)) {
      return make_error(ErrorCode::kParse,
                        fmt::format("the archive has an entry named '{}', an absolute path or "
                                    "one with '..': refusing a crafted archive",
                                    entry),
                        where);
    }
    reader.names_.emplace_back(entry);
  }
  return reader;
}

std::optional<std::size_t> ZipReader::find(std::string_view entry_name) const {
  const std::string wanted = ascii_lower(entry_name);
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (ascii_lower(names_[i]) == wanted) return i;
  }
  return std::nullopt;
}

Result<std::string> ZipReader::read(std::size_t index) {
  const std::string where = fmt::format("{}: {}", name_, names_.at(index));
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive_.get(), index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE) ||
      !(stat.valid & ZIP_STAT_COMP_SIZE)) {
    return make_error(ErrorCode::kParse, "cannot read the entry's sizes; the archive is damaged",
                      where);
  }
  if (stat.size > limits_.max_entry_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the entry expands to {} bytes, more than the limit of {} "
                                  "bytes",
                                  stat.size, limits_.max_entry_bytes),
                      where);
  }
  if (stat.size > limits_.ratio_checked_bytes &&
      stat.size / std::max<zip_uint64_t>(stat.comp_size, 1) > limits_.max_compression_ratio) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the entry expands from {} to {} bytes, a ratio above {}: "
                                  "refusing a likely zip bomb",
                                  stat.comp_size, stat.size, limits_.max_compression_ratio),
                      where);
  }
  if (total_read_ + stat.size > limits_.max_total_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the archive's entries expand to more than the limit of {} "
                                  "bytes",
                                  limits_.max_total_bytes),
                      where);
  }
  zip_file_t* file = zip_fopen_index(archive_.get(), index, 0);
  if (!file) {
    return make_error(ErrorCode::kUnsupported,
                      fmt::format("cannot open the entry ({}); it may be encrypted or use an "
                                  "unsupported compression",
                                  zip_strerror(archive_.get())),
                      where);
  }
  // Memory grows with the bytes that really come out, not with the declared size (a
  // crafted header may promise a gigabyte); one byte more than declared is asked for, to
  // catch an entry longer than its header says.
  constexpr std::size_t kChunk = 1 << 20;
  const std::size_t wanted = static_cast<std::size_t>(stat.size) + 1;
  std::string data;
  data.reserve(std::min<std::size_t>(wanted, 64 * kChunk));
  std::size_t done = 0;
  while (done < wanted) {
    data.resize(std::min(wanted, done + kChunk));
    const zip_int64_t n = zip_fread(file, data.data() + done, data.size() - done);
    if (n < 0) {
      const std::string text = zip_file_strerror(file);
      zip_fclose(file);
      return make_error(
          ErrorCode::kParse,
          fmt::format("cannot decompress the entry ({}); the archive is damaged", text), where);
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  zip_fclose(file);
  if (done != stat.size) {
    return make_error(ErrorCode::kParse,
                      fmt::format("the entry holds {}{} bytes but its header says {}; the "
                                  "archive is damaged",
                                  done > stat.size ? "more than " : "", done, stat.size),
                      where);
  }
  data.resize(done);
  total_read_ += done;
  return data;
}

Result<std::string> build_zip(const std::vector<ZipEntry>& entries, int deflate_level) {
  assert(deflate_level >= 1 && deflate_level <= 9 && "deflate levels are 1 to 9");
  const auto level = static_cast<zip_uint32_t>(deflate_level);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  if (!buffer) {
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot build the archive ({})", zip_error_text(&error)));
  }
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &error);
  if (!archive) {
    zip_source_free(buffer);
    return make_error(ErrorCode::kIo,
                      fmt::format("cannot build the archive ({})", zip_error_text(&error)));
  }
  zip_error_fini(&error);
  zip_source_keep(buffer);  // still ours after zip_close, to read the bytes back
  auto fail = [&](std::string what) {
    const std::string text = zip_strerror(archive);
    zip_discard(archive);
    zip_source_free(buffer);
    return make_error(ErrorCode::kIo, fmt::format("cannot build the archive: {} ({})", what, text));
  };
  for (const ZipEntry& entry : entries) {
    zip_source_t* data = zip_source_buffer(archive, entry.data.data(), entry.data.size(), 0);
    if (!data) return fail("cannot add " + entry.name);
    const zip_int64_t index = zip_file_add(archive, entry.name.c_str(), data, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(data);
      return fail("cannot add " + entry.name);
    }
    const auto i = static_cast<zip_uint64_t>(index);
    if (zip_set_file_compression(archive, i, ZIP_CM_DEFLATE, level) != 0 ||
        zip_file_set_mtime(archive, i, kFixedTime, 0) != 0) {
      return fail("cannot set up " + entry.name);
    }
  }
  if (zip_close(archive) != 0) return fail("cannot finish it");
  std::string bytes;
  bool read_ok = zip_source_open(buffer) == 0;
  if (read_ok) {
    read_ok = zip_source_seek(buffer, 0, SEEK_END) == 0;
    const zip_int64_t size = read_ok ? zip_source_tell(buffer) : -1;
    read_ok = read_ok && size >= 0 && zip_source_seek(buffer, 0, SEEK_SET) == 0;
    if (read_ok) {
      bytes.resize(static_cast<std::size_t>(size));
      read_ok = zip_source_read(buffer, bytes.data(), bytes.size()) == size;
    }
    zip_source_close(buffer);
  }
  zip_source_free(buffer);
  if (!read_ok) return make_error(ErrorCode::kIo, "cannot read back the archive built in memory");
  return bytes;
}

}  // namespace rolypoly::threemf
