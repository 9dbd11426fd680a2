#pragma once
// A zip archive read from memory with hostile-input limits, and building one in memory.
// The 3MF reader and writers use it; nothing is ever extracted to disk.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

struct zip;

namespace rolypoly::threemf {

struct ZipLimits {
  std::uint64_t max_entry_bytes = 1ull << 30;  // 1 GiB uncompressed, per entry
  std::uint64_t max_total_bytes = 1ull << 31;  // all entries read, together
  // Entries above `ratio_checked_bytes` may expand at most this much: more is a zip bomb.
  std::uint64_t max_compression_ratio = 250;
  std::uint64_t ratio_checked_bytes = 16ull << 20;
  std::uint64_t max_entries = 100'000;
};

class ZipReader {
 public:
  // Opens the archive in `bytes`, which must outlive the reader. Refuses archives that
  // are inconsistent, have too many entries, or have an entry whose name is absolute or
  // climbs out with "..". `name` is the file part of error places.
  static Result<ZipReader> open(std::string_view bytes, std::string_view name,
                                const ZipLimits& limits = {});

  ZipReader(ZipReader&&) noexcept;
  ZipReader& operator=(ZipReader&&) noexcept;
  ~ZipReader();

  const std::vector<std::string>& entry_names() const { return names_; }
  // The entry with this name, compared case-insensitively (OPC part names are).
  std::optional<std::size_t> find(std::string_view entry_name) const;
  // The uncompressed bytes of an entry, within the limits (declared and real sizes both
  // checked: the header sizes of a hostile archive may lie).
  Result<std::string> read(std::size_t index);

 private:
  ZipReader() = default;
  struct Closer {
    void operator()(zip* archive) const;
  };
  std::unique_ptr<zip, Closer> archive_;
  std::vector<std::string> names_;
  std::string name_;
  ZipLimits limits_;
  std::uint64_t total_read_ = 0;
};

struct ZipEntry {
  std::string name;
  std::string data;
};

// A deflated zip archive of the entries, in this order, with a fixed timestamp so that
// the same entries give the same bytes. Level 1 (the fastest) compresses a large mesh's
// XML 12 times faster than the default level 6, into a file about 30% larger.
// Precondition: 1 <= deflate_level <= 9.
Result<std::string> build_zip(const std::vector<ZipEntry>& entries, int deflate_level = 1);

}  // namespace rolypoly::threemf
