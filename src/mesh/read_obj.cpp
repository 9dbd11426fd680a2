// Wavefront OBJ: `v x y z [w]` and `f v1[/vt[/vn]] v2 ... ` (1-based, negative = relative
// to the vertices read so far). Polygons are fanned from their first vertex; every other
// statement (vt, vn, g, o, usemtl, l, ...) is ignored.

#include <fmt/format.h>

#include <cmath>

#include "mesh/read_detail.h"

namespace rolypoly::mesh::detail {

Result<TriangleMesh> parse_obj(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits) {
  if (bytes.empty()) {
    return make_error(ErrorCode::kParse, "the file is empty; export the mesh again",
                      std::string(name));
  }
  TriangleMesh mesh;
  LineReader lines(bytes, limits.max_line_bytes);
  std::string_view line;
  std::vector<std::uint32_t> polygon;
  std::uint64_t face_number = 0;
  // Positive indices may name vertices defined later in the file: the largest one is
  // checked at the end, with the face and line where it appeared.
  std::uint64_t max_index = 0;
  std::uint64_t max_index_face = 0;
  std::uint64_t max_index_line = 0;
  while (lines.next(line)) {
    Tokens tokens(line);
    std::string_view word;
    if (!tokens.next(word)) continue;
    if (word == "v") {
      double xyz[3];
      for (double& c : xyz) {
        std::string_view number;
        if (!tokens.next(number) || !parse_double(number, c)) {
          return make_error(ErrorCode::kParse,
                            "a vertex ('v') needs three numbers x y z; the file is damaged",
                            where_line(name, lines.line_number()));
        }
        if (!std::isfinite(c)) {
          return make_error(ErrorCode::kParse,
                            fmt::format("coordinate {} is not a finite number; repair or "
                                        "export the mesh again",
                                        quote_token(number)),
                            where_line(name, lines.line_number()));
        }
      }
      if (mesh.vertices.size() >= limits.max_vertices) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("more than the limit of {} vertices; simplify the mesh "
                                      "or raise the limit",
                                      limits.max_vertices),
                          where_line(name, lines.line_number()));
      }
      mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (word == "f" || word == "fo") {
      ++face_number;
      polygon.clear();
      std::string_view corner;
      while (tokens.next(corner)) {
        const std::string_view index_text = corner.substr(0, corner.find('/'));
        std::int64_t index = 0;
        if (!parse_int(index_text, index) || index == 0) {
          return make_error(ErrorCode::kParse,
                            fmt::format("face {} has the vertex reference {}; references are "
                                        "non-zero integers (1 is the first vertex)",
                                        face_number, quote_token(corner)),
                            where_line(name, lines.line_number()));
        }
        const auto defined = static_cast<std::int64_t>(mesh.vertices.size());
        const std::int64_t zero_based = index > 0 ? index - 1 : defined + index;
        if (zero_based < 0 || zero_based > static_cast<std::int64_t>(UINT32_MAX - 1)) {
          return make_error(ErrorCode::kParse,
                            fmt::format("face {} refers to vertex {}, but only {} vertices "
                                        "are defined before it; repair the file",
                                        face_number, index, defined),
                            where_line(name, lines.line_number()));
        }
        if (static_cast<std::uint64_t>(zero_based) >= max_index && zero_based >= defined) {
          max_index = static_cast<std::uint64_t>(zero_based);
          max_index_face = face_number;
          max_index_line = lines.line_number();
        }
        polygon.push_back(static_cast<std::uint32_t>(zero_based));
      }
      if (polygon.size() < 3) {
        return make_error(ErrorCode::kParse,
                          fmt::format("face {} has {} vertices; a face needs at least 3",
                                      face_number, polygon.size()),
                          where_line(name, lines.line_number()));
      }
      if (mesh.triangles.size() + (polygon.size() - 2) > limits.max_triangles) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("more than the limit of {} triangles; simplify the mesh "
                                      "or raise the limit",
                                      limits.max_triangles),
                          where_line(name, lines.line_number()));
      }
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
      }
    }
  }
  if (lines.too_long()) return lines.too_long_error(name);
  if (max_index_face != 0 && max_index >= mesh.vertices.size()) {
    return make_error(ErrorCode::kParse,
                      fmt::format("face {} refers to vertex {}, but the file defines only {} "
                                  "vertices; repair the file",
                                  max_index_face, max_index + 1, mesh.vertices.size()),
                      where_line(name, max_index_line));
  }
  if (mesh.triangles.empty()) return no_triangles_error(name);
  return mesh;
}

}  // namespace rolypoly::mesh::detail
