#include "threemf/threemf_writer.h"

#include "threemf/xml_escape.h"

#include <fmt/format.h>

#include <cmath>

#include "core/atomic_file.h"
#include "threemf/zip_archive.h"

namespace rolypoly::threemf {
namespace {

constexpr std::string_view kContentTypes =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>
)";

constexpr std::string_view kRelationships =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
)";

}  // namespace

Result<std::string> model_xml(const std::vector<BuildObject>& objects) {
  if (objects.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "a 3MF file needs at least one object");
  }
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out),
                 R"(<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">
 <metadata name="Application">rolypoly {}</metadata>
 <resources>
)",
                 ROLYPOLY_VERSION);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const BuildObject& object = objects[i];
    const mesh::TriangleMesh& m = object.mesh;
    if (m.triangles.empty()) {
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("object {} ({}) has no triangles", i + 1, object.name));
    }
    fmt::format_to(std::back_inserter(out),
                   "  <object id=\"{}\" name=\"{}\" type=\"model\">\n   <mesh>\n    <vertices>\n",
                   i + 1, xml_escaped(object.name));
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec3& p = m.vertices[v];
      if (!p.allFinite()) {
        return make_error(
            ErrorCode::kInvalidArgument,
            fmt::format("vertex {} of object {} ({}) is not finite", v, i + 1, object.name));
      }
      // "{}" is the shortest text that reads back as the same double.
      fmt::format_to(std::back_inserter(out), "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n", p.x(),
                     p.y(), p.z());
    }
    out.append(std::string_view("    </vertices>\n    <triangles>\n"));
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const mesh::Triangle& tri = m.triangles[t];
      if (tri[0] >= m.vertices.size() || tri[1] >= m.vertices.size() ||
          tri[2] >= m.vertices.size()) {
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("triangle {} of object {} ({}) refers to a vertex out of "
                                      "range",
                                      t, i + 1, object.name));
      }
      fmt::format_to(std::back_inserter(out), "     <triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>\n",
                     tri[0], tri[1], tri[2]);
    }
    out.append(std::string_view("    </triangles>\n   </mesh>\n  </object>\n"));
  }
  out.append(std::string_view(" </resources>\n <build>\n"));
  for (std::size_t i = 0; i < objects.size(); ++i) {
    fmt::format_to(std::back_inserter(out), "  <item objectid=\"{}\"/>\n", i + 1);
  }
  out.append(std::string_view(" </build>\n</model>\n"));
  return fmt::to_string(out);
}

Result<std::string> threemf_bytes(const std::vector<BuildObject>& objects) {
  Result<std::string> model = model_xml(objects);
  if (!model) return model.error();
  return build_zip({{"[Content_Types].xml", std::string(kContentTypes)},
                    {"_rels/.rels", std::string(kRelationships)},
                    {"3D/3dmodel.model", std::move(*model)}});
}

Status write_3mf(const std::vector<BuildObject>& objects, const std::filesystem::path& path) {
  Result<std::string> bytes = threemf_bytes(objects);
  if (!bytes) {
    Error error = bytes.error();
    error.where = path.string();
    return error;
  }
  return write_file_atomically(path, *bytes);
}

}  // namespace rolypoly::threemf
