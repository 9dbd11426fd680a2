#pragma once
// The printed toy as the analysis sees it: the points of both parts (toy frame: z up, floor
// z = 0, base vertex at the origin) tagged with the part they belong to, the base's shape
// and the whole toy's mass properties.

#include <cstdint>
#include <vector>

#include "design/base_shape.h"
#include "design/design_toy.h"
#include "mass/mass_properties.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::analysis {

// Which part of the toy touches the floor.
enum class ContactPart : std::uint8_t {
  kBase,   // the base's dome: the toy rolls
  kRim,    // the base's rim edge: it pivots
  kUpper,  // the upper part U
};

const char* to_string(ContactPart part);

struct ToyModel {
  design::BaseShape base;
  std::vector<Vec3> points;       // toy frame, mm
  std::vector<ContactPart> part;  // per point
  mass::MassProperties whole;     // g, mm, g·mm² about the centre of mass
};

// The base's points: dome vertices are kBase, those on the rim circle kRim; the flat top
// and the peg (inside U, or on top of a bare base) are kRim too, since the toy can only
// touch the floor with them beyond the rim.
void add_base_points(ToyModel& model, const mesh::TriangleMesh& base_toy);
void add_upper_points(ToyModel& model, const mesh::TriangleMesh& upper_toy);

// The designed toy: both meshes and the verified mass properties (design.check.whole).
ToyModel toy_model(const design::Design& design);

// Raw moments (mass-weighted, about the frame's origin) of a body with these properties.
mass::Moments moments_of(const mass::MassProperties& p);

}  // namespace rolypoly::analysis
