// Object File Format: a header word (OFF, or with prefixes ST, C, N: COFF, NOFF, STOFF...),
// "vertices faces edges", one vertex a line (x y z, then ignored colours or normals), one
// face a line ("n i1 ... in", then an ignored colour). '#' starts a comment.

#include <fmt/format.h>

#include <cmath>

#include "mesh/read_detail.h"

namespace rolypoly::mesh::detail {
namespace {

// The next line with something on it, comments removed.
bool next_content_line(LineReader& lines, std::string_view& line) {
  while (lines.next(line)) {
    line = line.substr(0, line.find('#'));
    Tokens tokens(line);
    std::string_view word;
    if (tokens.next(word)) return true;
  }
  return false;
}

// The shortest vertex line is "0 0 0\n", the shortest face line "3 0 1 2\n".
constexpr std::uint64_t kMinVertexLineBytes = 6;
constexpr std::uint64_t kMinFaceLineBytes = 8;

}  // namespace

Result<TriangleMesh> parse_off(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits) {
  if (bytes.empty()) {
    return make_error(ErrorCode::kParse, "the file is empty; export the mesh again",
                      std::string(name));
  }
  LineReader lines(bytes, limits.max_line_bytes);
  std::string_view line;
  auto truncated = [&](std::string_view what) {
    if (lines.too_long()) return lines.too_long_error(name);
    return make_error(
        ErrorCode::kParse,
        fmt::format("the file ends before {}: it is truncated; export it again", what),
        where_line(name, lines.line_number()));
  };
  if (!next_content_line(lines, line)) return truncated("its OFF header");
  Tokens header(line);
  std::string_view word;
  header.next(word);
  const bool is_off = word.size() >= 3 && word.substr(word.size() - 3) == "OFF";
  if (!is_off) {
    return make_error(ErrorCode::kParse,
                      fmt::format("an OFF file starts with 'OFF', not {}", quote_token(word)),
                      where_line(name, lines.line_number()));
  }
  const std::string_view prefix = word.substr(0, word.size() - 3);
  if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos) {
    return make_error(ErrorCode::kUnsupported,
                      fmt::format("{} files (not 3D) are not supported; convert to 3D OFF, "
                                  "STL or OBJ",
                                  quote_token(word)),
                      where_line(name, lines.line_number()));
  }
  std::string_view count_text[3];
  int counts_found = 0;
  std::string_view token;
  while (counts_found < 3 && header.next(token)) count_text[counts_found++] = token;
  if (counts_found > 0 && token == "BINARY") {
    return make_error(ErrorCode::kUnsupported,
                      "binary OFF is not supported; convert it to ASCII OFF, STL or PLY",
                      where_line(name, lines.line_number()));
  }
  if (counts_found < 2) {
    // The counts are on their own line (the usual layout).
    if (!next_content_line(lines, line)) return truncated("its vertex and face counts");
    Tokens count_tokens(line);
    counts_found = 0;
    while (counts_found < 3 && count_tokens.next(token)) count_text[counts_found++] = token;
  }
  std::uint64_t vertex_count = 0;
  std::uint64_t face_count = 0;
  if (counts_found < 2 || !parse_uint(count_text[0], vertex_count) ||
      !parse_uint(count_text[1], face_count)) {
    return make_error(ErrorCode::kParse,
                      "expected the vertex, face and edge counts (three integers)",
                      where_line(name, lines.line_number()));
  }
  const std::string counts_where = where_line(name, lines.line_number());
  if (vertex_count > limits.max_vertices) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file declares {} vertices, more than the limit of {}; "
                                  "simplify the mesh or raise the limit",
                                  vertex_count, limits.max_vertices),
                      counts_where);
  }
  if (face_count > limits.max_triangles) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file declares {} faces, more than the limit of {} "
                                  "triangles; simplify the mesh or raise the limit",
                                  face_count, limits.max_triangles),
                      counts_where);
  }
  // Counts that cannot fit in what is left of the file are lies: refuse them before
  // allocating for them.
  if (vertex_count * kMinVertexLineBytes + face_count * kMinFaceLineBytes >
      lines.remaining_bytes() + 1) {
    return make_error(ErrorCode::kParse,
                      fmt::format("the file declares {} vertices and {} faces but has only {} "
                                  "bytes left: it is truncated or its counts are wrong",
                                  vertex_count, face_count, lines.remaining_bytes()),
                      counts_where);
  }

  TriangleMesh mesh;
  mesh.vertices.reserve(vertex_count);
  mesh.triangles.reserve(face_count);
  for (std::uint64_t v = 0; v < vertex_count; ++v) {
    if (!next_content_line(lines, line)) {
      return truncated(fmt::format("vertex {} of {}", v + 1, vertex_count));
    }
    Tokens tokens(line);
    double xyz[3];
    for (double& c : xyz) {
      std::string_view number;
      if (!tokens.next(number) || !parse_double(number, c)) {
        return make_error(ErrorCode::kParse, fmt::format("vertex {} needs three numbers x y z", v),
                          where_line(name, lines.line_number()));
      }
      if (!std::isfinite(c)) {
        return make_error(ErrorCode::kParse,
                          fmt::format("vertex {} has the coordinate {}, not a finite number; "
                                      "repair or export the mesh again",
                                      v, quote_token(number)),
                          where_line(name, lines.line_number()));
      }
    }
    mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  std::vector<std::uint32_t> polygon;
  for (std::uint64_t f = 0; f < face_count; ++f) {
    if (!next_content_line(lines, line)) {
      return truncated(fmt::format("face {} of {}", f + 1, face_count));
    }
    const std::string where = where_line(name, lines.line_number());
    Tokens tokens(line);
    std::uint64_t n = 0;
    std::string_view number;
    if (!tokens.next(number) || !parse_uint(number, n) || n < 3) {
      return make_error(ErrorCode::kParse,
                        fmt::format("face {} must start with its vertex count, at least 3, "
                                    "not {}",
                                    f, quote_token(number)),
                        where);
    }
    polygon.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      std::uint64_t index = 0;
      if (!tokens.next(number)) {
        return make_error(ErrorCode::kParse,
                          fmt::format("face {} declares {} vertices but lists {}", f, n, k), where);
      }
      if (!parse_uint(number, index) || index >= vertex_count) {
        return make_error(ErrorCode::kParse,
                          fmt::format("face {} refers to vertex {}, but the file has {} "
                                      "vertices, numbered from 0; repair the file",
                                      f, quote_token(number), vertex_count),
                          where);
      }
      polygon.push_back(static_cast<std::uint32_t>(index));
    }
    if (mesh.triangles.size() + (n - 2) > limits.max_triangles) {
      return make_error(ErrorCode::kLimit,
                        fmt::format("more than the limit of {} triangles; simplify the mesh or "
                                    "raise the limit",
                                    limits.max_triangles),
                        where);
    }
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  if (lines.too_long()) return lines.too_long_error(name);
  if (mesh.triangles.empty()) return no_triangles_error(name);
  return mesh;
}

}  // namespace rolypoly::mesh::detail
