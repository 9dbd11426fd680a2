#pragma once
// Fitting a design to a real slicer (`rolypoly design --slicer NAME`, README "Fitting the
// infill to your slicer"): write the design folder, slice it with the real slicer, measure
// the material of every design cell in the G-code, re-solve the infill with it
// (slicer_fit.h), and repeat until the as-sliced centre of mass meets the axis.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "design/design_toy.h"

namespace rolypoly::verify {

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
  std::filesystem::path gcode;         // the last round's
  std::optional<double> print_time_s;  // the slicer's estimate in the last round's G-code
};

// Writes the whole design folder for `design` (upper.stl, base.stl, the projects, regions/,
// design.json): the loop writes each round through it, and the slicer reads what it wrote.
using WriteDesignFolder = std::function<Status(const design::Design& design)>;
// One line about a round, for the user (the library prints nothing).
using LoopLog = std::function<void(std::string_view line)>;

// Slices the folder and refits until converged or out of rounds; `d` ends as the last
// refitted design, and the folder holds it with the last round's G-code. The note about
// U's shift on the base always gives the shift `d` ends with.
// Errors: those of writing, slicing (kExternalTool...), measuring and refitting;
// kInvalidArgument for an unknown slicer name.
Result<SlicerLoopResult> fit_design_to_slicer(design::Design& d,
                                              const design::DesignSettings& settings,
                                              const std::filesystem::path& folder,
                                              const SlicerLoopOptions& options,
                                              const WriteDesignFolder& write_folder,
                                              const LoopLog& log = {});

}  // namespace rolypoly::verify
