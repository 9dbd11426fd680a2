#include "analysis/design_for_print.h"

#include <cmath>

#include <fmt/core.h>

#include "analysis/flat_spots.h"
#include "analysis/toy_analysis.h"

namespace rolypoly::analysis {
namespace {

Result<PrintDesign> design_once(const design::PreparedUpper& upper, const design::UpperModel& model,
                                const design::DesignSettings& settings,
                                const PrintDesignOptions& options, const ProgressFn& progress) {
  Result<design::Design> d = design::design_toy(upper, settings, model, progress);
  if (!d) return d.error();
  Result<design::BaseTessellation> t =
      refine_base_for_flat_spots(*d, settings, {}, options.stall_limit_deg);
  if (!t) return t.error();
  return PrintDesign{std::move(*d), settings, *t, false};
}

}  // namespace

Result<PrintDesign> design_for_print(const design::PreparedUpper& upper,
                                     const design::DesignSettings& settings,
                                     const PrintDesignOptions& options,
                                     const ProgressFn& progress) {
  Result<design::UpperModel> model = design::model_upper(upper, settings, progress);
  if (!model) return model.error();
  return design_for_print(upper, *model, settings, options, progress);
}

Result<PrintDesign> design_for_print(const design::PreparedUpper& upper,
                                     const design::UpperModel& model,
                                     const design::DesignSettings& settings,
                                     const PrintDesignOptions& options,
                                     const ProgressFn& progress) {
  double margin_needed = 0.0;
  {
    Result<PrintDesign> first = design_once(upper, model, settings, options, progress);
    if (!first || options.margin_fixed) return first;
    const FlatSpots flat =
        analyse_flat_spots(first->design.base_toy, first->design.base, first->tessellation,
                           first->design.check.whole.center_of_mass_mm.z(),
                           settings.print.layer_height_mm, options.stall_limit_deg);
    if (flat.layers_ok || !(flat.layer_margin_needed > 0.1) ||
        !(flat.layer_margin_needed < settings.margin))
      return first;
    margin_needed = flat.layer_margin_needed;
  }  // the first design's meshes go before the second is made: they would add to its peak
  design::DesignSettings tighter = settings;
  tighter.margin = std::floor(margin_needed * 1000.0) / 1000.0;
  Result<PrintDesign> again = design_once(upper, model, tighter, options, progress);
  // The lower limit is a refinement: when it cannot be met, the first design stands (made
  // again: design_once is deterministic).
  if (!again) return design_once(upper, model, settings, options, progress);
  again->margin_lowered = true;
  again->design.notes.push_back(fmt::format(
      "margin limit lowered from {:.3f} to {:.3f} so that the {:.2f} mm layer steps "
      "of the printed dome stall the toy less than {:.0f}° short of upright "
      "(--margin to choose)",
      settings.margin, tighter.margin, settings.print.layer_height_mm, options.stall_limit_deg));
  return again;
}

}  // namespace rolypoly::analysis
