// A maker's first toy (README "Designing a toy", "Exit codes"): the real `rolypoly design`
// on examples/spot.stl, checked for what a maker relies on: the print fits the printer,
// wrong units are caught before the work, the exit code matches the words, the folder is
// the design, and the command line is checked before any work.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mesh/mesh_reader.h"
#include "mesh/write_stl.h"
#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kSpot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";
const std::string kProfiles = std::string(ROLYPOLY_SOURCE_DIR) + "/profiles";

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Spot scaled by `factor` in its file units, written as STL.
std::string scaled_spot(const test::TempDir& dir, double factor, const std::string& name) {
  Result<mesh::TriangleMesh> m = mesh::read_mesh(kSpot);
  EXPECT_TRUE(m);
  for (Vec3& v : m->vertices) v *= factor;
  const std::string path = dir.file(name);
  EXPECT_TRUE(mesh::write_stl(*m, path, "spot scaled"));
  return path;
}

// The real `rolypoly design` on `mesh` standing as Spot stands on its feet (--up +y), into
// `out`, with `options`.
test::CommandResult design_upright(const std::string& mesh, const std::string& out,
                                   const std::vector<std::string>& options,
                                   const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv{kCli, "design", mesh, "--up", "+y", "-o", out};
  argv.insert(argv.end(), options.begin(), options.end());
  return test::run_command(argv, env);
}

// Spot designed quietly at `height_mm`, accepting any share of simulated prints that right
// themselves: for the tests of the files and the options, not of the verdict.
test::CommandResult design_spot_any_share(const std::string& height_mm, const std::string& out,
                                          const std::vector<std::string>& options = {},
                                          const std::vector<std::string>& env = {}) {
  std::vector<std::string> all{"--height", height_mm, "-q", "--min-success", "0"};
  all.insert(all.end(), options.begin(), options.end());
  return design_upright(kSpot, out, all, env);
}

// The printer's build volume. 400 mm does not fit a Prusa MK3S (210 mm high): exit 5
// before any design work, with the largest --height that fits; that height designs a toy
// whose parts, placed as design.json says, lie inside the bed and under the printer's height.
TEST(DesignMaker, AToyTooTallForThePrinterFailsWithTheLargestHeightThatFits) {
  test::TempDir dir;
  const test::CommandResult big = design_upright(kSpot, dir.file("big"), {"--height", "400", "-q"});
  EXPECT_EQ(big.exit_code, 5) << big.err;
  EXPECT_NE(big.err.find("does not fit the printer"), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("210 mm"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(dir.file("big") + "/toy.3mf"));
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(big.err, m, std::regex("largest --height that fits is about ([0-9]+) mm")))
      << big.err;
  const int height = std::stoi(m[1]);
  EXPECT_GT(height, 150);
  EXPECT_LT(height, 215);

  const std::string out = dir.file("fits");
  const test::CommandResult fits = design_spot_any_share(std::to_string(height), out);
  ASSERT_EQ(fits.exit_code, 0) << fits.err;
  const nlohmann::json d = read_json(out + "/design.json");
  const double bed_x = d["plate"]["bed_mm"][0], bed_y = d["plate"]["bed_mm"][1];
  const double max_z = d["settings"]["printer"]["max_height_mm"];
  for (const auto& o : d["plate"]["objects"]) {
    const std::string file = o["name"] == "upper" ? "upper.stl" : "base.stl";
    Result<mesh::TriangleMesh> part = mesh::read_mesh(out + "/" + file);
    ASSERT_TRUE(part);
    const auto& t = o["toy_to_plate"];
    for (const Vec3& v : part->vertices) {
      Vec3 p;
      for (int i = 0; i < 3; ++i)
        p[i] = t["rotation"][i][0].get<double>() * v.x() +
               t["rotation"][i][1].get<double>() * v.y() +
               t["rotation"][i][2].get<double>() * v.z() + t["translation_mm"][i].get<double>();
      ASSERT_TRUE(p.x() >= -1e-6 && p.x() <= bed_x + 1e-6 && p.y() >= -1e-6 &&
                  p.y() <= bed_y + 1e-6 && p.z() >= -1e-6 && p.z() <= max_z + 1e-6)
          << file << " point (" << p.x() << ", " << p.y() << ", " << p.z() << ") off the " << bed_x
          << " × " << bed_y << " × " << max_z << " mm volume";
    }
  }
}

// A file in µm read as mm is 86 m across: the warning names --units um, and the
// design stops before any design work (exit 5: it does not fit), never running out of memory.
TEST(DesignMaker, AFileInMicrometresIsCaughtAtOnceAndTheUnitsAreNamed) {
  test::TempDir dir;
  const std::string um = scaled_spot(dir, 50000.0, "spot_um.stl");
  const test::CommandResult r = design_upright(um, dir.file("o"), {"-q"});
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("--units um makes it 8[56] mm"))) << r.err;
}

// On a printer large enough to take it, the same model is refused by the work bound
// (exit 3, the limit named) before the layer model starts: 1.7 m is 8,600 layers of 0.2 mm.
TEST(DesignMaker, WorkIsBoundedBeforeItStarts) {
  test::TempDir dir;
  const std::string big = scaled_spot(dir, 1000.0, "spot_m.stl");  // 1.7 m tall as mm
  std::ofstream(dir.file("huge.json")) << R"({"kind": "printer", "name": "huge", "bed_x_mm": 20000,
    "bed_y_mm": 20000, "max_height_mm": 20000, "nozzle_mm": 0.4})";
  const test::CommandResult r =
      design_upright(big, dir.file("o"), {"--printer", dir.file("huge.json"), "-q"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("it would print in 8"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("limits"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: the model is 17"), std::string::npos) << r.err;
}

// A mesh in metres read as mm is 0.08 mm tall; the error is about its size and
// units, not about --cut-height, which the user did not give.
TEST(DesignMaker, ATinyModelIsNotBlamedOnAnOptionTheUserDidNotGive) {
  test::TempDir dir;
  const std::string tiny = scaled_spot(dir, 0.05, "spot_tiny.stl");
  const test::CommandResult r = design_upright(tiny, dir.file("o"), {"-q"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.err.find("--cut-height"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--units"), std::string::npos) << r.err;
}

// Spot at 10 mm balances on paper but rights itself in few simulated prints:
// exit 5 with what to change, the report's heading says the same in red, and no printable
// file is written.
TEST(DesignMaker, ADesignBelowTheSuccessShareExitsFiveAndWritesNothingPrintable) {
  test::TempDir dir;
  const std::string out = dir.file("small");
  const test::CommandResult r = design_upright(kSpot, out, {"--height", "10"});
  ASSERT_EQ(r.exit_code, 5) << r.err << r.out;
  EXPECT_NE(r.err.find("hint:"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("verdict       "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("verdict       rights itself ("), std::string::npos) << r.out;
  const std::string html = test::read_text(out + "/report.html");
  EXPECT_NE(html.find("<p class=\"verdict bad\">"), std::string::npos);
  EXPECT_EQ(html.find("<p class=\"verdict bad\">Rights itself ("), std::string::npos);
  for (const char* f : {"toy.3mf", "toy.cura.3mf", "upper.stl", "base.stl"})
    EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  const nlohmann::json d = read_json(out + "/design.json");
  EXPECT_EQ(d["result"]["rights_itself"], false);
  EXPECT_EQ(d["result"]["printable_files"], false);
  EXPECT_LT(d["result"]["success_share"].get<double>(), 0.95);

  // Accepting any share, the same design passes and is printable.
  const test::CommandResult any = design_spot_any_share("10", out);
  if (read_json(out + "/design.json")["result"]["balance_rights_itself"] == true) {
    EXPECT_EQ(any.exit_code, 0) << any.err;
    EXPECT_TRUE(fs::exists(out + "/toy.3mf"));
  }
}

// A second design into the same folder leaves none of the first one's region files,
// and keeps a file of the user's.
TEST(DesignMaker, ARedesignRemovesTheOldDesignsFilesAndOnlyThose) {
  test::TempDir dir;
  const std::string out = dir.file("toy");
  ASSERT_EQ(design_spot_any_share("60", out).exit_code, 0);
  std::ofstream(out + "/my_notes.txt") << "mine\n";
  std::ofstream(out + "/regions/mine.stl") << "solid mine\nendsolid mine\n";
  const nlohmann::json first = read_json(out + "/design.json");
  ASSERT_EQ(design_spot_any_share("45", out, {"--min-infill", "25"}).exit_code, 0);
  const nlohmann::json second = read_json(out + "/design.json");
  std::set<std::string> now;
  for (const auto& f : second["files"]) now.insert(f.get<std::string>());
  for (const auto& f : second["files"])
    EXPECT_TRUE(fs::exists(out + "/" + f.get<std::string>())) << f;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), out).string();
    if (rel == "my_notes.txt" || rel == "regions/mine.stl") continue;
    EXPECT_TRUE(now.count(rel)) << rel << " is left from the first design";
  }
  EXPECT_TRUE(fs::exists(out + "/my_notes.txt"));
  EXPECT_TRUE(fs::exists(out + "/regions/mine.stl"));
  EXPECT_NE(first["regions"].dump(), second["regions"].dump()) << "the designs should differ";
}

// Every option is checked before the work: an unknown slicer is exit 2 at once.
TEST(DesignMaker, AnUnknownSlicerIsRefusedBeforeAnyWork) {
  test::TempDir dir;
  const test::CommandResult r =
      design_upright(kSpot, dir.file("o"), {"--height", "60", "--slicer", "simplify3d"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("simplify3d"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("o")));
}

TEST(DesignMaker, MisspeltCommandsAndOptionsGetADidYouMean) {
  const test::CommandResult cmd = test::run_command({kCli, "desing", kSpot});
  EXPECT_EQ(cmd.exit_code, 2);
  EXPECT_NE(cmd.err.find("did you mean `rolypoly design`?"), std::string::npos) << cmd.err;
  const test::CommandResult opt = test::run_command({kCli, "design", kSpot, "--heigth", "80"});
  EXPECT_EQ(opt.exit_code, 2);
  EXPECT_NE(opt.err.find("did you mean --height?"), std::string::npos) << opt.err;
}

TEST(DesignMaker, AZeroHeightSaysTheValidRangeInMillimetres) {
  const test::CommandResult r = test::run_command({kCli, "design", kSpot, "--height", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--height: must be a number above 0 mm"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("e+308"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("e-324"), std::string::npos) << r.err;
  EXPECT_LT(r.err.size(), 400u) << r.err;
}

TEST(DesignMaker, VersionHasAShortFlagAndACommand) {
  const test::CommandResult flag = test::run_command({kCli, "-V"});
  const test::CommandResult cmd = test::run_command({kCli, "version"});
  EXPECT_EQ(flag.exit_code, 0);
  EXPECT_EQ(cmd.exit_code, 0);
  EXPECT_NE(flag.out.find(std::string("rolypoly ") + ROLYPOLY_VERSION), std::string::npos);
  EXPECT_EQ(flag.out, cmd.out);
}

TEST(DesignMaker, AnUnknownPrinterListsPrintersOnly) {
  const test::CommandResult r =
      test::run_command({kCli, "design", kSpot, "--printer", "prusa_mk4", "--profiles", kProfiles});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("prusa_mk3s"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("firmware"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("usb_ids"), std::string::npos) << r.err;
}

// Spot stands on its feet with --up +y; turned by the default +z it lies on its side
// and would tip over: the warning says so and names +y.
TEST(DesignMaker, AModelOnItsSideIsToldAndTheLikelyUpAxisNamed) {
  test::TempDir dir;
  const test::CommandResult side =
      test::run_command({kCli, "design", kSpot, "--height", "40", "-o", dir.file("side"), "-q",
                         "--min-success", "0"});
  EXPECT_NE(side.err.find("would tip over on its own"), std::string::npos) << side.err;
  EXPECT_NE(side.err.find("--up +y stands it up"), std::string::npos) << side.err;
  const test::CommandResult feet = design_spot_any_share("40", dir.file("feet"));
  EXPECT_EQ(feet.err.find("tip over"), std::string::npos) << feet.err;
}

// The user's config file sets the default printer; an option still wins; a broken file
// is a clear error naming it.
TEST(DesignMaker, TheConfigFileSetsDefaultsAndTheCommandLineWins) {
  test::TempDir dir;
  const std::string config = dir.file("config.json");
  std::ofstream(config) << R"({"printer": "prusa_mini", "material": "petg"})";
  const std::string env = "ROLYPOLY_CONFIG=" + config;
  const test::CommandResult r = design_spot_any_share("40", dir.file("a"), {}, {env});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json a = read_json(dir.file("a") + "/design.json");
  EXPECT_EQ(a["settings"]["printer"]["id"], "prusa_mini");
  EXPECT_EQ(a["settings"]["material"]["id"], "petg");
  const test::CommandResult given =
      design_spot_any_share("40", dir.file("b"), {"--printer", "prusa_mk3s"}, {env});
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_EQ(read_json(dir.file("b") + "/design.json")["settings"]["printer"]["id"], "prusa_mk3s");
  std::ofstream(config) << R"({"printr": "prusa_mini"})";
  const test::CommandResult bad = design_upright(kSpot, dir.file("c"), {"--height", "40"}, {env});
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_NE(bad.err.find(config), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("printr"), std::string::npos) << bad.err;
}

// The summary leads with what a maker needs; the physics is behind --verbose.
TEST(DesignMaker, TheSummaryLeadsWithHeightPartsAndFilament) {
  test::TempDir dir;
  const test::CommandResult r = design_upright(kSpot, dir.file("o"), {"--height", "60", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mm tall"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("print U       upper.stl standing on its flat cut face"), std::string::npos);
  EXPECT_NE(r.out.find("print L       base.stl on its flat top, dome up"), std::string::npos);
  EXPECT_NE(r.out.find("m of 1.75 mm filament"), std::string::npos);
  EXPECT_NE(r.out.find("assemble      "), std::string::npos);
  EXPECT_EQ(r.out.find("P = "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("barrier"), std::string::npos) << r.out;
  // The filament of both parts adds up to the toy's mass in design.json.
  const nlohmann::json d = read_json(dir.file("o") + "/design.json");
  std::smatch m;
  const std::string out = r.out;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("print U .*: ([0-9.]+) g of")));
  const double u = std::stod(m[1]);
  ASSERT_TRUE(std::regex_search(out, m, std::regex("print L .*: ([0-9.]+) g\\s+of")));
  const double l = std::stod(m[1]);
  EXPECT_NEAR(u + l, d["result"]["mass"]["mass_g"].get<double>(), 0.15);

  const test::CommandResult v =
      design_upright(kSpot, dir.file("v"), {"--height", "60", "-q", "--verbose"});
  EXPECT_NE(v.out.find("P = "), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("barrier"), std::string::npos) << v.out;
}

// A 3MF with modifier volumes as input, as rolypoly writes it and as the real
// PrusaSlicer saves it again: only the model parts are read, and the user is told.
TEST(DesignMaker, A3mfWithModifiersIsReadAsItsModelPartsOnly) {
  test::TempDir dir;
  const std::string first = dir.file("first");
  ASSERT_EQ(design_spot_any_share("40", first).exit_code, 0);
  const nlohmann::json d = read_json(first + "/design.json");
  const std::size_t modifiers = d["plate"]["objects"][0]["modifiers"].size();
  ASSERT_GT(modifiers, 0u);
  std::vector<std::string> inputs = {first + "/toy.3mf", first + "/toy.cura.3mf"};
  if (test::have_program("prusa-slicer")) {
    const std::string resaved = dir.file("resaved.3mf");
    const test::CommandResult p = test::run_command(
        {"prusa-slicer", "--export-3mf", "--dont-arrange", "-o", resaved, first + "/toy.3mf"});
    ASSERT_EQ(p.exit_code, 0) << p.err << p.out;
    inputs.push_back(resaved);
  }
  for (const std::string& input : inputs) {
    SCOPED_TRACE(input);
    const test::CommandResult r =
        test::run_command({kCli, "design", input, "--height", "40", "-o", dir.file("again"),
                           "--min-success", "0", "-q"});
    // Both parts stand on the plate side by side: a model of two solids, not of intersections.
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 5) << r.exit_code << "\n" << r.err;
    EXPECT_EQ(r.err.find("intersect"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("volume(s) that are not parts of the model"), std::string::npos) << r.err;
    EXPECT_NE(
        r.err.find(input.ends_with(".cura.3mf") ? "cura:infill_mesh × " : "ParameterModifier × "),
        std::string::npos)
        << r.err;
  }
}

}  // namespace
}  // namespace rolypoly::cli
