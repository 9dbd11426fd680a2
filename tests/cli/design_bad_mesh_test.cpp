// The real `rolypoly design` on one small file a defect class of ../shared/meshes
// (tests/data/bad/, made by make_bad.py): a defect that changes the shape to fix
// is refused with exit code 4, the file named and each defect counted and placed; a
// defect that a safe repair removes is repaired, said so with its count, and the design
// goes on.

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

// Repaired: exit 0, the summary names the file and the repair with its count.
void expect_repaired(const std::string& file, const std::string& mesh_line,
                     const std::string& height = "40") {
  SCOPED_TRACE(file);
  test::TempDir dir;
  const test::CommandResult r = design(file, dir, height);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rolypoly design: " + kBad + file + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  mesh          " + mesh_line + "\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("error:"), std::string::npos) << r.err;
}

TEST(DesignBadMesh, OpenBoundaryIsRefusedWithItsEdges) {
  expect_refused("open.obj",
                 {"open boundary × 4 at edges (0.00, 0.00, 0.00)-(10.00, 0.00, 0.00), "
                  "(0.00, 0.00, 0.00)-(0.00, 10.00, 0.00), (10.00, 0.00, 0.00)-(10.00, 10.00, "
                  "0.00) and 1 more"},
                 "close the 4 boundary edges (holes) in a mesh editor");
}

TEST(DesignBadMesh, NonManifoldEdgeIsRefusedWithItsEdge) {
  expect_refused("non_manifold_edge.obj",
                 {"non-manifold edge × 1 at edge (0.00, 0.00, 0.00)-(0.00, 0.00, 10.00)"},
                 "remove the fins or inner walls at 1 non-manifold edge");
}

TEST(DesignBadMesh, NonManifoldVertexIsRefusedWithItsVertex) {
  expect_refused("non_manifold_vertex.obj",
                 {"non-manifold vertex × 1 at vertex at (0.00, 0.00, 0.00)",
                  "several shells × 2 at shells of 4, 4 triangles"},
                 "separate or join the surfaces that touch at 1 non-manifold vertex");
}

TEST(DesignBadMesh, SelfIntersectionIsRefusedWithItsTrianglePairs) {
  expect_refused("self_intersecting.obj",
                 {"self-intersection × 18 at triangle pairs (2, 16), (2, 17), (2, 20) and 15 more",
                  "several shells × 2 at shells of 12, 12 triangles"},
                 "merge the intersecting parts with a boolean union or remesh them (18 triangle "
                 "pairs intersect)");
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
