#pragma once
// The plate as a Cura 3MF (toy.cura.3mf): one <object> and build <item> per printed part
// and per infill mesh, each with its settings as `cura:` metadata (Cura reads them into
// the object's per-model settings). Coordinates are the plate's (bed corner, z up) with
// identity transforms. Cura drops every object that floats to the bed, modifiers too, so
// each infill mesh carries a tiny tetrahedron standing on the bed beside its part (outside
// every part, where an infill mesh changes nothing) that keeps it at its height.
//
// Layer height is a global setting in Cura and cannot travel in a model file: it is
// written as model metadata for the reader's information, and `rolypoly slice` sets it.

#include <string>

#include "core/result.h"
#include "slicer/plate.h"

namespace rolypoly::slicer {

Result<std::string> cura_model_xml(const Plate& plate);
Result<std::string> cura_project_bytes(const Plate& plate);

// The anchor added to a modifier: a tetrahedron 0.5 mm across whose base lies on the
// bed, 2 mm in front of (−y) the part's box, outside it. Exposed for tests.
mesh::TriangleMesh anchored_to_bed(const mesh::TriangleMesh& modifier,
                                   const mesh::BoundingBox& part_box);

}  // namespace rolypoly::slicer
