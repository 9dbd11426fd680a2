#include "xml_text.h"

#include <fmt/format.h>

#include <iterator>

namespace rolypoly::slicer::detail {

const std::string_view kContentTypesXml =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
 <Default Extension="config" ContentType="text/xml"/>
</Types>
)";

const std::string_view kRelationshipsXml =
    R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
)";

void append_vertices(std::string& out, const mesh::TriangleMesh& m) {
  auto it = std::back_inserter(out);
  for (const Vec3& p : m.vertices)
    fmt::format_to(it, "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>\n", p.x(), p.y(), p.z());
}

void append_triangles(std::string& out, const mesh::TriangleMesh& m, std::size_t first_vertex) {
  auto it = std::back_inserter(out);
  for (const mesh::Triangle& t : m.triangles)
    fmt::format_to(it, "     <triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>\n", t[0] + first_vertex,
                   t[1] + first_vertex, t[2] + first_vertex);
}

}  // namespace rolypoly::slicer::detail
