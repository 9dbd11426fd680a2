#include "record/previous_design.h"

#include <nlohmann/json.hpp>

#include "core/file_bytes.h"

namespace rolypoly::record {
namespace {

using nlohmann::json;

// What every rolypoly design wrote before design.json listed its files.
const char* const kAlwaysWritten[] = {"upper.stl",    "base.stl",    "toy.3mf",
                                      "toy.cura.3mf", "design.json", "regions/regions.json",
                                      "report.html",  "tilt.svg",    "tilt_polar.svg",
                                      "rocking.svg",  "section.svg", "tolerance.svg",
                                      "assembly.svg"};

bool stays_inside(const std::filesystem::path& p) {
  if (p.empty() || p.is_absolute() || p.has_root_name()) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

std::vector<std::string> listed_files(const json& d) {
  std::vector<std::string> names;
  const json* files = d.contains("files") ? &d["files"] : nullptr;
  if (files != nullptr && files->is_array()) {
    for (const json& f : *files)
      if (f.is_string()) names.push_back(f.get<std::string>());
    return names;
  }
  for (const char* n : kAlwaysWritten) names.push_back(n);
  if (d.contains("regions") && d["regions"].is_array())
    for (const json& r : d["regions"])
      if (r.is_object() && r.contains("file") && r["file"].is_string())
        names.push_back(r["file"].get<std::string>());
  return names;
}

}  // namespace

std::vector<std::filesystem::path> previous_design_files(const std::filesystem::path& folder) {
  Result<std::string> text = read_file_bytes(folder / "design.json", std::uint64_t{1} << 28);
  if (!text) return {};
  const json d = json::parse(*text, nullptr, false);
  if (d.is_discarded() || !d.is_object() || !d.contains("tool") || !d["tool"].is_object() ||
      d["tool"].value("name", "") != "rolypoly")
    return {};
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const std::string& name : listed_files(d)) {
    const std::filesystem::path p = std::filesystem::path(name).lexically_normal();
    if (!stays_inside(p)) continue;
    if (std::filesystem::is_regular_file(folder / p, ec)) out.push_back(p);
  }
  return out;
}

Status remove_previous_design(const std::filesystem::path& folder) {
  for (const std::filesystem::path& p : previous_design_files(folder)) {
    std::error_code ec;
    std::filesystem::remove(folder / p, ec);
    if (ec)
      return make_error(ErrorCode::kIo, "cannot remove the earlier design's file: " + ec.message(),
                        (folder / p).string());
  }
  std::error_code ec;
  if (std::filesystem::is_directory(folder / "regions", ec) &&
      std::filesystem::is_empty(folder / "regions", ec))
    std::filesystem::remove(folder / "regions", ec);
  return ok_status();
}

}  // namespace rolypoly::record
