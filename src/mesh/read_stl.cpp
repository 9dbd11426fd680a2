// STL, binary and ASCII. Binary: an 80-byte header, a little-endian uint32 triangle
// count, then 50 bytes a triangle (normal, three vertices as float32, a uint16 attribute).
// The two are told apart by content, not by the header: many binary files start with
// "solid".

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "mesh/read_detail.h"

namespace rolypoly::mesh::detail {
namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kCountBytes = 4;
constexpr std::size_t kRecordBytes = 50;
// An ASCII facet takes at least this many bytes ("facet normal 0 0 0 outer loop ...").
constexpr std::size_t kMinAsciiFacetBytes = 64;

std::uint32_t load_le32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::big) {
    v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  }
  return v;
}

void load_le_floats(const char* p, float* out, int n) {
  std::memcpy(out, p, sizeof(float) * n);
  if constexpr (std::endian::native == std::endian::big) {
    for (int i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, &out[i], sizeof v);
      v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
      std::memcpy(&out[i], &v, sizeof v);
    }
  }
}

bool is_text_byte(unsigned char c) {
  return (c >= 0x20 && c < 0x7f) || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
}

Result<TriangleMesh> parse_binary_stl(std::string_view bytes, std::string_view name,
                                      const ReadLimits& limits) {
  constexpr std::size_t kPrefix = kHeaderBytes + kCountBytes;
  if (bytes.size() < kPrefix) {
    return make_error(ErrorCode::kParse,
                      fmt::format("the file has {} bytes, too short for a binary STL (80-byte "
                                  "header and a triangle count) and not an ASCII STL; the "
                                  "file is truncated or not an STL",
                                  bytes.size()),
                      where_byte(name, bytes.size()));
  }
  const std::uint64_t count = load_le32(bytes.data() + kHeaderBytes);
  if (count > limits.max_triangles || 3 * count > limits.max_vertices) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file declares {} triangles, more than the limit of {} "
                                  "triangles and {} vertices; simplify the mesh or raise the "
                                  "limit",
                                  count, limits.max_triangles, limits.max_vertices),
                      where_byte(name, kHeaderBytes));
  }
  const std::uint64_t needed = kPrefix + kRecordBytes * count;
  if (needed > bytes.size()) {
    const std::uint64_t whole = (bytes.size() - kPrefix) / kRecordBytes;
    return make_error(ErrorCode::kParse,
                      fmt::format("the header declares {} triangles ({} bytes) but the file "
                                  "has {} bytes, room for {} triangles: the file is truncated "
                                  "or its triangle count is wrong; export it again",
                                  count, needed, bytes.size(), whole),
                      where_byte(name, kHeaderBytes));
  }
  // Bytes past the declared triangles are ignored: some exporters pad their files.
  if (count == 0) return no_triangles_error(name);

  TriangleMesh mesh;
  mesh.vertices.resize(3 * count);
  mesh.triangles.resize(count);
  const char* record = bytes.data() + kPrefix;
  for (std::uint64_t t = 0; t < count; ++t, record += kRecordBytes) {
    float xyz[9];
    load_le_floats(record + 12, xyz, 9);  // after the normal, which is recomputed later
    const bool finite = std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]) &&
                        std::isfinite(xyz[3]) && std::isfinite(xyz[4]) && std::isfinite(xyz[5]) &&
                        std::isfinite(xyz[6]) && std::isfinite(xyz[7]) && std::isfinite(xyz[8]);
    if (!finite) {
      return make_error(ErrorCode::kParse,
                        fmt::format("triangle {} has a coordinate that is not a finite number "
                                    "(NaN or infinity); repair or export the mesh again",
                                    t),
                        where_byte(name, static_cast<std::uint64_t>(record - bytes.data())));
    }
    const auto v = static_cast<std::uint32_t>(3 * t);
    mesh.vertices[v] = Vec3(xyz[0], xyz[1], xyz[2]);
    mesh.vertices[v + 1] = Vec3(xyz[3], xyz[4], xyz[5]);
    mesh.vertices[v + 2] = Vec3(xyz[6], xyz[7], xyz[8]);
    mesh.triangles[t] = {v, v + 1, v + 2};
  }
  return mesh;
}

Result<TriangleMesh> parse_ascii_stl(std::string_view bytes, std::string_view name,
                                     const ReadLimits& limits) {
  TriangleMesh mesh;
  const std::size_t expected = bytes.size() / kMinAsciiFacetBytes;
  mesh.triangles.reserve(std::min<std::uint64_t>(expected, limits.max_triangles));
  mesh.vertices.reserve(std::min<std::uint64_t>(3 * expected, limits.max_vertices));

  LineReader lines(bytes, limits.max_line_bytes);
  std::string_view line;
  bool in_facet = false;
  std::uint64_t facet_line = 0;
  std::size_t facet_first_vertex = 0;
  while (lines.next(line)) {
    Tokens tokens(line);
    std::string_view word;
    if (!tokens.next(word)) continue;
    const std::string where = where_line(name, lines.line_number());
    if (equals_ignoring_case(word, "vertex")) {
      if (!in_facet) {
        return make_error(ErrorCode::kParse, "'vertex' outside a facet; the file is damaged",
                          where);
      }
      double xyz[3];
      for (double& c : xyz) {
        std::string_view number;
        if (!tokens.next(number) || !parse_double(number, c)) {
          return make_error(ErrorCode::kParse,
                            "a vertex needs three numbers (x y z); the file is damaged", where);
        }
        if (!std::isfinite(c)) {
          return make_error(ErrorCode::kParse,
                            fmt::format("coordinate {} is not a finite number; repair or "
                                        "export the mesh again",
                                        quote_token(number)),
                            where);
        }
      }
      if (mesh.vertices.size() >= limits.max_vertices) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("more than the limit of {} vertices; simplify the mesh "
                                      "or raise the limit",
                                      limits.max_vertices),
                          where);
      }
      mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (equals_ignoring_case(word, "facet")) {
      if (in_facet) {
        return make_error(
            ErrorCode::kParse,
            fmt::format("'facet' inside the facet that starts at line {}; the file is damaged",
                        facet_line),
            where);
      }
      in_facet = true;
      facet_line = lines.line_number();
      facet_first_vertex = mesh.vertices.size();
    } else if (equals_ignoring_case(word, "endfacet")) {
      if (!in_facet) {
        return make_error(ErrorCode::kParse, "'endfacet' without 'facet'; the file is damaged",
                          where);
      }
      const std::size_t n = mesh.vertices.size() - facet_first_vertex;
      if (n < 3) {
        return make_error(ErrorCode::kParse,
                          fmt::format("the facet that starts at line {} has {} vertices; a "
                                      "facet needs 3",
                                      facet_line, n),
                          where);
      }
      if (mesh.triangles.size() + (n - 2) > limits.max_triangles) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("more than the limit of {} triangles; simplify the mesh "
                                      "or raise the limit",
                                      limits.max_triangles),
                          where);
      }
      // A facet is a triangle; a rare polygon facet is fanned from its first vertex.
      const auto first = static_cast<std::uint32_t>(facet_first_vertex);
      for (std::size_t k = 1; k + 1 < n; ++k) {
        mesh.triangles.push_back({first, static_cast<std::uint32_t>(first + k),
                                  static_cast<std::uint32_t>(first + k + 1)});
      }
      in_facet = false;
    } else if (equals_ignoring_case(word, "outer") || equals_ignoring_case(word, "endloop") ||
               equals_ignoring_case(word, "solid") || equals_ignoring_case(word, "endsolid")) {
      // Structure only; files with several solids are read as one mesh.
    } else {
      return make_error(ErrorCode::kParse,
                        fmt::format("unexpected {} in an ASCII STL (expected solid, facet, "
                                    "outer loop, vertex, endloop, endfacet or endsolid); the "
                                    "file is damaged or not an STL",
                                    quote_token(word)),
                        where);
    }
  }
  if (lines.too_long()) return lines.too_long_error(name);
  if (in_facet) {
    return make_error(ErrorCode::kParse,
                      fmt::format("the file ends inside the facet that starts at line {}: it "
                                  "is truncated; export it again",
                                  facet_line),
                      where_line(name, lines.line_number()));
  }
  if (mesh.triangles.empty()) return no_triangles_error(name);
  return mesh;
}

}  // namespace

bool looks_like_ascii_stl(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && (is_blank(bytes[i]) || bytes[i] == '\n')) ++i;
  if (bytes.size() - i < 5 || !equals_ignoring_case(bytes.substr(i, 5), "solid")) return false;
  // The first line is "solid <name>" (the name may be UTF-8 but holds no NUL). Binary
  // headers that start with "solid" are followed by a count and float32s, which are
  // never all text; an ASCII STL continues with text, and its next word is "facet" or
  // "endsolid".
  const std::size_t nl = bytes.find('\n', i);
  const std::string_view first_line = bytes.substr(i, nl == std::string_view::npos ? nl : nl - i);
  if (first_line.find('\0') != std::string_view::npos) return false;
  if (nl == std::string_view::npos) return true;  // "solid name" alone: ASCII, no facets
  constexpr std::size_t kChecked = 1024;
  const std::string_view after = bytes.substr(nl + 1, kChecked);
  for (char c : after) {
    if (!is_text_byte(static_cast<unsigned char>(c))) return false;
  }
  Tokens tokens(after);
  std::string_view word;
  if (!tokens.next(word)) return true;
  return equals_ignoring_case(word, "facet") || equals_ignoring_case(word, "endsolid");
}

Result<TriangleMesh> parse_stl(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits) {
  if (bytes.empty()) {
    return make_error(ErrorCode::kParse, "the file is empty; export the mesh again",
                      std::string(name));
  }
  // A binary file whose size matches its count exactly is binary whatever its header
  // says; otherwise text that reads like an ASCII STL is ASCII.
  if (bytes.size() >= kHeaderBytes + kCountBytes) {
    const std::uint64_t count = load_le32(bytes.data() + kHeaderBytes);
    if (kHeaderBytes + kCountBytes + kRecordBytes * count == bytes.size()) {
      return parse_binary_stl(bytes, name, limits);
    }
  }
  if (looks_like_ascii_stl(bytes)) return parse_ascii_stl(bytes, name, limits);
  return parse_binary_stl(bytes, name, limits);
}

}  // namespace rolypoly::mesh::detail
