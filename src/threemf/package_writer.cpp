// The 3MF package writer (package_writer.h).
#include "threemf/package_writer.h"

#include <fmt/format.h>

#include <cassert>
#include <iterator>
#include <string_view>

#include "threemf/xml_escape.h"

namespace rolypoly::threemf {
namespace {

constexpr std::string_view kModelPart = "3D/3dmodel.model";

// The longest vertex line: three shortest round-trip doubles of at most 24 characters
// ("-2.2250738585072014e-308"); a triangle line: three indices of at most 20 digits.
constexpr std::size_t kLongestVertexLine = 31 + 3 * 24;
constexpr std::size_t kLongestTriangleLine = 38 + 3 * 20;
constexpr std::size_t kLineBuffer = 128;
static_assert(kLongestVertexLine <= kLineBuffer && kLongestTriangleLine <= kLineBuffer);

constexpr std::string_view kContentTypesStart =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
)";
constexpr std::string_view kConfigContentType =
    " <Default Extension=\"config\" ContentType=\"text/xml\"/>\n";

constexpr std::string_view kRelationships =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
)";

// Where a defect is, for the error message: the object, and the volume when it has several.
std::string place(const ModelObject& object, std::size_t object_index, std::size_t volume_index) {
  const std::string of_object = fmt::format("object {} ({})", object_index + 1, object.name);
  if (object.volumes.size() == 1) return of_object;
  return fmt::format("{} in {}", object.volumes[volume_index].name, of_object);
}

Status check_object(const ModelObject& object, std::size_t index) {
  assert(!object.volumes.empty() && "a 3MF object needs a volume");
  for (std::size_t k = 0; k < object.volumes.size(); ++k) {
    const mesh::TriangleMesh& m = *object.volumes[k].mesh;
    if (m.triangles.empty()) {
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("{} has no triangles", place(object, index, k)));
    }
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      if (!m.vertices[v].allFinite()) {
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("vertex {} of {} is not finite", v, place(object, index, k)));
      }
    }
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      for (std::uint32_t i : m.triangles[t]) {
        if (i >= m.vertices.size()) {
          return make_error(ErrorCode::kInvalidArgument,
                            fmt::format("triangle {} of {} refers to a vertex out of range", t,
                                        place(object, index, k)));
        }
      }
    }
  }
  return ok_status();
}

void append_object(std::string& out, const ModelObject& object, std::size_t index) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "  <object id=\"{}\" name=\"{}\" type=\"model\">\n", index + 1,
                 xml_escaped(object.name));
  if (!object.metadata.empty()) {
    out += "   <metadatagroup>\n";
    for (const ModelMetadata& m : object.metadata) {
      fmt::format_to(
          it, "    <metadata name=\"{}\" preserve=\"true\" type=\"xs:string\">{}</metadata>\n",
          xml_escaped(m.name), xml_escaped(m.value));
    }
    out += "   </metadatagroup>\n";
  }
  // Room for the longest lines: growing a string of tens of megabytes copies it, and pages
  // reserved but never written cost nothing.
  std::size_t vertices = 0, triangles = 0;
  for (const ModelVolume& volume : object.volumes) {
    vertices += volume.mesh->vertices.size();
    triangles += volume.mesh->triangles.size();
  }
  out.reserve(out.size() + vertices * kLongestVertexLine + triangles * kLongestTriangleLine + 256);
  out += "   <mesh>\n    <vertices>\n";
  // Each line is formatted into `line` and appended: the same text as formatting onto the
  // string, without a formatting buffer for each and the string's zero-filled growth.
  char line[kLineBuffer];
  auto add_line = [&](const fmt::format_to_n_result<char*>& r) {
    assert(r.size <= sizeof line && "a mesh line longer than its buffer");
    out.append(line, r.out);
  };
  for (const ModelVolume& volume : object.volumes) {
    // "{}" is the shortest text that reads back as the same double.
    for (const Vec3& p : volume.mesh->vertices)
      add_line(fmt::format_to_n(line, sizeof line, "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n",
                                p.x(), p.y(), p.z()));
  }
  out += "    </vertices>\n    <triangles>\n";
  std::size_t first_vertex = 0;
  for (const ModelVolume& volume : object.volumes) {
    for (const mesh::Triangle& t : volume.mesh->triangles)
      add_line(fmt::format_to_n(line, sizeof line,
                                "     <triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>\n",
                                t[0] + first_vertex, t[1] + first_vertex, t[2] + first_vertex));
    first_vertex += volume.mesh->vertices.size();
  }
  out += "    </triangles>\n   </mesh>\n  </object>\n";
}

}  // namespace

Result<std::string> model_part_xml(const Model& model) {
  if (model.objects.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "a 3MF file needs at least one object");
  }
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    if (Status s = check_object(model.objects[i], i); !s) return s.error();
  }
  std::string out;
  auto it = std::back_inserter(out);
  out +=
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" "
      "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\"";
  for (const auto& [prefix, uri] : model.namespaces)
    fmt::format_to(it, " xmlns:{}=\"{}\"", prefix, xml_escaped(uri));
  fmt::format_to(it, ">\n <metadata name=\"Application\">rolypoly {}</metadata>\n",
                 ROLYPOLY_VERSION);
  for (const ModelMetadata& m : model.metadata)
    fmt::format_to(it, " <metadata name=\"{}\">{}</metadata>\n", xml_escaped(m.name),
                   xml_escaped(m.value));
  if (!model.comment.empty()) {
    assert(model.comment.find("--") == std::string::npos && "an XML comment has no \"--\"");
    fmt::format_to(it, " <!-- {} -->\n", model.comment);
  }
  out += " <resources>\n";
  for (std::size_t i = 0; i < model.objects.size(); ++i) append_object(out, model.objects[i], i);
  out += " </resources>\n <build>\n";
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    fmt::format_to(it, "  <item objectid=\"{}\"{}{}/>\n", i + 1,
                   model.item_identity_transform ? " transform=\"1 0 0 0 1 0 0 0 1 0 0 0\"" : "",
                   model.item_printable ? " printable=\"1\"" : "");
  }
  out += " </build>\n</model>\n";
  return out;
}

Result<std::string> package_bytes(std::string model_part, std::vector<ZipEntry> extra_entries) {
  std::string content_types(kContentTypesStart);
  if (!extra_entries.empty()) content_types += kConfigContentType;
  content_types += "</Types>\n";
  std::vector<ZipEntry> entries{{"[Content_Types].xml", std::move(content_types)},
                                {"_rels/.rels", std::string(kRelationships)},
                                {std::string(kModelPart), std::move(model_part)}};
  for (ZipEntry& e : extra_entries) {
    assert(e.name.ends_with(".config") && "a 3MF package's extra entries are .config files");
    entries.push_back(std::move(e));
  }
  return build_zip(entries);
}

}  // namespace rolypoly::threemf
