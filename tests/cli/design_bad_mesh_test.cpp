// The real `rolypoly design` on one small file a defect class of ../shared/meshes
// (tests/data/bad/, made by make_bad.py): a mesh that has no inside (a large hole) or that
// cannot be made one solid (fins, a shell through itself) is refused with exit code 4, the
// file named and each defect counted and placed; a defect that a repair removes (safe ones,
// a non-manifold vertex split, overlapping shells joined) is repaired, said so with its
// count on stderr and in the summary, and the design goes on.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/run_command.h"

namespace rolypoly::cli {
namespace {

const std::string kCli = ROLYPOLY_CLI_PATH;
const std::string kBad = std::string(ROLYPOLY_TEST_DATA_DIR) + "/bad/";

test::CommandResult design(const std::string& file, const test::TempDir& dir,
                           const std::string& height = "40") {
  return test::run_command(
      {kCli, "design", kBad + file, "--height", height, "-o", dir.file("toy")});
}

// Refused: exit 4, "error: <file>: not a closed solid: ..." with what to do, and one
// "defect:" line a defect with its count and first places.
void expect_refused(const std::string& file, const std::vector<std::string>& defect_lines,
                    const std::string& what_to_do) {
  SCOPED_TRACE(file);
  test::TempDir dir;
  const test::CommandResult r = design(file, dir);
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("error: " + kBad + file + ": not a closed solid: "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(what_to_do), std::string::npos) << r.err;
  for (const std::string& line : defect_lines)
    EXPECT_NE(r.err.find("  defect: " + line + "\n"), std::string::npos) << line << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// Repaired: exit 0, the summary names the file and the repair with its count; stderr has
// the repair given as `said` on a line of its own.
void expect_repaired(const std::string& file, const std::string& mesh_line,
                     const std::string& height = "40", const std::string& said = "") {
  SCOPED_TRACE(file);
  test::TempDir dir;
  const test::CommandResult r = design(file, dir, height);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rolypoly design: " + kBad + file + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  mesh          " + mesh_line + "\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("error:"), std::string::npos) << r.err;
  if (!said.empty()) {
    EXPECT_NE(r.err.find("repaired: " + said + "\n"), std::string::npos) << r.err;
  }
}

TEST(DesignBadMesh, OpenBoundaryIsRefusedWithItsEdges) {
  // The missing face is 14.1 mm across, 82 % of the model's 17.3 mm diagonal: over the bound.
  expect_refused("open.obj",
                 {"open boundary × 4 at edges (0.00, 0.00, 0.00)-(10.00, 0.00, 0.00), "
                  "(0.00, 0.00, 0.00)-(0.00, 10.00, 0.00), (10.00, 0.00, 0.00)-(10.00, 10.00, "
                  "0.00) and 1 more"},
                 "close the 4 boundary edges (holes: 1 hole larger than the 1.73 mm (10.0 % of "
                 "the model's diagonal) up to which holes are filled here) in a mesh editor");
}

TEST(DesignBadMesh, NonManifoldEdgeIsRefusedWithItsEdge) {
  expect_refused("non_manifold_edge.obj",
                 {"non-manifold edge × 1 at edge (0.00, 0.00, 0.00)-(0.00, 0.00, 10.00)"},
                 "remove the fins or inner walls at 1 non-manifold edge");
}

// The file lists the shared vertex twice; the second tetrahedron is the first mirrored, so
// inside out.
TEST(DesignBadMesh, NonManifoldVertexIsSplit) {
  expect_repaired("non_manifold_vertex.obj",
                  "8 triangles, 2 shell(s), repaired: welded 1 duplicate vertex; split 1 "
                  "non-manifold vertex at (0.00, 0.00, 0.00) mm; flipped 1 inverted shell",
                  "40", "split 1 non-manifold vertex at (0.00, 0.00, 0.00) mm");
}

// Two 10 mm cubes overlapping in a 5 mm cube: 1875 mm³ printed, not 2000.
TEST(DesignBadMesh, OverlappingShellsAreJoinedIntoTheirUnion) {
  const std::string joined =
      "2 overlapping shells joined into one solid; union volume 1875 mm³, overlap 125 mm³";
  expect_repaired("self_intersecting.obj", "36 triangles, 1 shell(s), repaired: " + joined, "40",
                  joined);
}

TEST(DesignBadMesh, AShellThroughItselfIsRefusedWithItsTrianglePairs) {
  expect_refused("self_intersecting_shell.obj",
                 {"self-intersection × 6 at triangle pairs (0, 2), (0, 3), (0, 6) and 3 more"},
                 "merge the intersecting parts with a boolean union or remesh them (6 triangle "
                 "pairs intersect; the shells could not be joined here: they intersect "
                 "themselves or are not closed)");
}

TEST(DesignBadMesh, InvertedShellIsFlipped) {
  expect_repaired("inverted.obj", "12 triangles, 1 shell(s), repaired: flipped 1 inverted shell");
}

TEST(DesignBadMesh, InconsistentOrientationIsReoriented) {
  expect_repaired("inconsistent.obj", "12 triangles, 1 shell(s), repaired: reoriented 2 triangles");
}

TEST(DesignBadMesh, DegenerateTrianglesAreRemoved) {
  expect_repaired("degenerate.obj",
                  "12 triangles, 1 shell(s), repaired: removed 2 degenerate triangles; dropped 1 "
                  "vertex no longer used");
}

// Several disjoint shells are a solid: nothing to repair, the count is in the summary. The
// shells stand far apart: at 40 mm the toy is 215 mm deep, more than the printer's bed.
TEST(DesignBadMesh, SeveralShellsAreDesignedAsOneToy) {
  expect_repaired("several_shells.obj", "24 triangles, 2 shell(s)", "30");
}

}  // namespace
}  // namespace rolypoly::cli
