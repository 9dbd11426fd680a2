#include "mesh/mesh_reader.h"

#include <fmt/format.h>

#include "core/file_bytes.h"
#include "core/text.h"
#include "mesh/read_detail.h"
#include "threemf/threemf_reader.h"

namespace rolypoly::mesh {
namespace {

bool starts_with_word(std::string_view text, std::string_view word) {
  return text.substr(0, word.size()) == word &&
         (text.size() == word.size() || detail::is_blank(text[word.size()]) ||
          text[word.size()] == '\n');
}

}  // namespace

std::string_view sniff_mesh_format(std::string_view bytes) {
  if (bytes.substr(0, 4) == std::string_view("PK\x03\x04", 4)) return "3mf";
  if (starts_with_word(bytes, "ply")) return "ply";
  // A binary STL whose size matches its triangle count.
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    for (int i = 3; i >= 0; --i) count = count << 8 | static_cast<unsigned char>(bytes[80 + i]);
    if (84 + 50ull * count == bytes.size()) return "stl";
  }
  if (detail::looks_like_ascii_stl(bytes)) return "stl";
  // OFF and OBJ: look at the first words of the first few lines with content.
  detail::LineReader lines(bytes.substr(0, 1 << 16), 1 << 16);
  std::string_view line;
  for (int seen = 0; seen < 64 && lines.next(line);) {
    detail::Tokens tokens(line);
    std::string_view word;
    if (!tokens.next(word) || word.front() == '#') continue;
    ++seen;
    if (seen == 1 && word.size() >= 3 && word.substr(word.size() - 3) == "OFF") return "off";
    if (word == "v" || word == "f" || word == "vn" || word == "vt" || word == "o" || word == "g" ||
        word == "mtllib" || word == "usemtl" || word == "s") {
      return "obj";
    }
    if (seen == 1) break;
  }
  return "";
}

Result<TriangleMesh> read_mesh_from_memory(std::string_view bytes, std::string_view format,
                                           std::string_view name_for_errors,
                                           const ReadLimits& caller_limits) {
  const ReadLimits limits = detail::effective_limits(caller_limits);
  if (bytes.size() > limits.max_file_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file has {} bytes, more than the limit of {} bytes; "
                                  "simplify the mesh or raise the limit",
                                  bytes.size(), limits.max_file_bytes),
                      std::string(name_for_errors));
  }
  std::string kind = ascii_lower(format);
  if (kind.empty()) {
    kind = std::string(sniff_mesh_format(bytes));
    if (kind.empty()) {
      return make_error(ErrorCode::kUnsupported,
                        bytes.empty() ? "the file is empty; export the mesh again"
                                      : "the file is not STL, OBJ, OFF, PLY or 3MF; export "
                                        "the mesh in one of these formats",
                        std::string(name_for_errors));
    }
  }
  if (kind == "stl") return detail::parse_stl(bytes, name_for_errors, limits);
  if (kind == "obj") return detail::parse_obj(bytes, name_for_errors, limits);
  if (kind == "off") return detail::parse_off(bytes, name_for_errors, limits);
  if (kind == "ply") return detail::parse_ply(bytes, name_for_errors, limits);
  if (kind == "3mf") return threemf::read_3mf_from_memory(bytes, name_for_errors, limits);
  return make_error(ErrorCode::kUnsupported,
                    fmt::format("unknown mesh format {}; use stl, obj, off, ply or 3mf",
                                detail::quote_token(format)),
                    std::string(name_for_errors));
}

Result<TriangleMesh> read_mesh(const std::filesystem::path& path, const ReadLimits& limits) {
  Result<std::string> bytes = read_file_bytes(path, limits.max_file_bytes);
  if (!bytes) return bytes.error();
  const std::string extension = ascii_lower(path.extension().string());
  std::string_view format;
  if (extension == ".stl" || extension == ".obj" || extension == ".off" || extension == ".ply" ||
      extension == ".3mf") {
    format = std::string_view(extension).substr(1);
  }
  Result<TriangleMesh> mesh = read_mesh_from_memory(*bytes, format, path.string(), limits);
  // A file whose content is plainly another format than its extension says (an OBJ
  // named .stl) is read as what it is; otherwise the error for its extension stands.
  if (!mesh && !format.empty() && mesh.error().code == ErrorCode::kParse) {
    const std::string_view sniffed = sniff_mesh_format(*bytes);
    if (!sniffed.empty() && sniffed != format) {
      Result<TriangleMesh> retry = read_mesh_from_memory(*bytes, sniffed, path.string(), limits);
      if (retry) return retry;
    }
  }
  return mesh;
}

}  // namespace rolypoly::mesh
