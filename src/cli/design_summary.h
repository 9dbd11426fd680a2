#pragma once
// What `rolypoly design` prints on stdout (README "Designing a toy"): first what a maker
// needs (the verdict, the toy's height, each part's print orientation and filament, the print
// time when a slicer ran, how the parts go together), then, with --verbose, the physics.

#include <filesystem>
#include <optional>
#include <string>

#include "analysis/toy_analysis.h"
#include "analysis/verdict.h"
#include "design/design_toy.h"
#include "mesh/validate.h"
#include "record/make_record.h"

namespace rolypoly::cli {

struct SummaryExtras {
  std::optional<double> print_time_s;  // the slicer's estimate for both parts
  std::string slicer;                  // the slicer that made it
  std::filesystem::path gcode;
  bool verbose = false;
  bool jig = false;  // jig.stl was written
};

void print_design_summary(const design::Design& design, const record::DesignInputs& inputs,
                          const mesh::ValidationReport& validation,
                          const analysis::ToyAnalysis& analysis, const analysis::Verdict& verdict,
                          const std::filesystem::path& folder, const SummaryExtras& extras);

// Filament of a part: grams to metres of `diameter_mm` filament of `density_g_cm3`.
double filament_length_m(double mass_g, double density_g_cm3, double diameter_mm = 1.75);

}  // namespace rolypoly::cli
