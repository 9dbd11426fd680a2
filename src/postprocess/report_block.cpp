#include "postprocess/report_block.h"

#include <fmt/format.h>

#include "gcode/line_reader.h"

namespace rolypoly::postprocess {
namespace {

std::string_view trim_left(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

}  // namespace

std::string format_block(const ReportEntries& entries, std::string_view version) {
  std::string out = fmt::format("{} (rolypoly {})\n", kBlockBegin, version);
  for (const auto& [key, value] : entries)
    out += fmt::format("{}{} = {}\n", kEntryPrefix, key, value);
  out += kBlockEnd;
  out += '\n';
  return out;
}

BlockTracker::Kind BlockTracker::classify(std::string_view line) {
  if (in_block_) {
    if (starts_with(line, kBlockEnd)) in_block_ = false;
    return Kind::kOldBlock;
  }
  if (starts_with(line, kBlockBegin)) {
    in_block_ = true;
    return Kind::kOldBlock;
  }
  if (in_body_) return Kind::kBody;
  const std::string_view t = trim_left(line);
  if (t.empty() || t.front() == ';') return Kind::kHeader;
  in_body_ = true;
  return Kind::kBody;
}

void BodyHash::add_line(std::string_view line) {
  hash_.add(line);
  hash_.add("\n");
}

std::string BodyHash::text(std::uint64_t h) { return Fnv1a64::text(h); }

Result<BlockScan> scan_block(const std::filesystem::path& path) {
  BlockTracker tracker;
  BodyHash hash;
  BlockScan scan;
  Status s = gcode::read_lines(path, gcode::LineLimits{}, [&](std::string_view line, std::size_t) {
    if (tracker.classify(line) != BlockTracker::Kind::kOldBlock) {
      hash.add_line(line);
      return ok_status();
    }
    if (!scan.entries) scan.entries.emplace();
    if (starts_with(line, kEntryPrefix)) {
      std::string_view rest = line.substr(kEntryPrefix.size());
      const std::size_t eq = rest.find(" = ");
      if (eq != std::string_view::npos)
        scan.entries->emplace_back(std::string(rest.substr(0, eq)),
                                   std::string(rest.substr(eq + 3)));
    }
    return ok_status();
  });
  if (!s.ok()) return s.error();
  scan.body_hash = hash.value();
  return scan;
}

std::optional<std::string> entry(const ReportEntries& entries, std::string_view key) {
  for (const auto& [k, v] : entries)
    if (k == key) return v;
  return std::nullopt;
}

}  // namespace rolypoly::postprocess
