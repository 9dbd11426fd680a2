// Positive alignment (README "Designing a toy", assembly): a design without a peg gets a
// printed gluing jig whose cut-out takes U's foot at the place the design put it, and whose
// skirt centres it on L's rim. Checked on the real CLI's files with a point-in-solid test of
// the test's own (ray parity) and by slicing the jig with the real PrusaSlicer.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "mesh/mesh_reader.h"
#include "mesh/plane_cut.h"
#include "mesh/validate.h"
#include "mesh/write_stl.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;
const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kSpot = std::string(ROLYPOLY_SOURCE_DIR) + "/examples/spot.stl";

// Inside a closed mesh: the parity of a ray's crossings (Möller–Trumbore), along a direction
// no face of these meshes is parallel to.
bool inside(const mesh::TriangleMesh& m, const Vec3& p) {
  const Vec3 dir = Vec3(1.0, 0.000123, 0.000071).normalized();
  int crossings = 0;
  for (const mesh::Triangle& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const Vec3 e1 = b - a, e2 = c - a, q = dir.cross(e2);
    const double det = e1.dot(q);
    if (std::abs(det) < 1e-15) continue;
    const Vec3 s = p - a;
    const double u = s.dot(q) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 r = s.cross(e1);
    const double v = dir.dot(r) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(r) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

TEST(DesignAlignment, ADesignWithoutAPegGetsAJigThatHoldsUsFootWhereTheDesignPutIt) {
  test::TempDir dir;
  const std::string out = dir.file("spot");
  const test::CommandResult r =
      test::run_command({kCli, "design", kSpot, "--up", "+y", "--height", "60", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("print jig.stl too"), std::string::npos) << r.out;
  std::ifstream in(out + "/design.json");
  const nlohmann::json d = nlohmann::json::parse(in);
  bool listed = false;
  for (const auto& f : d["files"]) listed = listed || f == "jig.stl";
  EXPECT_TRUE(listed);
  EXPECT_EQ(d["alignment"]["kind"], "jig");
  EXPECT_EQ(d["alignment"]["file"], "jig.stl");
  EXPECT_NE(test::read_text(out + "/report.html").find("<h2>Assembly</h2>"), std::string::npos);

  Result<mesh::TriangleMesh> jig = mesh::read_mesh(out + "/jig.stl");
  ASSERT_TRUE(jig);
  const mesh::ValidatedMesh valid = mesh::validate_and_repair(*jig);
  EXPECT_TRUE(valid.report.is_solid) << valid.report.reason;
  // Printed as it lies: flat on the bed.
  EXPECT_NEAR(mesh::bounding_box(*jig).min.z(), 0.0, 1e-6);

  // The jig's frame from the toy frame: a half turn about x, its plate's top on the bed.
  const double h = d["base"]["height_mm"], radius = d["base"]["radius_mm"];
  // No peg: L lies on the bed on its whole flat top (toy z = h goes to plate z = 0).
  EXPECT_TRUE(d["base"]["peg"].is_null());
  EXPECT_EQ(d["plate"]["objects"][1]["name"], "base");
  EXPECT_NEAR(d["plate"]["objects"][1]["toy_to_plate"]["translation_mm"][2].get<double>(), h, 1e-9);
  const double plate = 2.4;
  auto to_jig = [&](const Vec3& p) { return Vec3(p.x(), -p.y(), h + plate - p.z()); };
  Result<mesh::TriangleMesh> upper_stl = mesh::read_mesh(out + "/upper.stl");
  ASSERT_TRUE(upper_stl);
  // STL repeats each corner: weld it into a connected solid to section it.
  const mesh::ValidatedMesh upper_solid = mesh::validate_and_repair(std::move(*upper_stl));
  ASSERT_TRUE(upper_solid.report.is_solid);
  const mesh::TriangleMesh* upper = &upper_solid.mesh;
  // Every point of U's foot within the plate's thickness lies in the cut-out, not in the jig.
  std::size_t points = 0;
  double best_snug = 0;  // the share of snug points at the level where the foot is widest
  for (const double dz : {0.2, 1.2, 2.2}) {
    std::size_t snug = 0, snug_checked = 0;
    Result<std::vector<std::vector<Vec2>>> loops = mesh::plane_section(*upper, h + dz);
    ASSERT_TRUE(loops);
    for (const auto& loop : *loops) {
      double area2 = 0;
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const Vec2& a = loop[i];
        const Vec2& b = loop[(i + 1) % loop.size()];
        area2 += a.x() * b.y() - b.x() * a.y();
      }
      const double turn = area2 > 0 ? 1.0 : -1.0;  // counter-clockwise: outward is right
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const Vec2 p = loop[i];
        EXPECT_FALSE(inside(*jig, to_jig(Vec3(p.x(), p.y(), h + dz))))
            << "U's foot at (" << p.x() << ", " << p.y() << ", " << dz << ") hits the jig";
        ++points;
        // 0.4 mm outside U's outline is jig material where the outline is the cut-out's
        // (at the level where the foot is widest): U cannot slide by more than the play.
        {
          const Vec2 next = loop[(i + 1) % loop.size()];
          const Vec2 edge = (next - p).normalized();
          const Vec2 outward = turn * Vec2(edge.y(), -edge.x());
          ++snug_checked;
          if (inside(*jig,
                     to_jig(Vec3(p.x() + 0.4 * outward.x(), p.y() + 0.4 * outward.y(), h + dz))))
            ++snug;
        }
      }
    }
    best_snug =
        std::max(best_snug, static_cast<double>(snug) / std::max<std::size_t>(1, snug_checked));
  }
  EXPECT_GT(points, 30u);
  EXPECT_GT(best_snug, 0.33);
  // The skirt clears L's rim and holds it within 0.1 mm + the wall.
  for (int k = 0; k < 36; ++k) {
    const double t = 2 * std::numbers::pi * k / 36;
    const Vec3 rim(radius * std::cos(t), radius * std::sin(t), h - 1.0);
    EXPECT_FALSE(inside(*jig, to_jig(rim)));
    EXPECT_TRUE(inside(*jig, to_jig(rim + Vec3(std::cos(t), std::sin(t), 0) * 0.9)));
  }

  if (test::have_program("prusa-slicer")) {
    const test::CommandResult s = test::run_command(
        {"prusa-slicer", "--export-gcode", "-o", dir.file("jig.gcode"), out + "/jig.stl"});
    ASSERT_EQ(s.exit_code, 0) << s.err << s.out;
    EXPECT_NE(test::read_text(dir.file("jig.gcode")).find("G1 X"), std::string::npos);
  }
}

// With --peg, L stands on its peg on the bed: the design says so, and writes no jig.
TEST(DesignAlignment, APegIsOptInAndWarnsThatLNeedsSupports) {
  test::TempDir dir;
  // A cylinder has room for the peg on its axis.
  const std::string cylinder = dir.file("cylinder.stl");
  ASSERT_TRUE(mesh::write_stl(test::cylinder_mesh(15.0, 0.0, 60.0, 96), cylinder, "cylinder"));
  const test::CommandResult r =
      test::run_command({kCli, "design", cylinder, "-o", dir.file("o"), "--peg", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir.file("o") + "/design.json");
  const nlohmann::json d = nlohmann::json::parse(in);
  ASSERT_FALSE(d["base"]["peg"].is_null());
  EXPECT_EQ(d["alignment"]["kind"], "peg");
  EXPECT_NE(r.err.find("print L with supports"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("o") + "/jig.stl"));
  EXPECT_NE(r.out.find("peg in U's socket"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace rolypoly::cli
