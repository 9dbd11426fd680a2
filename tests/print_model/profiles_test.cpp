#include "print_model/profiles.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rolypoly::print_model {
namespace {

const std::filesystem::path kProfiles = std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles";

TEST(Profiles, EveryShippedMaterialLoadsWithAPlausibleDensity) {
  const std::vector<std::string> ids = list_profiles(kProfiles, "materials");
  for (const char* needed : {"pla", "petg", "abs", "asa", "tpu", "copperfill", "bronzefill",
                             "steelfill", "iron_pla", "lw_pla"})
    EXPECT_NE(std::find(ids.begin(), ids.end(), needed), ids.end()) << needed;
  for (const std::string& id : ids) {
    Result<Material> m = load_material(kProfiles / "materials" / (id + ".json"));
    ASSERT_TRUE(m) << m.error().describe();
    // Plastics 1.0–1.3 g/cm³; metal-filled PLA up to about 4 (colorFabb's copperFill 3.9).
    EXPECT_GT(m->density_g_cm3, 0.9) << id;
    EXPECT_LT(m->density_g_cm3, 4.5) << id;
    EXPECT_GT(m->printed_density_g_cm3(), 0.5) << id;
    // A heavy filament is a metal fill: it must say it wants a hardened nozzle.
    if (m->density_g_cm3 > 1.5) {
      EXPECT_TRUE(m->abrasive) << id;
      EXPECT_GE(m->min_nozzle_mm, 0.4) << id;
      EXPECT_NE(m->print_summary().find("hardened"), std::string::npos) << id;
      EXPECT_NE(m->print_note.find("ardened"), std::string::npos) << id;
    }
    if (m->base_candidate || m->extrusion_multiplier != 1.0) {
      EXPECT_FALSE(m->density_source.empty()) << id << ": cite where the density comes from";
      EXPECT_GT(m->nozzle_temperature_c, 0) << id;
    }
  }
}

TEST(Profiles, MetalFillsAreHeavierBaseCandidatesAndTheFoamingPlaIsLightAtItsTemperature) {
  auto load = [](const char* id) {
    Result<Material> m = load_material(kProfiles / "materials" / (std::string(id) + ".json"));
    EXPECT_TRUE(m) << id;
    return *m;
  };
  const Material pla = load("pla");
  for (const char* id : {"copperfill", "bronzefill", "steelfill", "iron_pla"}) {
    const Material m = load(id);
    EXPECT_TRUE(m.base_candidate) << id;
    EXPECT_GT(m.printed_density_g_cm3(), 1.4 * pla.printed_density_g_cm3()) << id;
  }
  // colorFabb's copperFill in PrusaSlicer 2.5's vendor bundle: 3.9 g/cm³ at 115 % flow.
  EXPECT_NEAR(load("copperfill").printed_density_g_cm3(), 3.9 * 1.15, 1e-12);
  const Material lw = load("lw_pla");
  EXPECT_FALSE(lw.base_candidate);
  EXPECT_LT(lw.printed_density_g_cm3(), 0.8);
  EXPECT_EQ(lw.density_holds_at_nozzle_c, 220);
  EXPECT_NE(lw.print_summary().find("220 °C"), std::string::npos);
}

TEST(Profiles, MaterialPrintSettingsAreCheckedAndOptional) {
  Result<Material> plain = parse_material(R"({"density_g_cm3": 1.1})", "plain.json");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->extrusion_multiplier, 1.0);
  EXPECT_EQ(plain->nozzle_temperature_c, 0.0);
  EXPECT_TRUE(plain->print_summary().empty());
  Result<Material> zero = parse_material(
      R"({"density_g_cm3": 1.1, "nozzle_temperature_c": 0, "min_nozzle_mm": 0})", "zero.json");
  ASSERT_TRUE(zero) << zero.error().describe();  // 0: not stated
  for (const char* bad : {R"({"density_g_cm3": 1.1, "extrusion_multiplier": 0})",
                          R"({"density_g_cm3": 1.1, "extrusion_multiplier": "1.1"})",
                          R"({"density_g_cm3": 1.1, "nozzle_temperature_c": 900})",
                          R"({"density_g_cm3": 1.1, "abrasive": "yes"})",
                          R"({"density_g_cm3": 20, "extrusion_multiplier": 1.5})"}) {
    Result<Material> m = parse_material(bad, "bad.json");
    ASSERT_FALSE(m) << bad;
    EXPECT_EQ(m.error().where, "bad.json");
  }
  Result<Material> first = parse_material(
      R"({"density_g_cm3": 1.1, "nozzle_temperature_c": 200, "bed_temperature_c": 50})", "f.json");
  ASSERT_TRUE(first);
  EXPECT_EQ(first->first_layer_nozzle_temperature_c, 200);  // defaults to the nozzle's
  EXPECT_EQ(first->first_layer_bed_temperature_c, 50);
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

TEST(Profiles, ShippedPrusaSlicerProfilesCarryTheirInfillAnchors) {
  for (const std::string& id : list_profiles(kProfiles, "density")) {
    Result<DensityProfile> d = load_density(kProfiles / "density" / (id + ".json"));
    ASSERT_TRUE(d) << d.error().describe();
    if (d->slicer != "prusa-slicer") {
      EXPECT_EQ(d->anchor_mm, 0.0) << id;
      continue;
    }
    EXPECT_GT(d->anchor_mm, 0.0) << id;
    EXPECT_LT(d->anchor_mm, 0.45) << id << ": more than a line width per mm of boundary";
    // The 30 mm cube's sparse square, 0.7338 mm inside each face: 4 / (30 − 2 × 0.7338).
    EXPECT_NEAR(d->cube_edge_per_mm2, 4.0 / (30.0 - 2 * 0.7338), 1e-4) << id;
  }
}

TEST(Profiles, AnAnchorIsOptionalAndChecked) {
  const char* points = R"("points": [[0, 0], [100, 1]])";
  Result<DensityProfile> none = parse_density(std::string("{") + points + "}", "a.json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->anchor_mm, 0.0);
  Result<DensityProfile> some = parse_density(
      std::string("{") + points + R"(, "anchor": {"mm": 0.1, "cube_edge_per_mm2": 0.14}})",
      "b.json");
  ASSERT_TRUE(some) << some.error().describe();
  EXPECT_DOUBLE_EQ(some->anchor_mm, 0.1);
  EXPECT_DOUBLE_EQ(some->cube_edge_per_mm2, 0.14);
  Result<DensityProfile> bad =
      parse_density(std::string("{") + points + R"(, "anchor": {"mm": -1}})", "c.json");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().where, "c.json");
  EXPECT_NE(bad.error().message.find("anchor"), std::string::npos);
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
