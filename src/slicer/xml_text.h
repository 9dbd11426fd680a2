#pragma once
// Small pieces shared by the two 3MF flavours: escaping, the OPC parts every 3MF has, and
// a mesh as 3MF <vertices>/<triangles> text.

#include <string>
#include <string_view>

#include "mesh/triangle_mesh.h"
#include "threemf/xml_escape.h"

namespace rolypoly::slicer::detail {

// Text for XML content or an attribute value: markup escaped, characters XML 1.0 forbids
// dropped.
using threemf::xml_escaped;

extern const std::string_view kContentTypesXml;   // [Content_Types].xml
extern const std::string_view kRelationshipsXml;  // _rels/.rels → /3D/3dmodel.model

// Appends the vertices of `m` then its triangles with `first_vertex` added to every index
// (3MF triangle indices point into the object's whole vertex list). Coordinates in
// shortest round-trip form.
void append_vertices(std::string& out, const mesh::TriangleMesh& m);
void append_triangles(std::string& out, const mesh::TriangleMesh& m, std::size_t first_vertex);

}  // namespace rolypoly::slicer::detail
