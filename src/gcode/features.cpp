#include "gcode/features.h"

#include <string>

namespace rolypoly::gcode {
namespace {

struct Entry {
  std::string_view label;  // lower case
  FeatureClass cls;
};

// Labels as the slicers write them, lower-cased.
constexpr Entry kLabels[] = {
    // PrusaSlicer 2.x, SuperSlicer, OrcaSlicer's ;TYPE: (PrusaSlicer names)
    {"perimeter", FeatureClass::kWall},
    {"external perimeter", FeatureClass::kWall},
    {"overhang perimeter", FeatureClass::kWall},
    {"thin wall", FeatureClass::kWall},
    {"gap fill", FeatureClass::kWall},
    {"internal infill", FeatureClass::kSparseInfill},
    {"solid infill", FeatureClass::kSolidInfill},
    {"top solid infill", FeatureClass::kSolidInfill},
    {"bridge infill", FeatureClass::kSolidInfill},
    {"internal bridge infill", FeatureClass::kSolidInfill},
    {"ironing", FeatureClass::kSolidInfill},
    {"skirt/brim", FeatureClass::kSkirtBrim},
    {"skirt", FeatureClass::kSkirtBrim},
    {"brim", FeatureClass::kSkirtBrim},
    {"support material", FeatureClass::kSupport},
    {"support material interface", FeatureClass::kSupport},
    {"wipe tower", FeatureClass::kWipeTower},
    {"custom", FeatureClass::kCustom},
    // OrcaSlicer / BambuStudio ; FEATURE:
    {"outer wall", FeatureClass::kWall},
    {"inner wall", FeatureClass::kWall},
    {"overhang wall", FeatureClass::kWall},
    {"gap infill", FeatureClass::kWall},
    {"sparse infill", FeatureClass::kSparseInfill},
    {"internal solid infill", FeatureClass::kSolidInfill},
    {"top surface", FeatureClass::kSolidInfill},
    {"bottom surface", FeatureClass::kSolidInfill},
    {"bridge", FeatureClass::kSolidInfill},
    {"internal bridge", FeatureClass::kSolidInfill},
    {"support", FeatureClass::kSupport},
    {"support interface", FeatureClass::kSupport},
    {"support transition", FeatureClass::kSupport},
    {"prime tower", FeatureClass::kWipeTower},
    {"purge", FeatureClass::kWipeTower},
    // Cura ;TYPE:
    {"wall-outer", FeatureClass::kWall},
    {"wall-inner", FeatureClass::kWall},
    {"fill", FeatureClass::kSparseInfill},
    {"skin", FeatureClass::kSolidInfill},
    {"support-interface", FeatureClass::kSupport},
    {"support-infill", FeatureClass::kSupport},
    {"prime-tower", FeatureClass::kWipeTower},
    // Simplify3D ; feature
    {"outer perimeter", FeatureClass::kWall},
    {"inner perimeter", FeatureClass::kWall},
    {"infill", FeatureClass::kSparseInfill},
    {"solid layer", FeatureClass::kSolidInfill},
    {"dense support", FeatureClass::kSupport},
    {"prime pillar", FeatureClass::kWipeTower},
    {"ooze shield", FeatureClass::kSkirtBrim},
    {"draft shield", FeatureClass::kSkirtBrim},
};

bool equal_ignoring_case(std::string_view a, std::string_view lower) {
  if (a.size() != lower.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c != lower[i]) return false;
  }
  return true;
}

const Entry* find(std::string_view label) {
  for (const Entry& e : kLabels) {
    if (equal_ignoring_case(label, e.label)) return &e;
  }
  return nullptr;
}

}  // namespace

std::string_view to_string(FeatureClass c) {
  switch (c) {
    case FeatureClass::kWall:
      return "wall";
    case FeatureClass::kSparseInfill:
      return "sparse infill";
    case FeatureClass::kSolidInfill:
      return "solid infill";
    case FeatureClass::kOtherModel:
      return "other model";
    case FeatureClass::kSkirtBrim:
      return "skirt/brim";
    case FeatureClass::kSupport:
      return "support";
    case FeatureClass::kWipeTower:
      return "wipe tower";
    case FeatureClass::kCustom:
      return "custom";
    case FeatureClass::kUnlabelled:
      return "unlabelled";
  }
  return "unlabelled";
}

FeatureClass classify_feature(std::string_view label) {
  if (label.empty()) return FeatureClass::kUnlabelled;
  const Entry* e = find(label);
  return e ? e->cls : FeatureClass::kOtherModel;
}

bool is_known_feature(std::string_view label) { return label.empty() || find(label) != nullptr; }

bool is_outer_wall(std::string_view label) {
  for (std::string_view l : {"external perimeter", "outer wall", "wall-outer", "outer perimeter"})
    if (equal_ignoring_case(label, l)) return true;
  return false;
}

}  // namespace rolypoly::gcode
