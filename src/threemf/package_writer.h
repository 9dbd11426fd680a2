#pragma once
// Writing a 3MF package: the one writer of every 3MF file rolypoly makes (the core file of
// threemf_writer.h, PrusaSlicer's and Cura's projects of src/slicer). A package is
// [Content_Types].xml, _rels/.rels naming 3D/3dmodel.model, that model (unit millimeter), then
// any further entries, such as a slicer's settings. Coordinates are written in shortest
// round-trip form, so the reader gives them back exactly.

#include <string>
#include <utility>
#include <vector>

#include "core/result.h"
#include "mesh/triangle_mesh.h"
#include "threemf/zip_archive.h"

namespace rolypoly::threemf {

// A 3MF <metadata> element: name and text, both escaped by the writer.
struct ModelMetadata {
  std::string name;
  std::string value;
};

// One mesh of an object, named for error messages.
struct ModelVolume {
  std::string name;
  const mesh::TriangleMesh* mesh = nullptr;  // not null; outlives the writer's call
};

// One <object> (type "model"). Its volumes share the object's one <mesh>: the vertices of each
// in turn, then the triangles of each with the vertex count of the volumes before added to
// every index (3MF triangle indices point into the object's whole vertex list).
struct ModelObject {
  std::string name;
  std::vector<ModelVolume> volumes;  // at least one; each with triangles
  // The object's <metadatagroup> (preserve="true", type xs:string); empty: no group.
  std::vector<ModelMetadata> metadata;
};

// The model part. Its first <metadata> is always Application, "rolypoly <version>".
struct Model {
  std::vector<std::pair<std::string, std::string>> namespaces;  // prefix, URI: xmlns:prefix
  std::vector<ModelMetadata> metadata;                          // after Application
  std::string comment;  // an XML comment after the metadata, "" for none; without "--"
  std::vector<ModelObject> objects;
  // Each build <item> with an identity transform attribute (the slicers' projects write one),
  // and with PrusaSlicer's printable="1".
  bool item_identity_transform = false;
  bool item_printable = false;
};

// 3D/3dmodel.model. Errors: kInvalidArgument when there are no objects, a volume has no
// triangles, a coordinate is not finite or a triangle refers to a vertex out of range.
Result<std::string> model_part_xml(const Model& model);

// The whole package around `model_part` (model_part_xml's text), deflated (build_zip), entries
// in the order above. [Content_Types].xml gives the parts' content types: rels, model, and
// text/xml for ".config" entries, the only other kind written (precondition: every extra
// entry's name ends in ".config").
Result<std::string> package_bytes(std::string model_part, std::vector<ZipEntry> extra_entries = {});

}  // namespace rolypoly::threemf
