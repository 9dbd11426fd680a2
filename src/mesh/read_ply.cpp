// Stanford PLY: a text header ("ply", "format ...", "element name count",
// "property type name", "property list count_type item_type name", "end_header"), then
// the elements in ascii, binary_little_endian or binary_big_endian. Vertices are the
// `vertex` element's x y z, faces its `face` element's `vertex_indices` (or
// `vertex_index`) list; every other property and element is skipped.

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>

#include "mesh/read_detail.h"

namespace rolypoly::mesh::detail {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

bool parse_ply_type(std::string_view word, PlyType& type) {
  struct Named {
    std::string_view a, b;
    PlyType type;
  };
  static constexpr Named kTypes[] = {
      {"char", "int8", PlyType::kInt8},        {"uchar", "uint8", PlyType::kUint8},
      {"short", "int16", PlyType::kInt16},     {"ushort", "uint16", PlyType::kUint16},
      {"int", "int32", PlyType::kInt32},       {"uint", "uint32", PlyType::kUint32},
      {"float", "float32", PlyType::kFloat32}, {"double", "float64", PlyType::kFloat64}};
  for (const Named& n : kTypes) {
    if (word == n.a || word == n.b) {
      type = n.type;
      return true;
    }
  }
  return false;
}

std::size_t type_bytes(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool is_integer(PlyType type) { return type != PlyType::kFloat32 && type != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the item type of a list
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t header_line = 0;
  std::vector<PlyProperty> properties;

  // Bytes of one instance in a binary file when its lists are empty.
  std::uint64_t min_binary_bytes() const {
    std::uint64_t n = 0;
    for (const PlyProperty& p : properties) n += type_bytes(p.is_list ? p.count_type : p.type);
    return n;
  }
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
  std::uint64_t header_lines = 0;
};

Result<PlyHeader> parse_header(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits) {
  PlyHeader header;
  LineReader lines(bytes, limits.max_line_bytes);
  std::string_view line;
  if (!lines.next(line) || line != "ply") {
    if (lines.too_long()) return lines.too_long_error(name);
    return make_error(ErrorCode::kParse, "a PLY file starts with the line 'ply'; this is not PLY",
                      where_line(name, 1));
  }
  bool has_format = false;
  while (true) {
    if (!lines.next(line)) {
      if (lines.too_long()) return lines.too_long_error(name);
      return make_error(ErrorCode::kParse,
                        "the header has no 'end_header' line: the file is truncated or not PLY",
                        where_line(name, lines.line_number()));
    }
    const std::string where = where_line(name, lines.line_number());
    Tokens tokens(line);
    std::string_view word;
    if (!tokens.next(word)) continue;
    if (word == "end_header") break;
    if (word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string_view kind;
      tokens.next(kind);
      if (kind == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (kind == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (kind == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        return make_error(ErrorCode::kUnsupported,
                          fmt::format("unknown PLY format {}; expected ascii, "
                                      "binary_little_endian or binary_big_endian",
                                      quote_token(kind)),
                          where);
      }
      has_format = true;
    } else if (word == "element") {
      PlyElement element;
      std::string_view element_name;
      std::string_view count_text;
      if (!tokens.next(element_name) || !tokens.next(count_text) ||
          !parse_uint(count_text, element.count)) {
        return make_error(ErrorCode::kParse, "expected 'element <name> <count>'", where);
      }
      element.name = std::string(element_name);
      element.header_line = lines.line_number();
      header.elements.push_back(std::move(element));
    } else if (word == "property") {
      if (header.elements.empty()) {
        return make_error(ErrorCode::kParse, "a property before any element", where);
      }
      PlyProperty property;
      std::string_view type_word;
      std::string_view property_name;
      tokens.next(type_word);
      bool ok = true;
      if (type_word == "list") {
        std::string_view count_word;
        std::string_view item_word;
        property.is_list = true;
        ok = tokens.next(count_word) && tokens.next(item_word) &&
             parse_ply_type(count_word, property.count_type) &&
             parse_ply_type(item_word, property.type) && is_integer(property.count_type);
      } else {
        ok = parse_ply_type(type_word, property.type);
      }
      if (!ok || !tokens.next(property_name)) {
        return make_error(ErrorCode::kParse,
                          "expected 'property <type> <name>' or 'property list <integer "
                          "type> <type> <name>' with types char uchar short ushort int uint "
                          "float double (or int8 ... float64)",
                          where);
      }
      property.name = std::string(property_name);
      header.elements.back().properties.push_back(std::move(property));
    } else {
      return make_error(
          ErrorCode::kParse,
          fmt::format("unknown header line {}; the file is damaged or not PLY", quote_token(word)),
          where);
    }
  }
  if (!has_format) {
    return make_error(ErrorCode::kParse, "the header has no 'format' line",
                      where_line(name, lines.line_number()));
  }
  header.data_offset = lines.offset();
  header.header_lines = lines.line_number();
  return header;
}

// The values of the data section, in file order, from text or binary.
class PlyValues {
 public:
  PlyValues(std::string_view bytes, const PlyHeader& header, std::string_view name,
            const ReadLimits& limits)
      : bytes_(bytes),
        format_(header.format),
        pos_(header.data_offset),
        lines_(bytes.substr(header.data_offset), limits.max_line_bytes),
        line_base_(header.header_lines),
        name_(name) {}

  bool binary() const { return format_ != PlyFormat::kAscii; }
  std::uint64_t remaining_bytes() const {
    return binary() ? bytes_.size() - pos_ : lines_.remaining_bytes() + tokens_left_;
  }

  // Where the next value is: "toy.ply: byte 120" or "toy.ply:14".
  std::string where() const {
    if (binary()) return where_byte(name_, pos_);
    return where_line(name_, line_base_ + lines_.line_number());
  }
  // Where the value last read was (formatted only when an error needs it).
  std::string where_last() const {
    if (binary()) return where_byte(name_, last_pos_);
    return where_line(name_, line_base_ + lines_.line_number());
  }

  // Reads one value of `type`. False at the end of the data or on a malformed number,
  // with error() saying which.
  bool read(PlyType type, double& value) {
    if (binary()) return read_binary(type, value);
    std::string_view token;
    if (!next_token(token)) return false;
    if (is_integer(type)) {
      std::int64_t i = 0;
      if (!parse_int(token, i)) return fail_token(token, "an integer");
      value = static_cast<double>(i);
      return true;
    }
    if (!parse_double(token, value)) return fail_token(token, "a number");
    return true;
  }
  bool read_integer(PlyType type, std::int64_t& value) {
    if (binary()) {
      double d = 0;
      if (!read_binary(type, d)) return false;
      value = static_cast<std::int64_t>(d);  // exact: integer types have at most 32 bits
      return true;
    }
    std::string_view token;
    if (!next_token(token)) return false;
    if (!parse_int(token, value)) return fail_token(token, "an integer");
    return true;
  }

  Error error() const {
    if (lines_.too_long()) return lines_.too_long_error(name_);
    if (!bad_token_.empty()) {
      return make_error(ErrorCode::kParse, bad_token_, where_line(name_, bad_token_line_));
    }
    return make_error(ErrorCode::kParse,
                      "the file ends before all elements the header declares: it is "
                      "truncated; export it again",
                      where());
  }

 private:
  bool next_token(std::string_view& token) {
    while (!tokens_.next(token)) {
      std::string_view line;
      if (!lines_.next(line)) return false;
      tokens_ = Tokens(line);
      tokens_left_ = line.size();
    }
    return true;
  }
  bool fail_token(std::string_view token, std::string_view what) {
    bad_token_ = fmt::format("expected {}, found {}", what, quote_token(token));
    bad_token_line_ = line_base_ + lines_.line_number();
    return false;
  }
  bool read_binary(PlyType type, double& value) {
    const std::size_t n = type_bytes(type);
    if (bytes_.size() - pos_ < n) return false;
    last_pos_ = pos_;
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, n);
    pos_ += n;
    const bool big = format_ == PlyFormat::kBinaryBigEndian;
    if (big != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(raw[i], raw[n - 1 - i]);
    }
    switch (type) {
      case PlyType::kInt8:
        value = static_cast<std::int8_t>(raw[0]);
        break;
      case PlyType::kUint8:
        value = raw[0];
        break;
      case PlyType::kInt16:
        value = load<std::int16_t>(raw);
        break;
      case PlyType::kUint16:
        value = load<std::uint16_t>(raw);
        break;
      case PlyType::kInt32:
        value = load<std::int32_t>(raw);
        break;
      case PlyType::kUint32:
        value = load<std::uint32_t>(raw);
        break;
      case PlyType::kFloat32:
        value = load<float>(raw);
        break;
      case PlyType::kFloat64:
        value = load<double>(raw);
        break;
    }
    return true;
  }
  template <class T>
  static T load(const unsigned char* raw) {
    T v;
    std::memcpy(&v, raw, sizeof v);
    return v;
  }

  std::string_view bytes_;
  PlyFormat format_;
  std::size_t pos_;
  std::size_t last_pos_ = 0;
  LineReader lines_;
  Tokens tokens_{std::string_view()};
  std::size_t tokens_left_ = 0;
  std::uint64_t line_base_;
  std::string_view name_;
  std::string bad_token_;
  std::uint64_t bad_token_line_ = 0;
};

int find_property(const PlyElement& element, std::string_view a, std::string_view b = {}) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    const std::string& n = element.properties[i].name;
    if (n == a || (!b.empty() && n == b)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

Result<TriangleMesh> parse_ply(std::string_view bytes, std::string_view name,
                               const ReadLimits& limits) {
  if (bytes.empty()) {
    return make_error(ErrorCode::kParse, "the file is empty; export the mesh again",
                      std::string(name));
  }
  Result<PlyHeader> parsed = parse_header(bytes, name, limits);
  if (!parsed) return parsed.error();
  const PlyHeader& header = *parsed;

  const PlyElement* vertex_element = nullptr;
  const PlyElement* face_element = nullptr;
  int xyz[3] = {-1, -1, -1};
  int indices = -1;
  for (const PlyElement& e : header.elements) {
    if (e.name == "vertex" && !vertex_element) {
      vertex_element = &e;
      xyz[0] = find_property(e, "x");
      xyz[1] = find_property(e, "y");
      xyz[2] = find_property(e, "z");
      for (int i : xyz) {
        if (i < 0 || e.properties[i].is_list) {
          return make_error(ErrorCode::kParse, "the vertex element needs properties x, y and z",
                            where_line(name, e.header_line));
        }
      }
      if (e.count > limits.max_vertices) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("the file declares {} vertices, more than the limit of "
                                      "{}; simplify the mesh or raise the limit",
                                      e.count, limits.max_vertices),
                          where_line(name, e.header_line));
      }
    } else if (e.name == "face" && !face_element) {
      face_element = &e;
      indices = find_property(e, "vertex_indices", "vertex_index");
      if (indices < 0 || !e.properties[indices].is_list ||
          !is_integer(e.properties[indices].type)) {
        return make_error(ErrorCode::kParse,
                          "the face element needs a 'vertex_indices' list of integers",
                          where_line(name, e.header_line));
      }
      if (e.count > limits.max_triangles) {
        return make_error(ErrorCode::kLimit,
                          fmt::format("the file declares {} faces, more than the limit of {} "
                                      "triangles; simplify the mesh or raise the limit",
                                      e.count, limits.max_triangles),
                          where_line(name, e.header_line));
      }
    }
  }
  if (!vertex_element || !face_element || face_element->count == 0) {
    return no_triangles_error(name);
  }

  PlyValues values(bytes, header, name, limits);
  TriangleMesh mesh;
  const std::uint64_t vertex_count = vertex_element->count;
  std::vector<std::uint32_t> polygon;
  for (const PlyElement& e : header.elements) {
    if (e.properties.empty()) continue;  // holds no data whatever its count says
    // A count that cannot fit in what is left of the file is a lie: refuse it before
    // allocating for it (a text value takes at least two bytes, "0 ").
    const std::uint64_t min_bytes =
        values.binary() ? e.min_binary_bytes() : 2 * e.properties.size();
    if (e.count > (values.remaining_bytes() + 1) / min_bytes) {
      return make_error(ErrorCode::kParse,
                        fmt::format("the header declares {} {} elements, more than the {} "
                                    "bytes left can hold: the file is truncated or its count "
                                    "is wrong",
                                    e.count, quote_token(e.name), values.remaining_bytes()),
                        where_line(name, e.header_line));
    }
    const bool is_vertex = &e == vertex_element;
    const bool is_face = &e == face_element;
    if (is_vertex) mesh.vertices.reserve(e.count);
    if (is_face) mesh.triangles.reserve(e.count);
    for (std::uint64_t i = 0; i < e.count; ++i) {
      double point[3] = {0, 0, 0};
      for (std::size_t p = 0; p < e.properties.size(); ++p) {
        const PlyProperty& property = e.properties[p];
        if (property.is_list) {
          std::int64_t n = 0;
          if (!values.read_integer(property.count_type, n)) return values.error();
          const bool wanted = is_face && static_cast<int>(p) == indices;
          if (n < 0 || (wanted && n < 3)) {
            return make_error(ErrorCode::kParse,
                              fmt::format("{} {} has a list of {} items{}", e.name, i, n,
                                          wanted ? "; a face needs at least 3 vertices" : ""),
                              values.where_last());
          }
          if (static_cast<std::uint64_t>(n) > values.remaining_bytes()) return values.error();
          polygon.clear();
          for (std::int64_t k = 0; k < n; ++k) {
            std::int64_t index = 0;
            double ignored = 0;
            if (!(wanted ? values.read_integer(property.type, index)
                         : values.read(property.type, ignored))) {
              return values.error();
            }
            if (!wanted) continue;
            if (index < 0 || static_cast<std::uint64_t>(index) >= vertex_count) {
              return make_error(ErrorCode::kParse,
                                fmt::format("face {} refers to vertex {}, but the file has {} "
                                            "vertices, numbered from 0; repair the file",
                                            i, index, vertex_count),
                                values.where_last());
            }
            polygon.push_back(static_cast<std::uint32_t>(index));
          }
          if (wanted) {
            if (mesh.triangles.size() + (polygon.size() - 2) > limits.max_triangles) {
              return make_error(ErrorCode::kLimit,
                                fmt::format("more than the limit of {} triangles; simplify "
                                            "the mesh or raise the limit",
                                            limits.max_triangles),
                                values.where_last());
            }
            for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
              mesh.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
            }
          }
        } else {
          double value = 0;
          if (!values.read(property.type, value)) return values.error();
          if (!is_vertex) continue;
          for (int axis = 0; axis < 3; ++axis) {
            if (static_cast<int>(p) != xyz[axis]) continue;
            if (!std::isfinite(value)) {
              return make_error(ErrorCode::kParse,
                                fmt::format("vertex {} has a coordinate that is not a finite "
                                            "number (NaN or infinity); repair or export the "
                                            "mesh again",
                                            i),
                                values.where_last());
            }
            point[axis] = value;
          }
        }
      }
      if (is_vertex) mesh.vertices.emplace_back(point[0], point[1], point[2]);
    }
  }
  if (mesh.triangles.empty()) return no_triangles_error(name);
  return mesh;
}

}  // namespace rolypoly::mesh::detail
