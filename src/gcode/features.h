#pragma once
// What a slicer says it is extruding (its feature label), sorted into the classes that
// matter for the mass of the printed part: the model (walls, sparse infill, solid infill)
// against material that is not part of it (skirt, brim, support, wipe tower, start code).

#include <array>
#include <cstddef>
#include <string_view>

namespace rolypoly::gcode {

enum class FeatureClass {
  kWall,          // perimeters, walls, gap fill
  kSparseInfill,  // the partial-density infill that balances the toy
  kSolidInfill,   // solid, top/bottom skins, bridges, ironing
  kOtherModel,    // a label we do not know, counted as model (with a warning)
  kSkirtBrim,     // excluded from here on
  kSupport,
  kWipeTower,   // wipe/prime tower, purge
  kCustom,      // start/end code and purge lines the slicer labels "Custom"
  kUnlabelled,  // extrusion before any feature label
};

inline constexpr std::size_t kFeatureClassCount = 9;

// True for the classes that belong to the printed part.
constexpr bool is_model(FeatureClass c) {
  return c == FeatureClass::kWall || c == FeatureClass::kSparseInfill ||
         c == FeatureClass::kSolidInfill || c == FeatureClass::kOtherModel;
}

// "wall", "sparse infill", "solid infill", "other model", "skirt/brim", "support",
// "wipe tower", "custom", "unlabelled".
std::string_view to_string(FeatureClass c);

// The class of a label as written by PrusaSlicer 2.x (;TYPE:External perimeter),
// OrcaSlicer/BambuStudio (; FEATURE: Outer wall), Cura (;TYPE:WALL-OUTER) and
// Simplify3D (; feature outer perimeter). Case-insensitive; "" is kUnlabelled; an unknown
// label is kOtherModel.
FeatureClass classify_feature(std::string_view label);

// Whether classify_feature knows the label (kOtherModel by default otherwise).
bool is_known_feature(std::string_view label);

// The outermost wall, which follows the part's outline: PrusaSlicer's "External perimeter",
// OrcaSlicer's "Outer wall", Cura's "WALL-OUTER", Simplify3D's "outer perimeter".
bool is_outer_wall(std::string_view label);

}  // namespace rolypoly::gcode
