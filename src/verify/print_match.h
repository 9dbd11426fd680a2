#pragma once
// Whether a G-code prints the design it is checked against, beyond its shape (which
// registration checks): the layer height, the infill levels the modifiers make, and a
// filament diameter that was assumed rather than read. A mismatch is an error that names its
// cause and what to do, never a verdict on the wrong toy (docs/gcode_attribution.md). Walls
// are counted from their volume.

#include <string>
#include <vector>

#include "core/result.h"
#include "record/design_record.h"
#include "verify/attribution.h"
#include "verify/verify.h"

namespace rolypoly::verify {

struct PrintFacts {
  double layer_height_mm = 0.0;  // measured under U
  double filament_diameter_mm = 0.0;
  std::string filament_source;
  bool filament_defaulted = false;  // not read from the file nor given
  const PartMaterial* upper = nullptr;
  const std::vector<RegionCheck>* regions = nullptr;
};

// The layer height most of the part's volume was laid at (mm; 0 without material).
double main_layer_height_mm(const PartMaterial& part);

// The walls' count as printed: wall volume over outer-wall volume (inner walls are a little
// shorter, gap fill adds), 0 without outer walls.
double printed_walls(const PartMaterial& part);

// Errors: kInvalidArgument naming the first mismatch found.
Status check_print_matches(const record::DesignRecord& design, const PrintFacts& facts);

}  // namespace rolypoly::verify
