// Registration (verify/registration.h) on G-code written here, where the placement is known by
// construction: a prism without symmetry, its outer wall 0.2 mm inside its outline, printed
// turned and moved on the bed beside a box that is not the part. The fit works on subsamples of
// the walls first and on all of them last: the pose it reaches must be the one the walls were
// written at, within the tolerance docs/gcode_attribution.md states for real slices (a few µm).

#include "verify/registration.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "gcode/toolpath.h"

namespace rolypoly::verify {
namespace {

// A convex pentagon, counter-clockwise, with no symmetry: one yaw fits.
const std::vector<Vec2> kOutline = {{0, 0}, {30, 0}, {38, 14}, {16, 26}, {-4, 12}};
constexpr double kHeightMm = 10.0;
constexpr double kLayerMm = 0.2;
constexpr double kInsetMm = 0.2;

// The outline extruded from z 0 to kHeightMm, outward-oriented.
mesh::TriangleMesh prism(const std::vector<Vec2>& outline, double height) {
  mesh::TriangleMesh m;
  const auto n = static_cast<std::uint32_t>(outline.size());
  for (const Vec2& p : outline) m.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const Vec2& p : outline) m.vertices.emplace_back(p.x(), p.y(), height);
  for (std::uint32_t i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});          // bottom, seen from below
    m.triangles.push_back({n, n + i, n + i + 1});  // top
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  return m;
}

// The convex outline moved `d` inwards: each vertex where its two edges' offset lines meet.
std::vector<Vec2> inset(const std::vector<Vec2>& outline, double d) {
  const std::size_t n = outline.size();
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &prev = outline[(i + n - 1) % n], &at = outline[i], &next = outline[(i + 1) % n];
    const Vec2 e0 = (at - prev).normalized(), e1 = (next - at).normalized();
    const Vec2 n0(-e0.y(), e0.x()), n1(-e1.y(), e1.x());  // inward (left of a CCW edge)
    // at + d·n0 + s·e0 = at + d·n1 + u·e1, solved for s.
    const Vec2 rhs = d * (n1 - n0);
    const double det = e0.x() * -e1.y() - e0.y() * -e1.x();
    const double s = (rhs.x() * -e1.y() - rhs.y() * -e1.x()) / det;
    out.push_back(at + d * n0 + s * e0);
  }
  return out;
}

Vec2 placed(const Vec2& toy, double yaw_deg, const Vec2& t) {
  const double a = yaw_deg * std::numbers::pi / 180.0;
  return {std::cos(a) * toy.x() - std::sin(a) * toy.y() + t.x(),
          std::sin(a) * toy.x() + std::cos(a) * toy.y() + t.y()};
}

// Every layer: the prism's outer wall at the pose, then a 20 mm square's, both labelled.
std::string gcode_of(double yaw_deg, const Vec2& t) {
  const std::vector<Vec2> wall = inset(kOutline, kInsetMm);
  const std::vector<Vec2> square = {{150, 20}, {170, 20}, {170, 40}, {150, 40}};
  std::string g = "M83\n";
  auto loop = [&](const std::vector<Vec2>& pts) {
    g += fmt::format("G1 X{:.4f} Y{:.4f}\n", pts.front().x(), pts.front().y());
    for (std::size_t i = 1; i <= pts.size(); ++i) {
      const Vec2& p = pts[i % pts.size()];
      g += fmt::format("G1 X{:.4f} Y{:.4f} E0.5\n", p.x(), p.y());
    }
  };
  for (int layer = 1; layer * kLayerMm <= kHeightMm + 1e-9; ++layer) {
    g += fmt::format("G1 Z{:.3f}\n", layer * kLayerMm);
    std::vector<Vec2> pts;
    for (const Vec2& p : wall) pts.push_back(placed(p, yaw_deg, t));
    g += "; printing object prism\n;TYPE:External perimeter\n";
    loop(pts);
    g += "; stop printing object prism\n; printing object square\n;TYPE:External perimeter\n";
    loop(square);
    g += "; stop printing object square\n";
  }
  return g;
}

RigidTransform pose(double yaw_deg, const Vec2& t) {
  RigidTransform m;
  m.rotation = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Vec3::UnitZ()).matrix();
  m.translation_mm = Vec3(t.x(), t.y(), 0.0);
  return m;
}

struct Case {
  double yaw_deg;
  Vec2 t;
  std::optional<RigidTransform> guess;
};

TEST(Registration, FindsTheTurnAndShiftThePartWasPrintedAtWithinMicrometres) {
  const mesh::TriangleMesh mesh = prism(kOutline, kHeightMm);
  const Vec2 t(80.0, 70.0);
  // The design's placement exactly; a plate the slicer arranged (moved and turned); none.
  for (const Case& c : {Case{37.0, t, pose(37.0, t)}, Case{200.0, t, pose(0.0, Vec2(20, 30))},
                        Case{123.0, Vec2(60, 150), std::nullopt}}) {
    auto path = gcode::read_toolpath_text(gcode_of(c.yaw_deg, c.t));
    ASSERT_TRUE(path) << path.error().describe();
    const gcode::LayerTable layers(*path);
    PartToFind part{"P", "prism.stl", &mesh, false, false, false, c.guess};
    auto fits = register_parts(*path, layers, {part});
    ASSERT_TRUE(fits) << fits.error().describe();
    ASSERT_EQ(fits->size(), 1u);
    const PartFit& f = fits->front();
    EXPECT_NEAR(f.yaw_deg, c.yaw_deg, 0.001) << c.yaw_deg;
    EXPECT_NEAR(f.toy_to_plate.translation_mm.x(), c.t.x(), 0.001) << c.yaw_deg;
    EXPECT_NEAR(f.toy_to_plate.translation_mm.y(), c.t.y(), 0.001) << c.yaw_deg;
    EXPECT_NEAR(f.toy_to_plate.translation_mm.z(), 0.0, 1e-9);
    EXPECT_NEAR(f.wall_inset_mm, kInsetMm, 0.001) << c.yaw_deg;
    EXPECT_LT(f.rms_mm, 0.001) << c.yaw_deg;
    EXPECT_EQ(f.far_fraction, 0.0) << c.yaw_deg;
    // Judged on every wall sample, not a subsample: the layers between the first two and the
    // top, about 100 samples each.
    EXPECT_GT(f.points, 40u * 90u) << c.yaw_deg;
    EXPECT_EQ(f.object_labels, std::vector<std::string>{"prism"}) << c.yaw_deg;
  }
}

TEST(Registration, APartPrintedNowhereIsNamedWithItsMismatch) {
  // The design's part is the prism twice as large: no printed object is it.
  std::vector<Vec2> big;
  for (const Vec2& p : kOutline) big.push_back(2.0 * p);
  const mesh::TriangleMesh other = prism(big, kHeightMm);
  auto path = gcode::read_toolpath_text(gcode_of(10.0, Vec2(80, 70)));
  ASSERT_TRUE(path);
  const gcode::LayerTable layers(*path);
  PartToFind part{"P", "big.stl", &other, false, false, false, std::nullopt};
  auto fits = register_parts(*path, layers, {part});
  ASSERT_FALSE(fits);
  EXPECT_NE(fits.error().message.find("P's outline"), std::string::npos) << fits.error().message;
  EXPECT_NE(fits.error().message.find("big.stl"), std::string::npos) << fits.error().message;
}

}  // namespace
}  // namespace rolypoly::verify
