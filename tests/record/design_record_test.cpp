#include "record/design_record.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "design/design_toy.h"
#include "record/make_record.h"
#include "support/design_settings.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::record {
namespace {

using nlohmann::json;

// One real design of a small tower with an arm (several density levels), made once.
const DesignRecord& tower_record() {
  static const DesignRecord record = [] {
    mesh::TriangleMesh solid = test::box_mesh(Vec3(-8, -8, 0), Vec3(8, 8, 36));
    const mesh::TriangleMesh arm = test::box_mesh(Vec3(8, -4, 22), Vec3(18, 4, 30));
    const auto offset = static_cast<std::uint32_t>(solid.vertices.size());
    solid.vertices.insert(solid.vertices.end(), arm.vertices.begin(), arm.vertices.end());
    for (mesh::Triangle t : arm.triangles)
      solid.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    Result<design::PreparedUpper> upper = design::prepare_upper(solid, {});
    EXPECT_TRUE(upper) << upper.error().describe();
    Result<design::Design> d = design::design_toy(*upper, test::pla_settings());
    EXPECT_TRUE(d) << d.error().describe();
    DesignInputs inputs;
    inputs.mesh_file = "tower.stl";
    inputs.settings = test::pla_settings();
    mesh::ValidationReport validation;
    validation.input_triangles = validation.output_triangles = solid.triangles.size();
    validation.shells = 2;
    validation.repairs = {"welded 8 duplicate vertices"};
    DesignRecord r = make_design_record(*d, inputs, validation);
    r.plate = PlateRecord{250, 210, "toy.3mf", "toy.cura.3mf", {}, {}};
    r.plate->upper = {"upper",
                      15,
                      "regions/infill_015.0pct.stl",
                      RigidTransform{Mat3::Identity(), Vec3(60, 100, -5)},
                      {{"modifier 1", 100, "regions/infill_100.0pct.stl"}}};
    r.plate->base = {
        "base", 100, "", RigidTransform{Vec3(1, -1, -1).asDiagonal(), Vec3(140, 100, 5)}, {}};
    return r;
  }();
  return record;
}

std::string text_of(const DesignRecord& r) { return to_json(r).dump(2); }

TEST(DesignRecord, RoundTripKeepsEveryField) {
  const DesignRecord& r = tower_record();
  ASSERT_GE(r.regions.size(), 2u);
  Result<DesignRecord> back = parse_design_record(text_of(r), "design.json");
  ASSERT_TRUE(back) << back.error().describe();
  // The canonical text and so the hash are the same: nothing was lost or changed.
  EXPECT_EQ(to_json(*back).dump(), to_json(r).dump());
  EXPECT_EQ(design_hash(*back), design_hash(r));
  // Spot checks against the design itself, not the record's own writer.
  EXPECT_EQ(back->format_version, kFormatVersion);
  EXPECT_EQ(back->input.file, "tower.stl");
  EXPECT_EQ(back->input.repairs, r.input.repairs);
  EXPECT_DOUBLE_EQ(back->base.shape.a_per_mm, r.base.shape.a_per_mm);
  EXPECT_EQ(back->regions.size(), r.regions.size());
  EXPECT_EQ(back->regions[0].cells, r.regions[0].cells);
  EXPECT_EQ(back->result.check.balance, r.result.check.balance);
  EXPECT_DOUBLE_EQ(back->result.check.whole.mass_g, r.result.check.whole.mass_g);
  ASSERT_TRUE(back->plate);
  EXPECT_EQ(back->plate->base.toy_to_plate.rotation, r.plate->base.toy_to_plate.rotation);
  EXPECT_EQ(back->plate->upper.modifiers.size(), 1u);
  EXPECT_EQ(back->plate->base.region_file, "");
}

// What the maker's summary rests on: the analysis's verdict, how U is aligned on L, and the
// folder's files (a later design removes exactly those).
TEST(DesignRecord, VerdictAlignmentAndFilesRoundTrip) {
  DesignRecord r = tower_record();
  r.result.verdict =
      VerdictRecord{false, "Rights itself in only 18.3 % of printed toys", 0.183, 0.95};
  r.result.printable_files = false;
  r.alignment = AlignmentRecord{"jig", 0.4, "jig.stl"};
  r.files = {"design.json", "report.html", "jig.stl"};
  Result<DesignRecord> back = parse_design_record(text_of(r), "design.json");
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(to_json(*back).dump(), to_json(r).dump());
  ASSERT_TRUE(back->result.verdict);
  EXPECT_FALSE(back->result.verdict->rights_itself);
  EXPECT_DOUBLE_EQ(back->result.verdict->success_share, 0.183);
  EXPECT_FALSE(back->result.printable_files);
  EXPECT_EQ(back->alignment.kind, "jig");
  EXPECT_EQ(back->files, r.files);
  // The verdict decides "rights_itself"; the balance alone keeps its own key.
  const json j = to_json(r);
  EXPECT_FALSE(j["result"]["rights_itself"].get<bool>());
  EXPECT_EQ(j["result"]["balance_rights_itself"].get<bool>(), r.result.check.rights_itself());
  json bad = j;
  bad["alignment"]["kind"] = "glue";
  Result<DesignRecord> refused = parse_design_record(bad.dump(), "design.json");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("alignment.kind is \"glue\""), std::string::npos)
      << refused.error().describe();
}

// A design written with its jig records the jig; one without records neither.
TEST(DesignRecord, AlignmentFollowsTheFilesWritten) {
  const DesignRecord& plain = tower_record();
  EXPECT_EQ(plain.alignment.kind, plain.base.peg ? "peg" : "none");
  EXPECT_FALSE(plain.files.empty());
  EXPECT_EQ(plain.files.back(), "design.json");
}

TEST(DesignRecord, HashTellsTwoDesignsApart) {
  DesignRecord other = tower_record();
  other.regions[0].fraction += 1e-6;
  EXPECT_NE(design_hash(other), design_hash(tower_record()));
  EXPECT_EQ(design_hash(tower_record()).rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(design_hash(tower_record()).size(), 8u + 16u);
}

TEST(DesignRecord, AnotherFormatVersionIsRefusedWithWhatToDo) {
  json doc = to_json(tower_record());
  doc["format_version"] = 1;
  Result<DesignRecord> r = parse_design_record(doc.dump(), "old/design.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(r.error().where, "old/design.json");
  EXPECT_NE(r.error().message.find("format 1"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("rolypoly design again"), std::string::npos);
  doc.erase("format_version");  // what rolypoly 0.1.0 wrote
  r = parse_design_record(doc.dump(), "old/design.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
}

TEST(DesignRecord, AMissingOrWrongFieldIsNamedByItsPath) {
  json doc = to_json(tower_record());
  doc["settings"]["print"].erase("layer_height_mm");
  Result<DesignRecord> r = parse_design_record(doc.dump(), "d.json");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  EXPECT_NE(r.error().message.find("settings.print.layer_height_mm is missing"), std::string::npos)
      << r.error().message;

  doc = to_json(tower_record());
  doc["grid"]["nx"] = 2.5;
  r = parse_design_record(doc.dump(), "d.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("grid.nx is not an integer"), std::string::npos)
      << r.error().message;

  doc = to_json(tower_record());
  doc["regions"][1]["cells"][0] = 1 << 30;
  r = parse_design_record(doc.dump(), "d.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("regions[1].cells[0]"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("off the"), std::string::npos);
}

TEST(DesignRecord, AMirrorOrScaledPlateMapIsRefused) {
  json doc = to_json(tower_record());
  doc["plate"]["objects"][1]["toy_to_plate"]["rotation"][0][0] = -1.0;  // a mirror
  Result<DesignRecord> r = parse_design_record(doc.dump(), "d.json");
  ASSERT_FALSE(r);
  EXPECT_NE(
      r.error().message.find("plate.objects[1].toy_to_plate.rotation is not a proper rotation"),
      std::string::npos)
      << r.error().message;
}

TEST(DesignRecord, GarbageIsAParseErrorNotACrash) {
  for (const char* text : {"", "{", "[]", "null", R"({"tool": 3, "settings": {}})",
                           R"({"format_version": 2, "tool": {}, "settings": []})"}) {
    Result<DesignRecord> r = parse_design_record(text, "g.json");
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().where, "g.json");
    EXPECT_FALSE(r.error().message.empty());
  }
}

TEST(DesignRecord, WrittenAndReadBackFromAFile) {
  test::TempDir dir;
  const std::filesystem::path path = dir.file("design.json");
  ASSERT_TRUE(write_design_record(tower_record(), path));
  Result<DesignRecord> back = read_design_record(path);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(design_hash(*back), design_hash(tower_record()));
  Result<DesignRecord> missing = read_design_record(dir.file("none.json"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kIo);
}

TEST(DesignRecord, BasePlasticIsTheBaseLessItsWeight) {
  DesignRecord r = tower_record();
  const PartMass without = base_plastic(r);
  EXPECT_DOUBLE_EQ(without.mass_g, r.result.check.base.mass_g);
  design::WeightPocket p;
  p.weight = {design::WeightKind::kSteelBall, "ball", 10, 10, 1, 4.1};
  p.cavity_radius_mm = 5.3;
  p.cavity_height_mm = 10.3;
  p.bottom_z_mm = 2.0;
  r.weight_pocket = p;
  const PartMass with = base_plastic(r);
  EXPECT_NEAR(with.mass_g, r.result.check.base.mass_g - 4.1, 1e-12);
  // The ball sits low (centre z = 7 mm): taking it away raises the plastic's centre of mass
  // above the base's when the base's is above 7 mm, and moves it by m_w (c − z_w) / m_p.
  const double c = r.result.check.base.center_of_mass_mm.z();
  EXPECT_NEAR(with.center_of_mass_mm.z(), c + 4.1 * (c - 7.0) / with.mass_g, 1e-9);
}

}  // namespace
}  // namespace rolypoly::record
