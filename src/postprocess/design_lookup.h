#pragma once
// Which design.json a G-code file belongs to, when a slicer runs us as its post-processing
// script and tells us nothing but the G-code's path (docs/slicers.md, "Post-processing scripts"):
// PrusaSlicer's GUI hands over a temporary copy, and names the real output in
// SLIC3R_PP_OUTPUT_NAME.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"

namespace rolypoly::postprocess {

// Where to look, in order; empty entries are skipped. The environment is read by the CLI
// and passed in, so this stays a pure function of its arguments and the file system.
struct DesignSearch {
  std::string explicit_path;    // --design (a file, or the folder holding design.json)
  std::string env_design;       // $ROLYPOLY_DESIGN, same forms
  std::string env_output_name;  // $SLIC3R_PP_OUTPUT_NAME: design.json beside it
};

// The candidates in the order they are tried (for the error message too).
std::vector<std::filesystem::path> design_candidates(const std::filesystem::path& gcode,
                                                     const DesignSearch& search);

// The first candidate that exists. An explicit --design or $ROLYPOLY_DESIGN that does not
// exist is an error by itself (a typo should not silently pick another design).
// Errors: kIo naming what was tried and how to point at the design.
Result<std::filesystem::path> find_design(const std::filesystem::path& gcode,
                                          const DesignSearch& search);

}  // namespace rolypoly::postprocess
