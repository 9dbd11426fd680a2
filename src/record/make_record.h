#pragma once
// The design record of a finished design: what `rolypoly design` was given and what it made.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/verdict.h"
#include "design/design_toy.h"
#include "design/orientation.h"
#include "design/upper_part.h"
#include "mesh/validate.h"
#include "record/design_record.h"

namespace rolypoly::record {

struct DesignInputs {
  std::filesystem::path mesh_file;
  std::string units = "mm";
  design::UpAxis up = design::UpAxis::kPosZ;
  std::optional<double> height_mm;
  std::optional<double> scale;
  double scale_applied = 1.0;
  design::UpperPartOptions upper;
  design::DesignSettings settings;
  std::optional<design::BaseMaterialChoice> base_material_choice;  // --base-material auto
  // The verdict of the analysis (analysis/verdict.h) when it was made before writing.
  std::optional<analysis::Verdict> verdict;
};

// File names inside the output folder.
struct DesignFiles {
  std::string upper_stl = "upper.stl";
  std::string base_stl = "base.stl";
  std::string plate_3mf = "toy.3mf";      // PrusaSlicer/OrcaSlicer flavour
  std::string cura_3mf = "toy.cura.3mf";  // Cura flavour
  std::string design_json = "design.json";
  std::string region_folder = "regions";
  std::string region_stl(const design::InfillLevel& level) const;
  // Other files rolypoly writes into the folder with this design (the report, the jig, the
  // slicer loop's G-code): listed in design.json's "files" too, so a later design removes them.
  std::vector<std::string> extra;
  // false for a design that fails: only design.json (and the report) are written, no file
  // that could be printed.
  bool printable = true;
  // Every file of the folder that is this design's, relative to the folder.
  std::vector<std::string> all(const design::Design& design) const;
};

// Everything but the plate, which the slicer layer adds when it writes the projects.
DesignRecord make_design_record(const design::Design& design, const DesignInputs& inputs,
                                const mesh::ValidationReport& validation,
                                const DesignFiles& files = {});

}  // namespace rolypoly::record
