#include "print_model/profiles.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rolypoly::print_model {
namespace {

const std::filesystem::path kProfiles = std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles";

TEST(Profiles, EveryShippedMaterialLoadsWithAPlausibleDensity) {
  const std::vector<std::string> ids = list_profiles(kProfiles, "materials");
  for (const char* needed : {"pla", "petg", "abs", "asa", "tpu"})
    EXPECT_NE(std::find(ids.begin(), ids.end(), needed), ids.end()) << needed;
  for (const std::string& id : ids) {
    Result<Material> m = load_material(kProfiles / "materials" / (id + ".json"));
    ASSERT_TRUE(m) << m.error().describe();
    EXPECT_GT(m->density_g_cm3, 0.9) << id;
    EXPECT_LT(m->density_g_cm3, 1.6) << id;
  }
}

TEST(Profiles, EveryShippedPrintAndPrinterProfileLoads) {
  for (const std::string& id : list_profiles(kProfiles, "print")) {
    Result<PrintProfile> p = load_print(kProfiles / "print" / (id + ".json"));
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_GT(p->wall_thickness_mm(), 0.3) << id;
    EXPECT_GT(p->top_thickness_mm(), 0.3) << id;
  }
  for (const std::string& id : list_profiles(kProfiles, "printers")) {
    // The printer host's tables (USB IDs, firmware buffers) live beside the machine
    // profiles; they carry a "schema" instead of a "kind" and have their own tests.
    if (id == "usb_ids" || id == "firmware") continue;
    Result<PrinterProfile> p = load_printer(kProfiles / "printers" / (id + ".json"));
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_GT(p->bed_x_mm, 50) << id;
  }
}

TEST(Profiles, EveryShippedDensityProfileIsMonotoneAndInvertible) {
  for (const std::string& id : list_profiles(kProfiles, "density")) {
    Result<DensityProfile> d = load_density(kProfiles / "density" / (id + ".json"));
    ASSERT_TRUE(d) << d.error().describe();
    for (double nominal = 5; nominal <= 100; nominal += 5) {
      const double f = d->fraction_for_nominal(nominal);
      EXPECT_NEAR(d->nominal_for_fraction(f), nominal, 1e-9) << id << " at " << nominal;
    }
  }
}

TEST(Profiles, NominalProfileIsLabelledUnmeasured) {
  Result<DensityProfile> d = load_density(kProfiles / "density" / "nominal.json");
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->measured);
  EXPECT_DOUBLE_EQ(d->fraction_for_nominal(20), 0.2);
}

TEST(Profiles, BadProfilesNameTheFileAndTheField) {
  Result<Material> m = parse_material(R"({"kind": "material", "name": "X"})", "x.json");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().where, "x.json");
  EXPECT_NE(m.error().message.find("density_g_cm3"), std::string::npos);
  EXPECT_FALSE(parse_material("{not json", "y.json"));
  EXPECT_FALSE(parse_density(R"({"points": [[0, 0], [50, 0.6], [40, 0.7]]})", "z.json"));
  EXPECT_FALSE(parse_print(R"({"kind": "printer"})", "p.json"));
}

TEST(Profiles, UnknownIdListsTheKnownOnes) {
  Result<std::filesystem::path> f = find_profile(kProfiles, "materials", "unobtainium");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("pla"), std::string::npos);
}

}  // namespace
}  // namespace rolypoly::print_model
