#include "mesh/validate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include "mass/mass_properties.h"
#include "support/solids.h"

namespace rolypoly::mesh {
namespace {

// A binary STL read as a soup (three vertices a triangle), kept here so that these tests
// do not depend on the real reader.
std::optional<TriangleMesh> read_binary_stl(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  char header[84];
  if (!in.read(header, sizeof header)) return std::nullopt;
  std::uint32_t count;
  std::memcpy(&count, header + 80, 4);
  std::vector<char> bytes(std::size_t{count} * 50);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) return std::nullopt;
  TriangleMesh m;
  m.vertices.reserve(3 * std::size_t{count});
  m.triangles.reserve(count);
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* rec = bytes.data() + std::size_t{t} * 50 + 12;
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 * c, 12);
      m.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    m.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  return m;
}

// Every triangle with its own three vertices, as an STL file stores it.
TriangleMesh unwelded(const TriangleMesh& m) {
  TriangleMesh s;
  for (const Triangle& t : m.triangles) {
    const auto base = static_cast<std::uint32_t>(s.vertices.size());
    for (const std::uint32_t v : t) s.vertices.push_back(m.vertices[v]);
    s.triangles.push_back({base, base + 1, base + 2});
  }
  return s;
}

TriangleMesh append(TriangleMesh a, const TriangleMesh& b) {
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (const Triangle& t : b.triangles)
    a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}

TriangleMesh reversed(TriangleMesh m) {
  for (Triangle& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

const Defect* find(const ValidationReport& r, DefectKind kind) {
  for (const Defect& d : r.defects)
    if (d.kind == kind) return &d;
  return nullptr;
}

std::string describe(const ValidationReport& r) {
  std::string s;
  for (const Defect& d : r.defects)
    s += std::string(to_string(d.kind)) + " x" + std::to_string(d.count) +
         (d.repaired ? " (repaired)" : "") + ": " + d.where + "\n";
  for (const std::string& fix : r.repairs) s += "repair: " + fix + "\n";
  s += r.is_solid ? "solid\n" : "not solid: " + r.reason + "\n";
  return s;
}

TEST(Validate, CleanCubeIsSolidWithNoDefects) {
  const ValidatedMesh v = validate_and_repair(test::box_mesh(Vec3(0, 0, 0), Vec3(10, 20, 30)));
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_TRUE(v.report.defects.empty()) << describe(v.report);
  EXPECT_TRUE(v.report.repairs.empty()) << describe(v.report);
  EXPECT_EQ(v.report.input_triangles, 12u);
  EXPECT_EQ(v.report.output_triangles, 12u);
  EXPECT_EQ(v.report.output_vertices, 8u);
  EXPECT_EQ(v.report.shells, 1u);
  EXPECT_TRUE(v.report.reason.empty());
}

TEST(Validate, CleanSphereIsSolidWithNoDefectsAndKeepsItsVolume) {
  const TriangleMesh sphere = test::uv_sphere(25.0, 48, 24);
  const ValidatedMesh v = validate_and_repair(sphere);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_TRUE(v.report.defects.empty()) << describe(v.report);
  EXPECT_EQ(v.report.output_triangles, sphere.triangles.size());
  EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, mass::solid_moments(sphere).zeroth, 1e-9);
}

TEST(Validate, EmptyMeshIsNotSolidAndSaysWhy) {
  const ValidatedMesh v = validate_and_repair(TriangleMesh{});
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_FALSE(v.report.reason.empty());
  EXPECT_EQ(v.report.output_triangles, 0u);
}

TEST(Validate, NonFiniteAndOutOfRangeTrianglesAreDroppedNotTrusted) {
  TriangleMesh m = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.vertices.push_back(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  m.vertices.push_back(Vec3(std::numeric_limits<double>::infinity(), 0, 0));
  m.triangles.push_back({0, 1, 8});
  m.triangles.push_back({9, 1, 2});
  m.triangles.push_back({0, 1, 4000000000u});
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_EQ(v.report.count(DefectKind::kNonFinite), 3u) << describe(v.report);
  EXPECT_FALSE(v.report.has_unrepaired(DefectKind::kNonFinite));
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.output_vertices, 8u);
  EXPECT_EQ(v.report.output_triangles, 12u);
}

TEST(Validate, GarbageOnlyIsNotSolid) {
  TriangleMesh m;
  m.vertices = {Vec3(std::nan(""), 0, 0), Vec3(0, 0, 0)};
  m.triangles = {{0, 1, 1}, {5, 6, 7}, {1, 1, 1}};
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_FALSE(v.report.reason.empty());
  EXPECT_TRUE(v.mesh.triangles.empty());
}

TEST(Weld, StlSoupOfACubeWeldsToEightVertices) {
  const ValidatedMesh v =
      validate_and_repair(unwelded(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3))));
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.output_vertices, 8u);
  EXPECT_EQ(v.report.count(DefectKind::kDuplicateVertices), 36u - 8u);
  EXPECT_FALSE(v.report.has_unrepaired(DefectKind::kDuplicateVertices));
  ASSERT_FALSE(v.report.repairs.empty());
  EXPECT_EQ(v.report.repairs[0], "welded 28 duplicate vertices");
}

TEST(Weld, NegativeZeroWeldsWithPositiveZero) {
  TriangleMesh m = unwelded(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  for (std::size_t i = 0; i < m.vertices.size(); i += 2)
    for (int d = 0; d < 3; ++d)
      if (m.vertices[i][d] == 0.0) m.vertices[i][d] = -0.0;
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_EQ(v.report.output_vertices, 8u);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
}

TEST(Weld, ToleranceClosesCracksThatExactWeldingLeavesOpen) {
  TriangleMesh m = unwelded(test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10)));
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    m.vertices[i] += Vec3(1e-4, -1e-4, 0.5e-4) * static_cast<double>(i % 3);
  EXPECT_FALSE(validate_and_repair(m).report.is_solid);
  ValidationOptions options;
  options.weld_tolerance_mm = 1e-3;
  const ValidatedMesh v = validate_and_repair(m, options);
  EXPECT_EQ(v.report.output_vertices, 8u);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
}

TEST(Validate, DegenerateAndDuplicateTrianglesAreRemoved) {
  TriangleMesh m = test::box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2));
  m.vertices.push_back(Vec3(1, 0, 0));    // 8: midpoint of edge 0-1
  m.triangles.push_back({0, 8, 1});       // collinear: no area
  m.triangles.push_back({2, 2, 3});       // repeated index
  m.triangles.push_back(m.triangles[3]);  // a copy
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_EQ(v.report.count(DefectKind::kDegenerateTriangle), 2u) << describe(v.report);
  EXPECT_EQ(v.report.count(DefectKind::kDuplicateTriangle), 1u);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.output_triangles, 12u);
  EXPECT_EQ(v.report.output_vertices, 8u);
}

TEST(Validate, BackToBackCopiesCancelAndJoinTwoBoxesIntoOne) {
  // Two boxes sharing a face, each closed: the shared wall appears twice, back to back.
  const TriangleMesh a = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const TriangleMesh b = test::box_mesh(Vec3(1, 0, 0), Vec3(2, 1, 1));
  const ValidatedMesh v = validate_and_repair(unwelded(append(a, b)));
  EXPECT_EQ(v.report.count(DefectKind::kDuplicateTriangle), 2u) << describe(v.report);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.output_triangles, 20u);
  EXPECT_EQ(v.report.shells, 1u);
  EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, 2.0, 1e-12);
}

TEST(Orient, InvertedMeshIsRepairedToPositiveVolumeWithTheSameMassProperties) {
  const TriangleMesh sphere = test::uv_sphere(10.0, 40, 20);
  const ValidatedMesh v = validate_and_repair(reversed(sphere));
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  const Defect* inverted = find(v.report, DefectKind::kInverted);
  ASSERT_NE(inverted, nullptr);
  EXPECT_EQ(inverted->count, 1u);
  EXPECT_TRUE(inverted->repaired);
  EXPECT_EQ(v.report.count(DefectKind::kInconsistentOrientation), 0u);
  const mass::Moments want = mass::solid_moments(sphere);
  const mass::Moments got = mass::solid_moments(v.mesh);
  EXPECT_GT(got.zeroth, 0.0);
  EXPECT_NEAR(got.zeroth, want.zeroth, 1e-9 * want.zeroth);
  EXPECT_NEAR((got.centroid() - want.centroid()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((got.inertia_about_centroid() - want.inertia_about_centroid()).norm(), 0.0,
              1e-9 * want.inertia_about_centroid().norm());
}

TEST(Orient, SoupWithAFlippedPatchIsReoriented) {
  const TriangleMesh sphere = test::uv_sphere(10.0, 32, 16);
  TriangleMesh m = sphere;
  // Flip the bottom cap and the first band: a connected patch of 3 * 32 triangles.
  for (std::size_t t = 0; t < 96; ++t) std::swap(m.triangles[t][1], m.triangles[t][2]);
  const ValidatedMesh v = validate_and_repair(unwelded(m));
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  const Defect* d = find(v.report, DefectKind::kInconsistentOrientation);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->count, 96u);
  EXPECT_TRUE(d->repaired);
  EXPECT_EQ(d->where, "triangles 0, 1, 2 and 93 more");
  EXPECT_EQ(find(v.report, DefectKind::kInverted), nullptr);
  EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, mass::solid_moments(sphere).zeroth, 1e-9);
}

TEST(Orient, InnerShellNestedInAnotherIsOrientedInward) {
  // A hollow box: the cavity's surface must point into the cavity (negative volume).
  const TriangleMesh outer = test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10));
  const TriangleMesh inner = test::box_mesh(Vec3(2, 2, 2), Vec3(8, 8, 8));
  for (const bool inner_given_outward : {true, false}) {
    const TriangleMesh m = append(outer, inner_given_outward ? inner : reversed(inner));
    const ValidatedMesh v = validate_and_repair(m);
    EXPECT_TRUE(v.report.is_solid) << describe(v.report);
    EXPECT_EQ(v.report.shells, 2u);
    EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, 1000.0 - 216.0, 1e-9);
    EXPECT_EQ(v.report.count(DefectKind::kInverted), inner_given_outward ? 1u : 0u)
        << describe(v.report);
  }
}

TEST(Orient, MoebiusStripCannotBeOrientedAndIsNotSolid) {
  // A strip of 2n triangles whose ends are joined with a half twist.
  const int n = 12;
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, w = 0.5 * a;
    const Vec3 centre(10 * std::cos(a), 10 * std::sin(a), 0);
    const Vec3 across =
        std::cos(w) * Vec3(std::cos(a), std::sin(a), 0) + std::sin(w) * Vec3(0, 0, 1);
    m.vertices.push_back(centre - 2 * across);
    m.vertices.push_back(centre + 2 * across);
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t a = 2 * i, b = 2 * i + 1;
    // The last quad joins the first with its sides swapped: the half twist.
    const std::uint32_t c = i + 1 < n ? 2 * i + 2 : 1, d = i + 1 < n ? 2 * i + 3 : 0;
    m.triangles.push_back({a, c, b});
    m.triangles.push_back({b, c, d});
  }
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_TRUE(v.report.has_unrepaired(DefectKind::kInconsistentOrientation)) << describe(v.report);
  EXPECT_EQ(v.report.count(DefectKind::kOpenBoundary), 2u * n);
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 0u);
  EXPECT_NE(v.report.reason.find("non-orientable"), std::string::npos) << v.report.reason;
}

TEST(Validate, FinOnAnEdgeReportsANonManifoldEdge) {
  TriangleMesh m = test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1));
  m.vertices.push_back(Vec3(0.5, -1, -1));  // 8: a fin hanging off edge 0-1
  m.triangles.push_back({0, 1, 8});
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_EQ(v.report.count(DefectKind::kNonManifoldEdge), 1u) << describe(v.report);
  EXPECT_TRUE(v.report.has_unrepaired(DefectKind::kNonManifoldEdge));
  EXPECT_EQ(find(v.report, DefectKind::kNonManifoldEdge)->where,
            "edge (0.00, 0.00, 0.00)-(1.00, 0.00, 0.00)");
  EXPECT_NE(v.report.reason.find("non-manifold edge"), std::string::npos) << v.report.reason;
}

// A box whose faces are n x n grids of squares, two triangles each: small holes in it are
// small against the box.
TriangleMesh grid_box(const Vec3& lo, const Vec3& hi, int n) {
  TriangleMesh m;
  const auto index = [&](const Vec3& p) {
    for (std::uint32_t i = 0; i < m.vertices.size(); ++i)
      if (m.vertices[i] == p) return i;
    m.vertices.push_back(p);
    return static_cast<std::uint32_t>(m.vertices.size() - 1);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (const int side : {0, 1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto at = [&](int i, int j) {
        Vec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
        p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
        return index(p);
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const std::uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1),
                              d = at(i, j + 1);
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          if (side) {
            m.triangles.push_back({a, b, c});
            m.triangles.push_back({a, c, d});
          } else {
            m.triangles.push_back({a, c, b});
            m.triangles.push_back({a, d, c});
          }
        }
    }
  return m;
}

bool has_repair(const ValidationReport& r, const std::string& start) {
  return std::any_of(r.repairs.begin(), r.repairs.end(),
                     [&](const std::string& s) { return s.rfind(start, 0) == 0; });
}

TEST(Validate, GridBoxIsAClosedSolid) {
  const ValidatedMesh v = validate_and_repair(grid_box(Vec3(0, 0, 0), Vec3(10, 20, 30), 6));
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_TRUE(v.report.repairs.empty()) << describe(v.report);
  EXPECT_NEAR(mass::solid_moments(v.mesh).zeroth, 6000.0, 1e-9);
}

TEST(Validate, BowTieOfTwoTrianglesSharingOnlyAVertexReportsANonManifoldVertex) {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, -1, 0), Vec3(-1, 1, 0), Vec3(-1, -1, 0)};
  m.triangles = {{0, 2, 1}, {0, 3, 4}};
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_EQ(v.report.count(DefectKind::kNonManifoldVertex), 1u) << describe(v.report);
  EXPECT_EQ(find(v.report, DefectKind::kNonManifoldVertex)->where, "vertex at (0.00, 0.00, 0.00)");
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 0u);
}

TEST(Validate, TwoClosedBoxesTouchingAtACornerAreSplitThereIntoASolid) {
  const TriangleMesh m = append(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)),
                                test::box_mesh(Vec3(1, 1, 1), Vec3(2, 3, 2)));
  const ValidatedMesh v = validate_and_repair(unwelded(m));
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.count(DefectKind::kNonManifoldVertex), 1u) << describe(v.report);
  EXPECT_FALSE(v.report.has_unrepaired(DefectKind::kNonManifoldVertex));
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 0u);
  EXPECT_TRUE(has_repair(v.report, "split 1 non-manifold vertex at (1.00, 1.00, 1.00) mm"))
      << describe(v.report);
  EXPECT_EQ(v.report.output_vertices, 16u);  // the corner once for each box
  EXPECT_EQ(v.report.shells, 2u);
  const mass::Moments got = mass::solid_moments(v.mesh);
  EXPECT_NEAR(got.zeroth, 1.0 + 2.0, 1e-12);
  EXPECT_NEAR((got.centroid() - (0.5 * Vec3(1, 1, 1) + 2.0 * Vec3(1.5, 2, 1.5)) / 3.0).norm(), 0.0,
              1e-12);
}

TEST(Validate, SmallHolesAreFilledAndReportedWithTheirSize) {
  // A 10 mm grid box of 1 mm squares (diagonal 17.3 mm) without one square of its top and
  // one triangle of its side x = 0: holes of 4 and 3 edges, 1.41 mm across (8.2 %).
  const TriangleMesh box = grid_box(Vec3(0, 0, 0), Vec3(10, 10, 10), 10);
  const auto on_plane = [&](const Triangle& t, int axis, double at) {
    return box.vertices[t[0]][axis] == at && box.vertices[t[1]][axis] == at &&
           box.vertices[t[2]][axis] == at;
  };
  std::size_t top = box.triangles.size();
  for (std::size_t t = 0; t < box.triangles.size() && top == box.triangles.size(); ++t)
    if (on_plane(box.triangles[t], 2, 10.0)) top = t;
  ASSERT_TRUE(on_plane(box.triangles[0], 0, 0.0));
  TriangleMesh m = box;
  m.triangles.clear();
  for (std::size_t t = 0; t < box.triangles.size(); ++t)
    if (t != 0 && t != top && t != top + 1) m.triangles.push_back(box.triangles[t]);
  const ValidatedMesh v = validate_and_repair(unwelded(m));
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.count(DefectKind::kOpenBoundary), 7u) << describe(v.report);
  EXPECT_FALSE(v.report.has_unrepaired(DefectKind::kOpenBoundary));
  EXPECT_TRUE(has_repair(v.report, "filled a hole of 4 edges at ")) << describe(v.report);
  EXPECT_TRUE(has_repair(v.report, "filled a hole of 3 edges at ")) << describe(v.report);
  // The patches lie in the faces' planes: the box's volume and centroid exactly.
  const mass::Moments got = mass::solid_moments(v.mesh);
  EXPECT_NEAR(got.zeroth, 1000.0, 1e-9);
  EXPECT_NEAR((got.centroid() - Vec3(5, 5, 5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(v.report.output_triangles, box.triangles.size());
}

TEST(Validate, FilledHoleReportSaysItsEdgesSizeAndArea) {
  TriangleMesh m = grid_box(Vec3(0, 0, 0), Vec3(10, 10, 10), 10);
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);  // one square, x = 0
  const ValidatedMesh v = validate_and_repair(m);
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  ASSERT_FALSE(v.report.repairs.empty());
  EXPECT_EQ(v.report.repairs[0],
            "filled a hole of 4 edges at (0.00, 0.50, 0.50) mm, 1.41 mm across (8.16 % of the "
            "model's 17.3 mm diagonal; holes up to 10.0 % are filled), adding 1.00 mm² of surface")
      << describe(v.report);
}

TEST(Validate, HolesOverTheBoundAreRefusedWithTheBound) {
  // A 2 x 2 grid box: one square of it is 7.07 mm across, 40.8 % of the diagonal.
  TriangleMesh m = grid_box(Vec3(0, 0, 0), Vec3(10, 10, 10), 2);
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_TRUE(v.report.has_unrepaired(DefectKind::kOpenBoundary));
  EXPECT_EQ(v.report.count(DefectKind::kOpenBoundary), 4u) << describe(v.report);
  EXPECT_NE(v.report.reason.find("close the 4 boundary edges (holes: 1 hole larger than the "
                                 "1.73 mm (10.0 % of the model's diagonal) up to which holes are "
                                 "filled here)"),
            std::string::npos)
      << v.report.reason;
  // A wider bound fills it.
  ValidationOptions wide;
  wide.max_hole_extent_share = 0.5;
  EXPECT_TRUE(validate_and_repair(m, wide).report.is_solid);
}

TEST(Validate, FlatSheetsAndOpenSurfacesHaveNoInsideAndAreRefused) {
  // A flat 4 x 4 grid: its one boundary loop spans the whole model.
  TriangleMesh sheet = grid_box(Vec3(0, 0, 0), Vec3(10, 10, 10), 4);
  sheet.triangles.resize(32);  // the face x = 0 only
  const ValidatedMesh flat = validate_and_repair(sheet);
  EXPECT_FALSE(flat.report.is_solid) << describe(flat.report);
  EXPECT_EQ(flat.report.count(DefectKind::kOpenBoundary), 16u);
  EXPECT_TRUE(flat.report.has_unrepaired(DefectKind::kOpenBoundary));
  // A tiny stray sheet beside a solid: small against the model, but its patch would be all
  // of its shell's surface.
  TriangleMesh stray =
      append(test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10)),
             TriangleMesh{{Vec3(20, 0, 0), Vec3(20.5, 0, 0), Vec3(20, 0.5, 0)}, {{0, 1, 2}}});
  const ValidatedMesh v = validate_and_repair(stray);
  EXPECT_FALSE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.count(DefectKind::kOpenBoundary), 3u);
  EXPECT_NE(v.report.reason.find("more than 25.0 % of its shell's surface"), std::string::npos)
      << v.report.reason;
}

TEST(Validate, TwoOverlappingBoxesAreJoinedIntoTheirUnion) {
  // [0,2]³ and [1,3]x[1.5,3.5]x[0.5,2.5] overlap in [1,2]x[1.5,2]x[0.5,2]: 0.75 mm³.
  const Vec3 ca(1, 1, 1), cb(2, 2.5, 1.5), co(1.5, 1.75, 1.25);
  const TriangleMesh m = append(test::box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2)),
                                test::box_mesh(Vec3(1, 1.5, 0.5), Vec3(3, 3.5, 2.5)));
  const ValidatedMesh v = validate_and_repair(m);
  ASSERT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_GT(v.report.count(DefectKind::kSelfIntersection), 0u);
  EXPECT_FALSE(v.report.has_unrepaired(DefectKind::kSelfIntersection)) << describe(v.report);
  EXPECT_EQ(v.report.shells, 1u);
  EXPECT_EQ(v.report.count(DefectKind::kInverted), 0u) << describe(v.report);
  EXPECT_TRUE(has_repair(v.report,
                         "2 overlapping shells joined into one solid; union volume 15.2 mm³, "
                         "overlap 0.750 mm³"))
      << describe(v.report);
  const mass::Moments got = mass::solid_moments(v.mesh);
  EXPECT_NEAR(got.zeroth, 15.25, 1e-9);
  EXPECT_NEAR((got.centroid() - (8 * ca + 8 * cb - 0.75 * co) / 15.25).norm(), 0.0, 1e-9);
  // The union is clean: validating it again changes nothing.
  const ValidatedMesh again = validate_and_repair(v.mesh);
  EXPECT_TRUE(again.report.is_solid) << describe(again.report);
  EXPECT_TRUE(again.report.repairs.empty()) << describe(again.report);
}

TEST(Validate, AShellThatIntersectsItselfIsStillRefused) {
  // A cube whose top corner is pushed through its bottom face.
  TriangleMesh m = test::box_mesh(Vec3(0, 0, 0), Vec3(10, 10, 10));
  for (Vec3& p : m.vertices)
    if (p == Vec3(10, 10, 10)) p = Vec3(5, 5, -5);
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_TRUE(v.report.has_unrepaired(DefectKind::kSelfIntersection)) << describe(v.report);
  EXPECT_NE(v.report.reason.find("the shells could not be joined here: they intersect themselves"),
            std::string::npos)
      << v.report.reason;
}

TEST(Validate, HoleReportsOpenBoundaryWithTheRightEdgeCount) {
  TriangleMesh m = test::uv_sphere(10.0, 24, 12);
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 24);  // the bottom cap
  const ValidatedMesh v = validate_and_repair(unwelded(m));
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_EQ(v.report.count(DefectKind::kOpenBoundary), 24u) << describe(v.report);
  // The hole is 7.3 mm across, 21 % of the sphere's 34.4 mm box diagonal: over the bound.
  EXPECT_NE(v.report.reason.find("close the 24 boundary edges (holes: 1 hole larger than the "
                                 "3.44 mm (10.0 % of the model's diagonal)"),
            std::string::npos)
      << v.report.reason;
}

TEST(SelfIntersection, TwoOverlappingCubesIntersectOnlyOneOfWhichIsClosedAreNotSolid) {
  TriangleMesh open = test::box_mesh(Vec3(1, 1.5, 0.5), Vec3(3, 3.5, 2.5));
  open.triangles.pop_back();
  const TriangleMesh m = append(test::box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2)), open);
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_FALSE(v.report.is_solid);
  EXPECT_GT(v.report.count(DefectKind::kSelfIntersection), 0u) << describe(v.report);
  EXPECT_TRUE(v.report.has_unrepaired(DefectKind::kSelfIntersection));
  EXPECT_NE(v.report.reason.find("boolean union"), std::string::npos) << v.report.reason;
}

TEST(SelfIntersection, CoplanarFoldAcrossASharedEdgeCounts) {
  // Two triangles on edge 0-1, both on the same side of it in one plane: they overlap.
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, 0), Vec3(1, 2, 0)};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 1u) << describe(v.report);
}

TEST(SelfIntersection, CrossingBeyondASharedVertexCounts) {
  // Triangles sharing vertex 0 whose interiors cross along a segment from it.
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(2, -1, 0), Vec3(2, 1, 0), Vec3(2, 0, -1), Vec3(2, 0, 1)};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};
  const ValidatedMesh v = validate_and_repair(m);
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 1u) << describe(v.report);
  // The same pair with the second turned so that it only touches at the vertex.
  m.vertices[3] = Vec3(-2, 0, -1);
  m.vertices[4] = Vec3(-2, 0, 1);
  EXPECT_EQ(validate_and_repair(m).report.count(DefectKind::kSelfIntersection), 0u);
}

TEST(SelfIntersection, CheckCanBeTurnedOff) {
  const TriangleMesh m = append(test::box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2)),
                                test::box_mesh(Vec3(1, 1, 1), Vec3(3, 3, 3)));
  ValidationOptions options;
  options.check_self_intersections = false;
  const ValidatedMesh v = validate_and_repair(m, options);
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 0u);
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
}

TEST(Validate, TwoDisjointCubesAreSolidWithSeveralShells) {
  const TriangleMesh m = append(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)),
                                test::box_mesh(Vec3(3, 0, 0), Vec3(4, 1, 1)));
  const ValidatedMesh v = validate_and_repair(unwelded(m));
  EXPECT_TRUE(v.report.is_solid) << describe(v.report);
  EXPECT_EQ(v.report.shells, 2u);
  const Defect* d = find(v.report, DefectKind::kSeveralShells);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->count, 2u);
  EXPECT_EQ(v.report.count(DefectKind::kSelfIntersection), 0u);
}

TEST(Validate, ReportsProgressFromZeroToOne) {
  std::vector<double> seen;
  validate_and_repair(test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)), {},
                      [&](std::string_view stage, double f) {
                        EXPECT_EQ(stage, "validating");
                        seen.push_back(f);
                      });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
}

TEST(Validate, RandomGarbageGivesAConsistentReportAndSolidsValidateAgainUnchanged) {
  // Few vertices on a small integer grid: coincident, collinear and coplanar triangles,
  // fins, pinches, NaNs and out-of-range indices in every combination.
  std::mt19937 rng(12345);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t solids = 0;
  for (int round = 0; round < 500; ++round) {
    TriangleMesh m;
    const int nv = static_cast<int>(rng() % 10);
    for (int i = 0; i < nv; ++i) {
      Vec3 p(static_cast<double>(rng() % 3), static_cast<double>(rng() % 3),
             static_cast<double>(rng() % 3));
      if (rng() % 40 == 0) p.y() = nan;
      m.vertices.push_back(p);
    }
    const int nt = static_cast<int>(rng() % 30);
    for (int t = 0; t < nt; ++t)
      m.triangles.push_back({static_cast<std::uint32_t>(rng() % (nv + 1)),
                             static_cast<std::uint32_t>(rng() % (nv + 1)),
                             static_cast<std::uint32_t>(rng() % (nv + 1))});
    if (round % 5 == 0) m = append(m, test::box_mesh(Vec3(0, 0, 0), Vec3(2, 2, 2)));

    const ValidatedMesh v = validate_and_repair(m);
    const ValidationReport& r = v.report;
    ASSERT_EQ(r.input_triangles, m.triangles.size());
    ASSERT_EQ(r.output_triangles, v.mesh.triangles.size());
    ASSERT_EQ(r.output_vertices, v.mesh.vertices.size());
    for (const Triangle& t : v.mesh.triangles)
      for (const std::uint32_t i : t) ASSERT_LT(i, v.mesh.vertices.size());
    for (const Vec3& p : v.mesh.vertices) ASSERT_TRUE(p.allFinite());
    ASSERT_EQ(r.is_solid, r.reason.empty()) << describe(r);
    if (!r.is_solid) continue;
    ++solids;
    EXPECT_GT(mass::solid_moments(v.mesh).zeroth, 0.0) << describe(r);
    const ValidatedMesh again = validate_and_repair(v.mesh);
    EXPECT_TRUE(again.report.is_solid) << describe(again.report);
    EXPECT_TRUE(again.report.repairs.empty()) << describe(again.report);
    EXPECT_EQ(again.mesh.triangles, v.mesh.triangles);
  }
  EXPECT_GT(solids, 20u);
}

TEST(Validate, ExtremeCoordinatesNeitherCrashNorChangeTheVerdict) {
  for (const double scale : {1e-150, 1e-6, 1e6, 1e150, 1e300}) {
    const TriangleMesh box =
        test::box_mesh(Vec3(-scale, -scale, -scale), Vec3(scale, scale, scale));
    EXPECT_TRUE(validate_and_repair(unwelded(box)).report.is_solid) << scale;
    const ValidatedMesh inverted = validate_and_repair(reversed(box));
    EXPECT_TRUE(inverted.report.is_solid) << scale;
    EXPECT_EQ(inverted.report.count(DefectKind::kInverted), 1u) << scale;
    EXPECT_EQ(validate_and_repair(inverted.mesh).report.count(DefectKind::kInverted), 0u) << scale;
    const TriangleMesh m =
        append(box, test::box_mesh(Vec3(0, 0, 0), Vec3(2 * scale, scale, scale)));
    EXPECT_GT(validate_and_repair(m).report.count(DefectKind::kSelfIntersection), 0u) << scale;
  }
}

// --- The test meshes of tests/data/mesh against their README (counts from the shared MANIFEST)
// ---------------------------------------

struct Expected {
  const char* file;
  std::size_t boundary_edges, nonmanifold_edges, intersecting_pairs, shells;
  bool solid, inverted;
  std::size_t degenerate = 0, duplicate = 0;
  bool nonmanifold_vertex = false, reoriented = false;
};

// tests/data/mesh/README.md: counts after welding by position, self-intersections with exact
// predicates.
constexpr Expected kManifest[] = {
    {"spot.stl", 0, 0, 0, 1, true, false},
    {"homer.stl", 0, 0, 0, 1, true, false},
    {"cactus.stl", 0, 0, 0, 1, true, false},
    {"screwdriver.stl", 0, 0, 0, 1, true, false},
    {"lion_vase.stl", 0, 0, 0, 1, true, false},
    {"teapot_closed.stl", 0, 0, 0, 2, true, false},
    {"bunny_zipper.stl", 223, 0, 0, 1, false, false},
    // Three of its six holes are small (the spout's and handle's ends, inside the body):
    // filled, their patches cross the body, 13 pairs more than the manifest's 161.
    {"utah_teapot_newell.stl", 160, 0, 174, 4, false, false, 0, 0, true},
    {"owl_bottom_t10k_49884.stl", 0, 4, 617, 9, false, false},
    {"spot_flipped.stl", 0, 0, 0, 1, true, true},
    {"spot_holes.stl", 54, 0, 0, 1, true, false},                      // three small holes filled
    {"spot_defects.stl", 5, 5, 2, 2, false, false, 2, 2, true, true},  // sliver pinches a vertex
    {"spot_overlap.stl", 0, 0, 314, 2, true, false},                   // the shells joined
};

class SharedMeshes : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedMeshes, ReportMatchesTheManifest) {
  const Expected& e = GetParam();
  const std::filesystem::path path =
      std::filesystem::path(ROLYPOLY_TEST_DATA_DIR) / "mesh" / e.file;
  const std::optional<TriangleMesh> soup = read_binary_stl(path);
  ASSERT_TRUE(soup.has_value()) << path;
  const ValidatedMesh v = validate_and_repair(*soup);
  const ValidationReport& r = v.report;
  SCOPED_TRACE(describe(r));
  EXPECT_EQ(r.count(DefectKind::kOpenBoundary), e.boundary_edges);
  EXPECT_EQ(r.count(DefectKind::kNonManifoldEdge), e.nonmanifold_edges);
  EXPECT_EQ(r.count(DefectKind::kSelfIntersection), e.intersecting_pairs);
  // The manifest counts the input's shells; the repairs can remove some (spot_defects'
  // dangling collinear sliver), which the report tells as a repaired kSeveralShells.
  EXPECT_EQ(std::max<std::size_t>(1, r.count(DefectKind::kSeveralShells)), e.shells);
  EXPECT_EQ(r.is_solid, e.solid);
  EXPECT_EQ(r.count(DefectKind::kInverted) > 0, e.inverted);
  EXPECT_EQ(r.count(DefectKind::kDegenerateTriangle), e.degenerate);
  EXPECT_EQ(r.count(DefectKind::kDuplicateTriangle), e.duplicate);
  EXPECT_EQ(r.count(DefectKind::kNonManifoldVertex) > 0, e.nonmanifold_vertex);
  EXPECT_EQ(r.count(DefectKind::kInconsistentOrientation) > 0, e.reoriented);
  EXPECT_EQ(r.input_triangles, soup->triangles.size());
  if (e.solid) {
    EXPECT_GT(mass::solid_moments(v.mesh).zeroth, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Validate, SharedMeshes, ::testing::ValuesIn(kManifest),
                         [](const ::testing::TestParamInfo<Expected>& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(Validate, SpotFlippedIsRepairedToTheMassPropertiesOfSpot) {
  const std::filesystem::path dir = std::filesystem::path(ROLYPOLY_TEST_DATA_DIR) / "mesh";
  const ValidatedMesh spot = validate_and_repair(*read_binary_stl(dir / "spot.stl"));
  const ValidatedMesh flipped = validate_and_repair(*read_binary_stl(dir / "spot_flipped.stl"));
  ASSERT_TRUE(flipped.report.is_solid) << describe(flipped.report);
  const mass::Moments want = mass::solid_moments(spot.mesh);
  const mass::Moments got = mass::solid_moments(flipped.mesh);
  EXPECT_GT(got.zeroth, 0.0);
  EXPECT_NEAR(got.zeroth, want.zeroth, 1e-12 * want.zeroth);
  EXPECT_NEAR((got.centroid() - want.centroid()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((got.inertia_about_centroid() - want.inertia_about_centroid()).norm(), 0.0,
              1e-12 * want.inertia_about_centroid().norm());
}

TEST(Validate, SpotHolesIsFilledCloseToTheVolumeOfSpot) {
  const std::filesystem::path dir = std::filesystem::path(ROLYPOLY_TEST_DATA_DIR) / "mesh";
  const ValidatedMesh spot = validate_and_repair(*read_binary_stl(dir / "spot.stl"));
  const ValidatedMesh holes = validate_and_repair(*read_binary_stl(dir / "spot_holes.stl"));
  ASSERT_TRUE(holes.report.is_solid) << describe(holes.report);
  std::size_t filled = 0;
  for (const std::string& repair : holes.report.repairs)
    filled += repair.rfind("filled a hole", 0) == 0;
  EXPECT_EQ(filled, 3u) << describe(holes.report);
  const mass::Moments want = mass::solid_moments(spot.mesh);
  const mass::Moments got = mass::solid_moments(holes.mesh);
  EXPECT_NEAR(got.zeroth, want.zeroth, 2e-3 * want.zeroth);
  EXPECT_NEAR((got.centroid() - want.centroid()).norm(), 0.0, 2e-3);
}

TEST(Validate, SpotOverlapIsJoinedIntoOneSolidNotCountedTwice) {
  const std::filesystem::path dir = std::filesystem::path(ROLYPOLY_TEST_DATA_DIR) / "mesh";
  const ValidatedMesh spot = validate_and_repair(*read_binary_stl(dir / "spot.stl"));
  const ValidatedMesh overlap = validate_and_repair(*read_binary_stl(dir / "spot_overlap.stl"));
  ASSERT_TRUE(overlap.report.is_solid) << describe(overlap.report);
  EXPECT_EQ(overlap.report.shells, 1u);
  EXPECT_TRUE(
      has_repair(overlap.report, "2 overlapping shells joined into one solid; union volume"))
      << describe(overlap.report);
  // The small copy (0.35 x: 4.3 % of Spot's volume) is partly inside Spot's head.
  const double spot_volume = mass::solid_moments(spot.mesh).zeroth;
  const double copy_volume = 0.35 * 0.35 * 0.35 * spot_volume;
  const double joined = mass::solid_moments(overlap.mesh).zeroth;
  EXPECT_GT(joined, spot_volume);
  EXPECT_LT(joined, spot_volume + copy_volume);
  const ValidatedMesh again = validate_and_repair(overlap.mesh);
  EXPECT_TRUE(again.report.is_solid) << describe(again.report);
}

// Validation speed on the 576k-triangle bunny is measured by tests/bench (BM_BunnyValidate).

}  // namespace
}  // namespace rolypoly::mesh
