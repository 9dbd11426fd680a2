#include "print_model/density_choice.h"

#include <gtest/gtest.h>

namespace rolypoly::print_model {
namespace {

const std::filesystem::path kProfiles = std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles";

PrintProfile print(double layer, const std::string& pattern) {
  PrintProfile p;
  p.layer_height_mm = layer;
  p.infill_pattern = pattern;
  return p;
}

TEST(DensityChoice, TheIdNamesTheSlicerPatternNozzleAndLayerHeightOfThePrintProfile) {
  EXPECT_EQ(measured_density_id(kPrusaSlicerDensityPrefix, print(0.2, "gyroid")),
            "prusaslicer_gyroid_0.4n_0.2l");
  EXPECT_EQ(measured_density_id(kCuraEngineDensityPrefix, print(0.1, "grid")),
            "curaengine_grid_0.4n_0.1l");
  PrintProfile fine = print(0.15, "cubic");
  fine.nozzle_mm = 0.6;
  EXPECT_EQ(measured_density_id("prusaslicer", fine), "prusaslicer_cubic_0.6n_0.15l");
}

TEST(DensityChoice, AutoTakesTheShippedMeasuredCurveOrNominalWhenNoneShips) {
  EXPECT_EQ(resolve_density_id(kProfiles, "auto", print(0.2, "gyroid")),
            "prusaslicer_gyroid_0.4n_0.2l");
  EXPECT_EQ(resolve_density_id(kProfiles, "auto", print(0.2, "grid"), kCuraEngineDensityPrefix),
            "curaengine_grid_0.4n_0.2l");
  // Cura's default "Fine" (0.1 mm) has no measured curve here: it is not passed off as one.
  EXPECT_EQ(resolve_density_id(kProfiles, "auto", print(0.1, "grid"), kCuraEngineDensityPrefix),
            "nominal");
  EXPECT_EQ(resolve_density_id(kProfiles, "nominal", print(0.2, "gyroid")), "nominal");
  EXPECT_EQ(resolve_density_id(kProfiles, "mine.json", print(0.2, "gyroid")), "mine.json");
}

}  // namespace
}  // namespace rolypoly::print_model
