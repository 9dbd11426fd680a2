// design_for_print (analysis/design_for_print.h): the decisions the design command used to
// make itself, reachable from the library.
#include "analysis/design_for_print.h"

#include <gtest/gtest.h>

#include "analysis/flat_spots.h"
#include "support/design_settings.h"
#include "support/solids.h"

namespace rolypoly::analysis {
namespace {

Result<design::PreparedUpper> cylinder_upper() {
  return design::prepare_upper(test::cylinder_mesh(15.0, 0.0, 60.0, 96), {});
}

TEST(DesignForPrint, AFixedMarginIsNeverChanged) {
  Result<design::PreparedUpper> upper = cylinder_upper();
  ASSERT_TRUE(upper);
  design::DesignSettings s = test::pla_settings();
  s.print.layer_height_mm = 0.3;  // coarse steps on the dome: the default would lower it
  PrintDesignOptions fixed;
  fixed.margin_fixed = true;
  Result<PrintDesign> d = design_for_print(*upper, s, fixed);
  ASSERT_TRUE(d) << d.error().describe();
  EXPECT_EQ(d->settings.margin, s.margin);
  EXPECT_FALSE(d->margin_lowered);
  EXPECT_LE(d->design.check.margin_ratio, s.margin + 1e-9);
}

// When the margin is lowered, it is lowered to what the flat-spot analysis asks, and the
// layer steps of the new design then stall it less than the limit.
TEST(DesignForPrint, ALoweredMarginMakesTheLayerStepsStallUnderTheLimit) {
  Result<design::PreparedUpper> upper = cylinder_upper();
  ASSERT_TRUE(upper);
  design::DesignSettings s = test::pla_settings();
  s.print.layer_height_mm = 0.3;
  Result<PrintDesign> d = design_for_print(*upper, s);
  ASSERT_TRUE(d) << d.error().describe();
  const FlatSpots flat =
      analyse_flat_spots(d->design.base_toy, d->design.base, d->tessellation,
                         d->design.check.whole.center_of_mass_mm.z(), s.print.layer_height_mm);
  if (d->margin_lowered) {
    EXPECT_LT(d->settings.margin, s.margin);
    EXPECT_LE(d->design.check.margin_ratio, d->settings.margin + 1e-9);
    EXPECT_LT(flat.layer_stall_deg, 1.0 + 1e-6);
    bool noted = false;
    for (const std::string& n : d->design.notes)
      noted = noted || n.starts_with("margin limit lowered");
    EXPECT_TRUE(noted);
  } else {
    EXPECT_EQ(d->settings.margin, s.margin);
  }
}

}  // namespace
}  // namespace rolypoly::analysis
