#include "threemf/threemf_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <pugixml.hpp>
#include <unordered_map>

#include "core/file_bytes.h"
#include "core/text.h"
#include "mesh/read_detail.h"
#include "threemf/zip_archive.h"

namespace rolypoly::threemf {
namespace {

using mesh::detail::parse_double;
using mesh::detail::parse_uint;
using mesh::detail::quote_token;

constexpr std::string_view kModelRelationship =
    "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
constexpr std::string_view kProductionNamespace =
    "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";
// Required extensions that only add information we may ignore (materials, colours,
// build-plate bookkeeping); any other required extension could change the geometry.
constexpr std::string_view kIgnorableExtensions[] = {
    "http://schemas.microsoft.com/3dmanufacturing/core/2015/02",
    "http://schemas.microsoft.com/3dmanufacturing/material/2015/02",
    "http://schemas.microsoft.com/3dmanufacturing/production/2015/06",
    "http://schemas.microsoft.com/3dmanufacturing/trianglesets/2021/07",
};
constexpr int kMaxComponentDepth = 32;
constexpr std::uint64_t kMaxComponentExpansions = 1'000'000;

struct Unit {
  std::string_view name;
  double mm;
};
constexpr Unit kUnits[] = {{"micron", 0.001}, {"millimeter", 1.0}, {"centimeter", 10.0},
                           {"inch", 25.4},    {"foot", 304.8},     {"meter", 1000.0}};

// x' = linear x + translation. 3MF writes "m00 m01 m02 m10 ... m32" for row vectors
// (p' = p M), so linear is M's upper 3x3 transposed and translation its last row.
struct Affine {
  Mat3 linear = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  Vec3 apply(const Vec3& p) const { return linear * p + translation; }
  Affine then_inner(const Affine& inner) const {
    return Affine{linear * inner.linear, linear * inner.translation + translation};
  }
};

// The element names of one part, with the prefix its root uses for the core namespace.
struct Names {
  explicit Names(std::string prefix)
      : resources(prefix + "resources"),
        object(prefix + "object"),
        mesh(prefix + "mesh"),
        vertices(prefix + "vertices"),
        vertex(prefix + "vertex"),
        triangles(prefix + "triangles"),
        triangle(prefix + "triangle"),
        components(prefix + "components"),
        component(prefix + "component"),
        build(prefix + "build"),
        item(prefix + "item") {}
  std::string resources, object, mesh, vertices, vertex, triangles, triangle, components, component,
      build, item;
};

// One model part of the package, parsed.
struct Part {
  std::string path;  // entry name, e.g. "3D/3dmodel.model"
  std::string text;  // the XML as read, for line numbers
  pugi::xml_document doc;
  pugi::xml_node model;
  std::unique_ptr<Names> names;
  std::string production_path;  // the attribute naming another part, e.g. "p:path"
  double unit_mm = 1.0;
  std::unordered_map<std::uint64_t, pugi::xml_node> objects;

  std::uint64_t line_of(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    const auto end = text.begin() + std::min<std::ptrdiff_t>(offset, text.size());
    return 1 + static_cast<std::uint64_t>(std::count(text.begin(), end, '\n'));
  }
};

// Where the parts come from: a zip archive, or one model part given as XML (the model
// alone, so that its reading can be fuzzed and tested apart from the archive).
class Package {
 public:
  explicit Package(ZipReader zip) : zip_(std::move(zip)) {}
  explicit Package(std::string_view model_xml)
      : model_names_{std::string(kModelPart)}, model_xml_(model_xml) {}

  const std::vector<std::string>& entry_names() const {
    return zip_ ? zip_->entry_names() : model_names_;
  }
  std::optional<std::size_t> find(std::string_view entry_name) const {
    if (zip_) return zip_->find(entry_name);
    if (!equals_ignoring_case(entry_name, kModelPart)) return std::nullopt;
    return 0;
  }
  Result<std::string> read(std::size_t index) {
    if (zip_) return zip_->read(index);
    return std::string(model_xml_);
  }

  static constexpr std::string_view kModelPart = "3D/3dmodel.model";

 private:
  std::optional<ZipReader> zip_;
  std::vector<std::string> model_names_;
  std::string_view model_xml_;
};

// Triangle ranges [first, last] of an object's mesh that are not model parts.
using TriangleRanges = std::vector<std::pair<std::uint64_t, std::uint64_t>>;

class Reader {
 public:
  Reader(Package package, std::string_view name, const mesh::ReadLimits& limits)
      : package_(std::move(package)), name_(name), limits_(limits) {}

  Result<std::vector<BuildObject>> run();
  const SkippedVolumes& skipped() const { return skipped_; }

 private:
  std::string where(const Part& part, pugi::xml_node node) const {
    return fmt::format("{}: {}: line {}", name_, part.path, part.line_of(node.offset_debug()));
  }
  Error error_at(ErrorCode code, const Part& part, pugi::xml_node node, std::string message) {
    return make_error(code, std::move(message), where(part, node));
  }
  Result<std::string> find_root_part();
  Result<Part*> load_part(std::string_view path, const Part* from, pugi::xml_node from_node);
  Status parse_transform(const Part& part, pugi::xml_node node, Affine& out);
  Status expand(Part& part, std::uint64_t object_id, pugi::xml_node referrer,
                const Affine& transform, int depth, mesh::TriangleMesh& out);
  Status append_mesh(const Part& part, std::uint64_t object_id, pugi::xml_node mesh_node,
                     const Affine& transform, mesh::TriangleMesh& out);
  bool is_skipped(const Part& part, std::uint64_t object_id, std::uint64_t triangle) const;

  Package package_;
  std::string name_;
  mesh::ReadLimits limits_;
  std::map<std::string, std::unique_ptr<Part>> parts_;        // by lower-case path
  std::vector<std::pair<const Part*, std::uint64_t>> stack_;  // objects being expanded
  std::uint64_t vertices_ = 0;  // over all build items, against the limits
  std::uint64_t triangles_ = 0;
  std::uint64_t expansions_ = 0;
  const Part* root_ = nullptr;
  std::unordered_map<std::uint64_t, TriangleRanges> non_part_ranges_;  // of the root part
  SkippedVolumes skipped_;
};

std::string_view local_name(std::string_view qualified) {
  const std::size_t colon = qualified.find(':');
  return colon == std::string_view::npos ? qualified : qualified.substr(colon + 1);
}

// PrusaSlicer's Metadata/Slic3r_PE_model.config: per object, the volumes (triangle ranges)
// whose volume_type is not ModelPart (ParameterModifier, NegativeVolume, SupportBlocker,
// SupportEnforcer), or, from older versions, that have modifier = 1.
std::unordered_map<std::uint64_t, TriangleRanges> prusa_non_part_volumes(std::string_view xml,
                                                                         SkippedVolumes& skipped) {
  std::unordered_map<std::uint64_t, TriangleRanges> out;
  pugi::xml_document doc;
  if (!doc.load_buffer(xml.data(), xml.size())) return out;
  for (pugi::xml_node object : doc.child("config").children("object")) {
    std::uint64_t id = 0;
    if (!parse_uint(trim(object.attribute("id").value()), id)) continue;
    for (pugi::xml_node volume : object.children("volume")) {
      std::string kind;
      for (pugi::xml_node m : volume.children("metadata")) {
        const std::string_view key = m.attribute("key").value();
        if (key == "volume_type" && std::string_view(m.attribute("value").value()) != "ModelPart")
          kind = m.attribute("value").value();
        if (key == "modifier" && std::string_view(m.attribute("value").value()) == "1" &&
            kind.empty())
          kind = "modifier";
      }
      std::uint64_t first = 0, last = 0;
      if (kind.empty() || !parse_uint(trim(volume.attribute("firstid").value()), first) ||
          !parse_uint(trim(volume.attribute("lastid").value()), last) || last < first)
        continue;
      out[id].emplace_back(first, last);
      skipped.add(kind);
    }
  }
  return out;
}

// Cura's 3MF marks a modifier mesh by per-object settings (cura:infill_mesh and the like).
std::string cura_mesh_kind(pugi::xml_node object) {
  for (pugi::xml_node group = object.first_child(); group; group = group.next_sibling()) {
    if (local_name(group.name()) != "metadatagroup") continue;
    for (pugi::xml_node m = group.first_child(); m; m = m.next_sibling()) {
      const std::string_view name = m.attribute("name").value();
      if (name != "cura:infill_mesh" && name != "cura:cutting_mesh" &&
          name != "cura:anti_overhang_mesh" && name != "cura:support_mesh")
        continue;
      if (ascii_lower(trim(m.child_value())) == "true") return std::string(name);
    }
  }
  return {};
}

Result<std::string> Reader::find_root_part() {
  // The package's relationships name the model part; a package without them (or with
  // a broken one) falls back to the usual names.
  if (const auto rels = package_.find("_rels/.rels")) {
    Result<std::string> text = package_.read(*rels);
    if (!text) return text.error();
    pugi::xml_document doc;
    if (doc.load_buffer(text->data(), text->size(), pugi::parse_default, pugi::encoding_utf8)) {
      for (pugi::xml_node r = doc.document_element().first_child(); r; r = r.next_sibling()) {
        if (local_name(r.name()) != "Relationship") continue;
        if (trim(r.attribute("Type").value()) != kModelRelationship) continue;
        std::string_view target = trim(r.attribute("Target").value());
        while (!target.empty() && target.front() == '/') target.remove_prefix(1);
        if (package_.find(target)) return std::string(target);
      }
    }
  }
  if (package_.find("3D/3dmodel.model")) return std::string("3D/3dmodel.model");
  for (const std::string& entry : package_.entry_names()) {
    if (entry.size() > 6 && ascii_lower(entry.substr(entry.size() - 6)) == ".model") return entry;
  }
  return make_error(ErrorCode::kParse,
                    "the archive has no 3D model part (3D/3dmodel.model); it is not a 3MF "
                    "file or it is damaged",
                    name_);
}

Result<Part*> Reader::load_part(std::string_view path, const Part* from, pugi::xml_node from_node) {
  std::string_view clean = path;
  while (!clean.empty() && clean.front() == '/') clean.remove_prefix(1);
  const std::string key = ascii_lower(clean);
  if (auto it = parts_.find(key); it != parts_.end()) return it->second.get();
  const auto index = package_.find(clean);
  if (!index) {
    const std::string message = fmt::format(
        "the model part {} is not in the archive; the file is damaged", quote_token(path));
    if (from) return error_at(ErrorCode::kParse, *from, from_node, message);
    return make_error(ErrorCode::kParse, message, name_);
  }
  auto part = std::make_unique<Part>();
  part->path = package_.entry_names()[*index];
  Result<std::string> text = package_.read(*index);
  if (!text) return text.error();
  part->text = std::move(*text);
  const pugi::xml_parse_result parsed = part->doc.load_buffer(
      part->text.data(), part->text.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    return make_error(
        ErrorCode::kParse,
        fmt::format("the model is not well-formed XML ({}); the file is damaged",
                    parsed.description()),
        fmt::format("{}: {}: line {}", name_, part->path, part->line_of(parsed.offset)));
  }
  part->model = part->doc.document_element();
  const std::string_view root_name = part->model.name();
  if (local_name(root_name) != "model") {
    return error_at(
        ErrorCode::kParse, *part, part->model,
        fmt::format("the model part's root element is {}, not 'model'", quote_token(root_name)));
  }
  part->names = std::make_unique<Names>(
      std::string(root_name.substr(0, root_name.size() - std::string_view("model").size())));

  // Namespace prefixes, for the production extension's path attribute and for required
  // extensions.
  std::unordered_map<std::string, std::string> namespaces;
  for (pugi::xml_attribute a = part->model.first_attribute(); a; a = a.next_attribute()) {
    const std::string_view attribute = a.name();
    if (attribute.substr(0, 6) == "xmlns:") {
      namespaces[std::string(attribute.substr(6))] = a.value();
      if (trim(a.value()) == kProductionNamespace) {
        part->production_path = std::string(attribute.substr(6)) + ":path";
      }
    }
  }
  mesh::detail::Tokens required(part->model.attribute("requiredextensions").value());
  for (std::string_view prefix; required.next(prefix);) {
    const auto it = namespaces.find(std::string(prefix));
    const std::string uri = it == namespaces.end() ? std::string(prefix) : it->second;
    const bool ignorable =
        std::find(std::begin(kIgnorableExtensions), std::end(kIgnorableExtensions), trim(uri)) !=
        std::end(kIgnorableExtensions);
    if (!ignorable) {
      return error_at(ErrorCode::kUnsupported, *part, part->model,
                      fmt::format("the model requires the 3MF extension {}, which rolypoly "
                                  "does not read; export the model as a plain 3MF mesh or STL",
                                  quote_token(uri, 200)));
    }
  }

  const std::string_view unit = trim(part->model.attribute("unit").value());
  bool unit_known = unit.empty();
  for (const Unit& u : kUnits) {
    if (unit == u.name) {
      part->unit_mm = u.mm;
      unit_known = true;
    }
  }
  if (!unit_known) {
    return error_at(ErrorCode::kUnsupported, *part, part->model,
                    fmt::format("unknown unit {}; 3MF units are micron, millimeter, "
                                "centimeter, inch, foot and meter",
                                quote_token(unit)));
  }

  const Names& names = *part->names;
  const pugi::xml_node resources = part->model.child(names.resources.c_str());
  for (pugi::xml_node object = resources.child(names.object.c_str()); object;
       object = object.next_sibling(names.object.c_str())) {
    std::uint64_t id = 0;
    if (!parse_uint(trim(object.attribute("id").value()), id)) {
      return error_at(ErrorCode::kParse, *part, object,
                      "an object needs a numeric 'id'; the file is damaged");
    }
    if (!part->objects.emplace(id, object).second) {
      return error_at(ErrorCode::kParse, *part, object,
                      fmt::format("a second object with id {}; the file is damaged", id));
    }
  }
  Part* result = part.get();
  parts_.emplace(key, std::move(part));
  return result;
}

Status Reader::parse_transform(const Part& part, pugi::xml_node node, Affine& out) {
  out = Affine{};
  const pugi::xml_attribute attribute = node.attribute("transform");
  if (!attribute) return ok_status();
  mesh::detail::Tokens tokens(attribute.value());
  double m[12];
  int n = 0;
  for (std::string_view token; n < 13 && tokens.next(token); ++n) {
    if (n == 12 || !parse_double(token, m[n]) || !std::isfinite(m[n])) {
      n = -1;
      break;
    }
  }
  if (n != 12) {
    return error_at(ErrorCode::kParse, part, node,
                    "a transform is 12 finite numbers (m00 m01 m02 m10 ... m32); the file is "
                    "damaged");
  }
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) out.linear(col, row) = m[3 * row + col];
  }
  out.translation = Vec3(m[9], m[10], m[11]);
  return ok_status();
}

Status Reader::append_mesh(const Part& part, std::uint64_t object_id, pugi::xml_node mesh_node,
                           const Affine& transform, mesh::TriangleMesh& out) {
  const Names& names = *part.names;
  const std::size_t base = out.vertices.size();
  const pugi::xml_node vertices = mesh_node.child(names.vertices.c_str());
  for (pugi::xml_node v = vertices.child(names.vertex.c_str()); v;
       v = v.next_sibling(names.vertex.c_str())) {
    double xyz[3];
    static constexpr const char* kAxes[3] = {"x", "y", "z"};
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view text = trim(v.attribute(kAxes[axis]).value());
      if (!parse_double(text, xyz[axis]) || !std::isfinite(xyz[axis])) {
        return error_at(
            ErrorCode::kParse, part, v,
            fmt::format("vertex {} of object {} has {}={}, not a finite number; "
                        "repair or export the model again",
                        out.vertices.size() - base, object_id, kAxes[axis], quote_token(text)));
      }
    }
    if (vertices_ >= limits_.max_vertices) {
      return error_at(ErrorCode::kLimit, part, v,
                      fmt::format("more than the limit of {} vertices; simplify the model or "
                                  "raise the limit",
                                  limits_.max_vertices));
    }
    ++vertices_;
    // Finite coordinates and finite transforms can still overflow together.
    const Vec3 placed = transform.apply(Vec3(xyz[0], xyz[1], xyz[2]));
    if (!placed.allFinite()) {
      return error_at(ErrorCode::kParse, part, v,
                      fmt::format("vertex {} of object {} is beyond any finite coordinate once "
                                  "the unit and the transforms are applied; the file is damaged",
                                  out.vertices.size() - base, object_id));
    }
    out.vertices.push_back(placed);
  }
  const std::uint64_t count = out.vertices.size() - base;
  // A mirroring transform turns the triangles inside out: reverse them to stay outward.
  const bool mirrored = transform.linear.determinant() < 0;
  const pugi::xml_node triangles = mesh_node.child(names.triangles.c_str());
  std::uint64_t number = 0;
  for (pugi::xml_node t = triangles.child(names.triangle.c_str()); t;
       t = t.next_sibling(names.triangle.c_str()), ++number) {
    mesh::Triangle tri;
    static constexpr const char* kCorners[3] = {"v1", "v2", "v3"};
    for (int corner = 0; corner < 3; ++corner) {
      const std::string_view text = trim(t.attribute(kCorners[corner]).value());
      std::uint64_t index = 0;
      if (!parse_uint(text, index) || index >= count) {
        return error_at(ErrorCode::kParse, part, t,
                        fmt::format("triangle {} of object {} has {}={}, but the object has "
                                    "{} vertices, numbered from 0; repair the file",
                                    number, object_id, kCorners[corner], quote_token(text), count));
      }
      tri[corner] = static_cast<std::uint32_t>(base + index);
    }
    if (triangles_ >= limits_.max_triangles) {
      return error_at(ErrorCode::kLimit, part, t,
                      fmt::format("more than the limit of {} triangles; simplify the model or "
                                  "raise the limit",
                                  limits_.max_triangles));
    }
    if (is_skipped(part, object_id, number)) continue;
    ++triangles_;
    if (mirrored) std::swap(tri[1], tri[2]);
    out.triangles.push_back(tri);
  }
  return ok_status();
}

bool Reader::is_skipped(const Part& part, std::uint64_t object_id, std::uint64_t triangle) const {
  if (&part != root_) return false;
  const auto found = non_part_ranges_.find(object_id);
  if (found == non_part_ranges_.end()) return false;
  for (const auto& [first, last] : found->second)
    if (triangle >= first && triangle <= last) return true;
  return false;
}

Status Reader::expand(Part& part, std::uint64_t object_id, pugi::xml_node referrer,
                      const Affine& transform, int depth, mesh::TriangleMesh& out) {
  const auto found = part.objects.find(object_id);
  if (found == part.objects.end()) {
    return error_at(ErrorCode::kParse, part, referrer,
                    fmt::format("refers to object {}, which {} does not define; the file is "
                                "damaged",
                                object_id, part.path));
  }
  if (depth > kMaxComponentDepth) {
    return error_at(ErrorCode::kLimit, part, referrer,
                    fmt::format("components are nested more than {} deep", kMaxComponentDepth));
  }
  if (++expansions_ > kMaxComponentExpansions) {
    return error_at(
        ErrorCode::kLimit, part, referrer,
        fmt::format("components expand to more than {} object instances", kMaxComponentExpansions));
  }
  for (const auto& [on_stack_part, on_stack_id] : stack_) {
    if (on_stack_part == &part && on_stack_id == object_id) {
      return error_at(ErrorCode::kParse, part, referrer,
                      fmt::format("object {} contains itself through its components; the "
                                  "file is damaged",
                                  object_id));
    }
  }
  const pugi::xml_node object = found->second;
  const Names& names = *part.names;
  if (const pugi::xml_node mesh_node = object.child(names.mesh.c_str())) {
    return append_mesh(part, object_id, mesh_node, transform, out);
  }
  const pugi::xml_node components = object.child(names.components.c_str());
  if (!components) {
    return error_at(ErrorCode::kUnsupported, part, object,
                    fmt::format("object {} has neither a mesh nor components", object_id));
  }
  stack_.emplace_back(&part, object_id);
  for (pugi::xml_node c = components.child(names.component.c_str()); c;
       c = c.next_sibling(names.component.c_str())) {
    std::uint64_t child_id = 0;
    if (!parse_uint(trim(c.attribute("objectid").value()), child_id)) {
      return error_at(ErrorCode::kParse, part, c,
                      "a component needs a numeric 'objectid'; the file is damaged");
    }
    Affine local;
    if (Status s = parse_transform(part, c, local); !s) return s;
    Part* child_part = &part;
    if (!part.production_path.empty()) {
      if (const pugi::xml_attribute p = c.attribute(part.production_path.c_str())) {
        Result<Part*> loaded = load_part(trim(p.value()), &part, c);
        if (!loaded) return loaded.error();
        child_part = *loaded;
      }
    }
    if (Status s = expand(*child_part, child_id, c, transform.then_inner(local), depth + 1, out);
        !s) {
      return s;
    }
  }
  stack_.pop_back();
  return ok_status();
}

Result<std::vector<BuildObject>> Reader::run() {
  Result<std::string> root_path = find_root_part();
  if (!root_path) return root_path.error();
  Result<Part*> loaded = load_part(*root_path, nullptr, {});
  if (!loaded) return loaded.error();
  Part& root = **loaded;
  root_ = &root;
  if (const auto config = package_.find("Metadata/Slic3r_PE_model.config")) {
    Result<std::string> xml = package_.read(*config);
    if (xml) non_part_ranges_ = prusa_non_part_volumes(*xml, skipped_);
  }
  const Names& names = *root.names;
  const pugi::xml_node build = root.model.child(names.build.c_str());
  if (!build) {
    return error_at(ErrorCode::kParse, root, root.model,
                    "the model has no build section; the file is damaged");
  }
  std::vector<BuildObject> objects;
  // Every transform works in the root model's unit; one scale converts to millimetres.
  Affine to_mm;
  to_mm.linear = Mat3::Identity() * root.unit_mm;
  for (pugi::xml_node item = build.child(names.item.c_str()); item;
       item = item.next_sibling(names.item.c_str())) {
    std::uint64_t id = 0;
    if (!parse_uint(trim(item.attribute("objectid").value()), id)) {
      return error_at(ErrorCode::kParse, root, item,
                      "a build item needs a numeric 'objectid'; the file is damaged");
    }
    Affine transform;
    if (Status s = parse_transform(root, item, transform); !s) return s.error();
    Part* part = &root;
    if (!root.production_path.empty()) {
      if (const pugi::xml_attribute p = item.attribute(root.production_path.c_str())) {
        Result<Part*> other = load_part(trim(p.value()), &root, item);
        if (!other) return other.error();
        part = *other;
      }
    }
    if (const auto found = part->objects.find(id); found != part->objects.end()) {
      if (const std::string kind = cura_mesh_kind(found->second); !kind.empty()) {
        skipped_.add(kind);
        continue;
      }
    }
    BuildObject object;
    if (Status s = expand(*part, id, item, to_mm.then_inner(transform), 0, object.mesh); !s) {
      return s.error();
    }
    const auto found = part->objects.find(id);
    const std::string_view name = trim(found->second.attribute("name").value());
    object.name = name.empty() ? fmt::format("object {}", id) : std::string(name);
    objects.push_back(std::move(object));
  }
  std::uint64_t triangles = 0;
  for (const BuildObject& o : objects) triangles += o.mesh.triangles.size();
  if (triangles == 0) {
    return make_error(ErrorCode::kInvalidMesh,
                      "the 3MF build holds no triangles; add the object to the build plate "
                      "and export again",
                      fmt::format("{}: {}", name_, root.path));
  }
  return objects;
}

}  // namespace

Result<ModelParts> read_3mf_parts(std::string_view bytes, std::string_view name_for_errors,
                                  const mesh::ReadLimits& limits) {
  if (bytes.size() > limits.max_file_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the file has {} bytes, more than the limit of {} bytes",
                                  bytes.size(), limits.max_file_bytes),
                      std::string(name_for_errors));
  }
  if (bytes.empty()) {
    return make_error(ErrorCode::kParse, "the file is empty; export the model again",
                      std::string(name_for_errors));
  }
  Result<ZipReader> zip = ZipReader::open(bytes, name_for_errors);
  if (!zip) return zip.error();
  Reader reader(Package(std::move(*zip)), name_for_errors, mesh::detail::effective_limits(limits));
  Result<std::vector<BuildObject>> objects = reader.run();
  if (!objects) return objects.error();
  return ModelParts{std::move(*objects), reader.skipped()};
}

Result<std::vector<BuildObject>> read_3mf_objects(std::string_view bytes,
                                                  std::string_view name_for_errors,
                                                  const mesh::ReadLimits& limits) {
  Result<ModelParts> parts = read_3mf_parts(bytes, name_for_errors, limits);
  if (!parts) return parts.error();
  return std::move(parts->objects);
}

Result<std::vector<BuildObject>> read_3mf_model_xml(std::string_view xml,
                                                    std::string_view name_for_errors,
                                                    const mesh::ReadLimits& limits) {
  if (xml.size() > limits.max_file_bytes) {
    return make_error(ErrorCode::kLimit,
                      fmt::format("the model has {} bytes, more than the limit of {} bytes",
                                  xml.size(), limits.max_file_bytes),
                      std::string(name_for_errors));
  }
  Reader reader(Package(xml), name_for_errors, mesh::detail::effective_limits(limits));
  return reader.run();
}

Result<mesh::TriangleMesh> read_3mf_from_memory(std::string_view bytes,
                                                std::string_view name_for_errors,
                                                const mesh::ReadLimits& limits) {
  Result<std::vector<BuildObject>> objects = read_3mf_objects(bytes, name_for_errors, limits);
  if (!objects) return objects.error();
  if (objects->size() == 1) return std::move(objects->front().mesh);
  mesh::TriangleMesh merged;
  for (BuildObject& o : *objects) {
    const auto base = static_cast<std::uint32_t>(merged.vertices.size());
    merged.vertices.insert(merged.vertices.end(), o.mesh.vertices.begin(), o.mesh.vertices.end());
    for (const mesh::Triangle& t : o.mesh.triangles) {
      merged.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
  }
  return merged;
}

Result<SkippedVolumes> skipped_volumes_of_3mf(const std::filesystem::path& path,
                                              const mesh::ReadLimits& limits) {
  Result<std::string> bytes = read_file_bytes(path, limits.max_file_bytes);
  if (!bytes) return bytes.error();
  Result<ModelParts> parts = read_3mf_parts(*bytes, path.string(), limits);
  if (!parts) return parts.error();
  return parts->skipped;
}

Result<mesh::TriangleMesh> read_3mf(const std::filesystem::path& path,
                                    const mesh::ReadLimits& limits) {
  Result<std::string> bytes = read_file_bytes(path, limits.max_file_bytes);
  if (!bytes) return bytes.error();
  return read_3mf_from_memory(*bytes, path.string(), limits);
}

}  // namespace rolypoly::threemf
