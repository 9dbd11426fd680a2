// `rolypoly design --base-material / --upper-material` (docs/materials.md): the real binary on
// the bundled Spot, where PLA alone is fragile at 20 mm.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;
const fs::path kExample = fs::path(ROLYPOLY_SOURCE_DIR) / "examples" / "spot.stl";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// "rights itself in 81.7 % of 1000 printed toys" from the summary.
double tolerance_share(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(R"(rights itself in ([\d.]+) % of (\d+) printed)")))
    return -1;
  return std::stod(m[1].str()) / 100.0;
}

test::CommandResult design(const std::string& folder, std::vector<std::string> extra) {
  // --verbose: the per-part materials, the candidates and the tolerance share are the physics
  // lines; --min-success 0: PLA alone at 20 mm is below 95 % on purpose (it would exit 5).
  std::vector<std::string> argv{
      kCli, "design", kExample.string(), "--up",          "+y", "--height", "20",
      "-o", folder,   "--verbose",       "--min-success", "0"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return test::run_command(argv);
}

// The figures of docs/materials.md: Spot at 20 mm in PLA alone rights itself in about 82 % of the
// tolerance Monte-Carlo's printed toys; a copperFill base raises that to at least 95 %.
TEST(DesignMaterials, ACopperFilledBaseMakesTheSmallSpotRobust) {
  test::TempDir dir;
  const test::CommandResult pla = design(dir.file("pla"), {});
  const test::CommandResult copper = design(dir.file("cu"), {"--base-material", "copperfill"});
  ASSERT_EQ(pla.exit_code, 0) << pla.err;
  ASSERT_EQ(copper.exit_code, 0) << copper.err;
  const double p_pla = tolerance_share(pla.out), p_cu = tolerance_share(copper.out);
  EXPECT_LT(p_pla, 0.95) << pla.out;
  EXPECT_GE(p_cu, 0.95) << copper.out;
  EXPECT_NE(copper.out.find("colorFabb copperFill"), std::string::npos);
  EXPECT_NE(copper.out.find("hardened-steel nozzle"), std::string::npos);

  const nlohmann::json a = read_json(dir.file("pla") + "/design.json"),
                       b = read_json(dir.file("cu") + "/design.json");
  EXPECT_EQ(b["settings"]["materials"]["upper"]["id"], "pla");
  EXPECT_EQ(b["settings"]["materials"]["base"]["id"], "copperfill");
  EXPECT_EQ(b["settings"]["material"]["id"], "pla");  // U's, as before
  EXPECT_NEAR(b["base"]["density_g_cm3"].get<double>(), 3.9 * 1.15, 1e-9);
  // L weighs its volume at the printed density (a second computation from the record).
  EXPECT_NEAR(b["base"]["mass"]["mass_g"].get<double>(),
              b["base"]["volume_mm3"].get<double>() * 3.9 * 1.15e-3, 1e-6);
  EXPECT_LE(b["result"]["objective"].get<double>(), a["result"]["objective"].get<double>() + 1e-9);
  EXPECT_GT(b["result"]["swing_amplitude_deg"].get<double>(),
            a["result"]["swing_amplitude_deg"].get<double>());
  EXPECT_LT(b["result"]["lean_per_0_1mm_glue_deg"].get<double>(),
            a["result"]["lean_per_0_1mm_glue_deg"].get<double>());
  // The slicer project gives L its own extruder and filament.
  EXPECT_TRUE(fs::exists(dir.file("cu") + "/toy.3mf"));
}

TEST(DesignMaterials, AutoTriesEveryShippedBaseMaterialAndReportsTheGain) {
  test::TempDir dir;
  const test::CommandResult r = design(dir.file("auto"), {"--base-material", "auto"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json d = read_json(dir.file("auto") + "/design.json");
  const nlohmann::json& c = d["settings"]["base_material_choice"];
  ASSERT_TRUE(c.is_object()) << d["settings"].dump(2);
  EXPECT_EQ(c["reference"], "pla");
  std::map<std::string, double> objective;
  for (const auto& t : c["trials"]) objective[t["material"]] = t["objective"].get<double>();
  for (const char* id : {"pla", "petg", "copperfill", "bronzefill", "steelfill", "iron_pla"})
    EXPECT_EQ(objective.count(id), 1u) << id;
  EXPECT_EQ(objective.count("lw_pla"), 0u);  // not a base material
  // The chosen one has the lowest objective, and it is what the design used.
  const std::string chosen = c["chosen"];
  for (const auto& [id, value] : objective) EXPECT_LE(objective[chosen], value + 1e-9) << id;
  EXPECT_EQ(d["settings"]["materials"]["base"]["id"], chosen);
  EXPECT_NEAR(d["result"]["objective"].get<double>(), objective[chosen], 1e-9);
  EXPECT_GT(c["gain_against_reference"]["amplitude_deg"].get<double>(), 0.0);
  EXPECT_LT(c["gain_against_reference"]["objective"].get<double>(), 0.0);
  EXPECT_NE(r.out.find("heavier base  against pla alone"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("← chosen"), std::string::npos);
  // The report lists the candidates too.
  std::ifstream html(dir.file("auto") + "/report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(page.find("<h2>Materials</h2>"), std::string::npos);
  EXPECT_NE(page.find("chosen"), std::string::npos);
}

TEST(DesignMaterials, UnknownMaterialIsABadArgumentNamingTheKnownOnes) {
  test::TempDir dir;
  const test::CommandResult r = design(dir.file("x"), {"--base-material", "unobtainium"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("copperfill"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("x") + "/design.json"));
}

}  // namespace
}  // namespace rolypoly::cli
