#pragma once

#include <string>

#include "mesh/triangle_mesh.h"

namespace rolypoly::threemf {

// One object on the build plate.
struct BuildObject {
  std::string name;
  mesh::TriangleMesh mesh;  // vertices already in plate coordinates (mm)
};

}  // namespace rolypoly::threemf
