#include "printer/sd_card.h"

#include <algorithm>
#include <charconv>

#include <fmt/format.h>

namespace rolypoly::printer {
namespace {

char upper(char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; }

bool name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::optional<std::int64_t> number(std::string_view s) {
  s = trim(s);
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p == s.data() || v < 0) return std::nullopt;
  return v;
}

bool equal_nocase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (upper(a[i]) != upper(b[i])) return false;
  }
  return true;
}

}  // namespace

Result<std::string> sd_file_name(std::string_view requested, std::string_view source_path) {
  if (requested.empty()) {
    std::string_view stem = source_path.substr(source_path.find_last_of('/') + 1);
    stem = stem.substr(0, stem.find('.'));
    std::string base;
    for (char c : stem) {
      const char u = upper(c);
      if (name_char(u)) base.push_back(u);
      if (base.size() == 8) break;
    }
    if (base.empty()) base = "PRINT";
    return base + ".GCO";
  }
  std::string name;
  for (char c : requested) name.push_back(upper(c));
  const std::size_t dot = name.find('.');
  const std::string base = name.substr(0, dot);
  const std::string ext = dot == std::string::npos ? "" : name.substr(dot + 1);
  const bool ok = !base.empty() && base.size() <= 8 && ext.size() <= 3 &&
                  std::all_of(base.begin(), base.end(), name_char) &&
                  std::all_of(ext.begin(), ext.end(), name_char);
  if (!ok) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("'{}' is not an 8.3 name the printer's card takes: up to 8 "
                                  "letters, digits, '_' or '-', a dot, up to 3 more (TOY.GCO)",
                                  requested));
  }
  return name;
}

std::vector<SdEntry> parse_file_list(const std::vector<std::string>& lines) {
  std::vector<SdEntry> out;
  bool inside = false;
  for (const std::string& raw : lines) {
    const std::string_view line = trim(raw);
    if (line == "Begin file list") {
      inside = true;
      continue;
    }
    if (line == "End file list") break;
    if (!inside || line.empty()) continue;
    SdEntry e;
    const std::size_t space = line.find(' ');
    e.name = std::string(line.substr(0, space));
    if (space != std::string_view::npos) {
      std::string_view rest = trim(line.substr(space + 1));
      const std::size_t next = rest.find(' ');
      if (auto size = number(rest.substr(0, next))) e.size_bytes = *size;
      if (next != std::string_view::npos) {
        std::string_view long_name = trim(rest.substr(next + 1));
        if (long_name.size() >= 2 && long_name.front() == '"' && long_name.back() == '"') {
          long_name = long_name.substr(1, long_name.size() - 2);
        }
        e.long_name = std::string(long_name);
      }
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::optional<SdEntry> find_file(const std::vector<SdEntry>& list, std::string_view name) {
  auto bare = [](std::string_view s) {
    while (!s.empty() && s.front() == '/') s.remove_prefix(1);
    return s;
  };
  for (const SdEntry& e : list) {
    if (equal_nocase(bare(e.name), bare(name))) return e;
  }
  return std::nullopt;
}

std::optional<std::int64_t> parse_file_opened(std::string_view line) {
  line = trim(line);
  if (line.rfind("File opened:", 0) != 0) return std::nullopt;
  const std::size_t size = line.rfind("Size:");
  if (size == std::string_view::npos) return std::nullopt;
  return number(line.substr(size + 5));
}

std::optional<SdStatus> parse_sd_status(std::string_view line) {
  line = trim(line);
  if (line.rfind("Not SD printing", 0) == 0) return SdStatus{};
  constexpr std::string_view kPrefix = "SD printing byte ";
  if (line.rfind(kPrefix, 0) != 0) return std::nullopt;
  line.remove_prefix(kPrefix.size());
  const std::size_t slash = line.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  auto done = number(line.substr(0, slash));
  auto total = number(line.substr(slash + 1));
  if (!done || !total) return std::nullopt;
  return SdStatus{true, *done, *total};
}

UploadSizes upload_sizes(const std::vector<std::string>& commands) {
  UploadSizes s;
  for (const std::string& c : commands) {
    s.crlf += static_cast<std::int64_t>(c.size()) + 2;
    s.lf += static_cast<std::int64_t>(c.size()) + 1;
  }
  return s;
}

}  // namespace rolypoly::printer
