#pragma once
// A design ready to print (README "Designing a toy"): design_toy, then the base re-meshed
// so its facets do not stall the toy, then, unless the caller fixed the margin, the design
// again with a lower margin limit when the printed dome's layer steps would stall it 1° or
// more short of upright (docs/design.md, "What the physics says about margins"). Here rather
// than in design/ because it needs the flat-spot analysis, which analyses a Design.

#include "core/progress.h"
#include "core/result.h"
#include "design/base_mesh.h"
#include "design/design_toy.h"
#include "design/upper_part.h"

namespace rolypoly::analysis {

struct PrintDesignOptions {
  // The caller (the user, with --margin) chose settings.margin: it is never changed.
  bool margin_fixed = false;
  double stall_limit_deg = 1.0;
};

struct PrintDesign {
  design::Design design;
  design::DesignSettings settings;  // as designed with: the margin may be lower than asked
  design::BaseTessellation tessellation;
  bool margin_lowered = false;
};

// Errors: those of design_toy and of re-meshing the base. U's model (design::model_upper) is
// made once for every design it makes.
Result<PrintDesign> design_for_print(const design::PreparedUpper& upper,
                                     const design::DesignSettings& settings,
                                     const PrintDesignOptions& options = {},
                                     const ProgressFn& progress = {});
// The same with U's model made already (designs of one U with other materials share it).
// Precondition: design::models_upper_for(model, settings, upper).
Result<PrintDesign> design_for_print(const design::PreparedUpper& upper,
                                     const design::UpperModel& model,
                                     const design::DesignSettings& settings,
                                     const PrintDesignOptions& options = {},
                                     const ProgressFn& progress = {});

}  // namespace rolypoly::analysis
