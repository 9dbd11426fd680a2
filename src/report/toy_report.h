#pragma once
// report.html: the design and its analysis as one self-contained page (inline
// CSS, JS and SVG, no network) with a 3D view of the toy coloured by infill density and its
// centre of mass, the tilt curves, the rocking, the cross-section and the tolerance result,
// every number with its unit; the plots are also written beside it as SVG files.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/toy_analysis.h"
#include "analysis/verdict.h"
#include "core/result.h"
#include "design/base_material_choice.h"
#include "design/design_toy.h"

namespace rolypoly::report {

struct ToyReport {
  std::string html;
  std::vector<std::pair<std::string, std::string>> svgs;  // file name, content
};

// Each part's filament and, with --base-material auto, every candidate (docs/materials.md).
struct ReportMaterials {
  std::optional<print_model::Material> upper, base;
  std::optional<design::BaseMaterialChoice> choice;
};

struct ReportOptions {
  // The toy's verdict, as the summary and the exit code give it; by default the verdict
  // with 95 % of simulated prints required.
  std::optional<analysis::Verdict> verdict;
  bool jig = false;  // the folder has jig.stl (design/gluing_jig.h) for the assembly
  ReportMaterials materials;
};

// `title`: what the page is about (the mesh file's name).
ToyReport toy_report(const design::Design& design, const analysis::ToyAnalysis& analysis,
                     const std::string& title, const ReportOptions& options = {});

// Writes report.html and the SVG plots into `folder` (created if missing), each file
// complete or not at all.
Status write_toy_report(const design::Design& design, const analysis::ToyAnalysis& analysis,
                        const std::string& title, const std::filesystem::path& folder,
                        const ReportOptions& options = {});

}  // namespace rolypoly::report
