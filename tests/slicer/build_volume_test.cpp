// The build-volume check (slicer/plate.h) against the shipped printer profiles, with the
// scale computed here by hand from the profile's numbers.
#include <gtest/gtest.h>

#include "print_model/profiles.h"
#include "slicer/plate.h"
#include "support/solids.h"

namespace rolypoly::slicer {
namespace {

const std::filesystem::path kPrinters =
    std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles" / "printers";

TEST(BuildVolume, ATooTallPartIsBoundByThePrintersHeight) {
  Result<print_model::PrinterProfile> mk3s =
      print_model::load_printer(kPrinters / "prusa_mk3s.json");
  ASSERT_TRUE(mk3s);
  const BuildVolumeFit fit = build_volume_fit(Vec3(60, 40, 394), Vec3(90, 90, 20), *mk3s);
  EXPECT_FALSE(fit.fits());
  EXPECT_NEAR(fit.scale_to_fit, 210.0 / 394.0, 1e-12);
  EXPECT_NE(fit.binding.find("394.0 mm tall"), std::string::npos) << fit.binding;
  EXPECT_NE(fit.binding.find("210 mm"), std::string::npos) << fit.binding;
}

TEST(BuildVolume, PartsSideBySideUseTheBedsLongerSideOrTurnToTheOther) {
  Result<print_model::PrinterProfile> mk3s =
      print_model::load_printer(kPrinters / "prusa_mk3s.json");
  ASSERT_TRUE(mk3s);
  // 250 × 210 bed: 130 + 10 + 100 = 240 along x fits.
  const BuildVolumeFit x = build_volume_fit(Vec3(130, 50, 80), Vec3(100, 100, 20), *mk3s);
  EXPECT_TRUE(x.fits());
  EXPECT_FALSE(x.along_y);
  // They could grow most placed along y: 200 mm for 50 + 100, and 250 mm across for 130.
  EXPECT_NEAR(
      x.scale_to_fit,
      std::max(std::min(240.0 / 230.0, 210.0 / 100.0), std::min(200.0 / 150.0, 250.0 / 130.0)),
      1e-12);
  // Wide parts that only fit one above the other in y: 200 + 200 + 10 > 250 in x, but
  // 90 + 10 + 100 = 200 ≤ 210 in y.
  const BuildVolumeFit y = build_volume_fit(Vec3(200, 90, 50), Vec3(200, 100, 20), *mk3s);
  EXPECT_TRUE(y.fits());
  EXPECT_TRUE(y.along_y);
  // Placed that way, both parts lie on the bed.
  const mesh::TriangleMesh upper = test::box_mesh(Vec3(-100, -45, 20), Vec3(100, 45, 70));
  const mesh::TriangleMesh base = test::box_mesh(Vec3(-100, -50, 0), Vec3(100, 50, 20));
  const Placement p = place_on_bed(upper, base, 20.0, *mk3s);
  const Plate plate = make_plate(upper, base, {}, p, print_model::PrintProfile{}, *mk3s);
  EXPECT_TRUE(check_fits_bed(plate)) << check_fits_bed(plate).error().describe();
}

}  // namespace
}  // namespace rolypoly::slicer
