#pragma once
// `rolypoly design --slicer NAME`: design, slice with the real slicer, measure, re-solve
// the infill with the measured material, and repeat until the as-sliced centre of mass
// meets the axis (issue 4, item 5). Part of the design command.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/terminal.h"
#include "design/design_toy.h"
#include "mesh/validate.h"
#include "record/make_record.h"

namespace rolypoly::cli {

struct SlicerLoopOptions {
  std::string slicer;          // prusa-slicer or cura-engine
  std::string program;         // the binary (default: the slicer's usual name on PATH)
  std::string config;          // PrusaSlicer --load ini
  int max_rounds = 3;          // slicing rounds
  double tolerance_mm = 0.05;  // as-sliced sideways error to reach
};

struct SlicerRound {
  double off_axis_mm = 0.0;
  Vec3 center_of_mass_mm = Vec3::Zero();
  double mass_g = 0.0;
  double predicted_z_mm = 0.0, predicted_mass_g = 0.0;  // what the design said before slicing
};

struct SlicerLoopResult {
  std::vector<SlicerRound> rounds;
  bool converged = false;
  std::filesystem::path gcode;  // the last round's
};

// Writes the folder, slices it, and refits until converged or out of rounds; `d` ends as
// the last refitted design, and the folder holds it with the last round's G-code.
// Errors: those of writing, slicing (kExternalTool...), measuring and refitting.
Result<SlicerLoopResult> fit_design_to_slicer(design::Design& d, const record::DesignInputs& inputs,
                                              const mesh::ValidationReport& validation,
                                              const std::filesystem::path& folder,
                                              const SlicerLoopOptions& options, Terminal& terminal);

}  // namespace rolypoly::cli
