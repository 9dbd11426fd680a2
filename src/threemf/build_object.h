#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace rolypoly::threemf {

// One object on the build plate.
struct BuildObject {
  std::string name;
  mesh::TriangleMesh mesh;  // vertices already in plate coordinates (mm)
};

// Volumes a 3MF holds that are not parts of the model, which the reader leaves out:
// PrusaSlicer's modifiers, negative volumes and support blockers/enforcers, and Cura's
// infill, cutting and support meshes.
struct SkippedVolumes {
  std::size_t count = 0;
  std::vector<std::pair<std::string, std::size_t>> kinds;  // e.g. ("ParameterModifier", 3)

  void add(const std::string& kind) {
    ++count;
    for (auto& [k, n] : kinds)
      if (k == kind) {
        ++n;
        return;
      }
    kinds.emplace_back(kind, 1);
  }
};

}  // namespace rolypoly::threemf
