#pragma once
// Will it really rock? The designed toy checked the way the printed one behaves:
// tilt in every direction on its convex hull, flat spots of the facets and layers, a
// rocking simulation, and a Monte-Carlo over print and assembly errors.

#include <string>
#include <vector>

#include "analysis/convex_hull.h"
#include "analysis/flat_spots.h"
#include "analysis/rocking.h"
#include "analysis/tilt.h"
#include "analysis/tolerance.h"
#include "analysis/toy_model.h"
#include "design/design_toy.h"

namespace rolypoly::analysis {

struct AnalysisSettings {
  TiltSettings tilt;
  RockingSettings rocking;               // azimuth and push are chosen from the tilt analysis when
  bool rocking_on_worst_azimuth = true;  // this is set: the meridian it rights itself least on
  ToleranceSettings tolerance;
  double stall_limit_deg = 1.0;
};

struct ToyAnalysis {
  std::size_t hull_vertices = 0, hull_faces = 0;
  TiltAnalysis tilt;
  FlatSpots flat;
  Rocking rocking;
  ToleranceResult tolerance;
  std::vector<std::string> warnings;  // what the user should know, one sentence each
};

// Precondition: design from design::design_toy (meshes, check), layer height > 0.
ToyAnalysis analyse_toy(const design::Design& design, const design::DesignSettings& settings,
                        const design::BaseTessellation& tessellation,
                        const AnalysisSettings& analysis = {});

// Re-meshes the base with facets fine enough that they stall the toy under limit_deg, and
// re-verifies the toy on the new mesh. Returns the tessellation used (the given one when it
// already suffices) and adds a note to the design when it changed something.
Result<design::BaseTessellation> refine_base_for_flat_spots(
    design::Design& design, const design::DesignSettings& settings,
    const design::BaseTessellation& tessellation = {}, double limit_deg = 1.0);

}  // namespace rolypoly::analysis
