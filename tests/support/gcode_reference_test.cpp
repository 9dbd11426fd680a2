// The tests' independent G-code analysis (support/gcode_reference.h) on G-code whose answer is
// known exactly: two prisms, one turned and shifted, one flipped, printed by a synthetic
// slicer with walls inset by half a line, infill in one corner, a skirt and a retraction
// written after the next object's label (the PrusaSlicer trap of docs/slicers.md).

#include "support/gcode_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "support/run_command.h"

namespace rolypoly::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLayer = 0.2, kHalfLine = 0.225, kEPerMm = 0.05, kDiameter = 1.75;

using Polygon = std::vector<Vec2>;  // counter-clockwise

mesh::TriangleMesh prism(const Polygon& p, double z0, double z1) {
  // Fan-triangulated caps: the polygons here are star-shaped from their first vertex.
  mesh::TriangleMesh m;
  const auto n = static_cast<std::uint32_t>(p.size());
  for (const Vec2& v : p) m.vertices.emplace_back(v.x(), v.y(), z0);
  for (const Vec2& v : p) m.vertices.emplace_back(v.x(), v.y(), z1);
  for (std::uint32_t i = 1; i + 1 < n; ++i) {
    m.triangles.push_back({0, i + 1, i});
    m.triangles.push_back({n, n + i, n + i + 1});
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.triangles.push_back({i, j, n + j});
    m.triangles.push_back({i, n + j, n + i});
  }
  return m;
}

// The polygon moved inwards by d (miter joins).
Polygon inset(const Polygon& p, double d) {
  Polygon out;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = (p[i] - p[(i + n - 1) % n]).normalized(),
               b = (p[(i + 1) % n] - p[i]).normalized();
    const Vec2 na(-a.y(), a.x()), nb(-b.y(), b.x());
    out.push_back(p[i] + d * (na + nb) / (1.0 + na.dot(nb)));
  }
  return out;
}

struct Placement {
  double yaw_deg;
  Vec2 shift;
  bool flipped;
  double height;  // prism height: plate z = toy z (or height − toy z when flipped)
  Vec2 plate(const Vec2& toy) const {
    const Vec2 r = flipped ? Vec2(toy.x(), -toy.y()) : toy;
    const double c = std::cos(yaw_deg * kPi / 180), s = std::sin(yaw_deg * kPi / 180);
    return Vec2(c * r.x() - s * r.y(), s * r.x() + c * r.y()) + shift;
  }
};

struct Expected {
  double volume = 0;
  Vec3 first = Vec3::Zero();
};

// Writes G-code moves along toy-frame paths of one part, and sums what they deposit.
class Writer {
 public:
  explicit Writer(std::ofstream& out) : out_(out) {}
  void travel(const Vec2& plate, double z) {
    out_ << "G1 X" << plate.x() << " Y" << plate.y() << " Z" << z << " F9000\n";
    at_ = plate;
  }
  void extrude_path(const std::vector<Vec2>& toy, bool closed, const Placement& pl, double z,
                    Expected* sum) {
    travel(pl.plate(toy.front()), z);
    out_ << "G1 E" << (e_ += 1.0) << " F2100\n";  // unretract
    const std::size_t n = closed ? toy.size() + 1 : toy.size();
    for (std::size_t i = 1; i < n; ++i) {
      const Vec2 a = toy[i - 1], b = toy[i % toy.size()];
      const double len = (b - a).norm();
      e_ += len * kEPerMm;
      const Vec2 q = pl.plate(b);
      out_ << "G1 X" << q.x() << " Y" << q.y() << " E" << e_ << "\n";
      if (sum) {
        const double v = len * kEPerMm * kPi / 4 * kDiameter * kDiameter;
        const double bead_plate_z = z - kLayer / 2;
        const double tz = pl.flipped ? pl.height - bead_plate_z : bead_plate_z;
        const Vec2 m = 0.5 * (a + b);
        sum->volume += v;
        sum->first += v * Vec3(m.x(), m.y(), tz);
      }
    }
  }
  void retract() { out_ << "G1 E" << (e_ -= 1.0) << " F2100\n"; }
  void label(const std::string& type) { out_ << ";TYPE:" << type << "\n"; }

 private:
  std::ofstream& out_;
  double e_ = 0.0;
  Vec2 at_ = Vec2::Zero();
};

TEST(GcodeReference, FindsTurnedAndFlippedPartsAndTheirExactMassAndCentreOfMass) {
  TempDir dir;
  const Polygon ell = {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 16}, {0, 16}};
  const Polygon tri = {{0, 0}, {12, 0}, {0, 9}};
  const Placement pa{30.0, {100, 80}, false, 6.0}, pb{-112.5, {60, 130}, true, 5.0};
  const std::string path = dir.file("two.gcode");
  Expected ea, eb;
  {
    std::ofstream out(path);
    out << std::fixed;
    out.precision(5);
    out << "; synthetic\nG21\nG90\nM82\nG92 E0\n";
    Writer w(out);
    for (int layer = 1; layer * kLayer <= 6.0 + 1e-9; ++layer) {
      const double z = layer * kLayer;
      out << ";LAYER_CHANGE\n";
      if (layer == 1) {  // a skirt around both
        w.label("Skirt");
        w.extrude_path({{40, 50}, {140, 50}, {140, 160}, {40, 160}}, true,
                       Placement{0, {0, 0}, false, 0}, z, nullptr);
        w.retract();
      }
      out << "; printing object a\n";
      w.label("External perimeter");
      w.extrude_path(inset(ell, kHalfLine), true, pa, z, &ea);
      w.label("Perimeter");
      w.extrude_path(inset(ell, 3 * kHalfLine), true, pa, z, &ea);
      w.label("Internal infill");
      for (double y = 1.5; y < 7.0; y += 1.0)
        w.extrude_path({{10, y}, {18.5, y}}, false, pa, z, &ea);
      if (z <= 5.0 + 1e-9) {
        // The retraction that ends a comes after b's label, over a (docs/slicers.md).
        out << "; stop printing object a\n; printing object b\n";
        w.retract();
        w.label("External perimeter");
        w.extrude_path(inset(tri, kHalfLine), true, pb, z, &eb);
        w.label("Perimeter");
        w.extrude_path(inset(tri, 3 * kHalfLine), true, pb, z, &eb);
        out << "; stop printing object b\n";
      }
      w.retract();
    }
  }
  std::vector<ReferencePartSpec> specs(2);
  specs[0].name = "a";
  specs[0].toy_mesh = prism(ell, 0.0, 6.0);
  specs[1].name = "b";
  specs[1].toy_mesh = prism(tri, 0.0, 5.0);
  specs[1].flipped = true;
  ReferenceOptions options;
  options.filament_diameter_mm = kDiameter;
  Result<ReferenceAnalysis> r = analyse_gcode_reference(path, specs, options);
  ASSERT_TRUE(r) << r.error().describe();
  const ReferencePart& a = r->parts[0];
  const ReferencePart& b = r->parts[1];
  EXPECT_NEAR(a.yaw_deg, 30.0, 0.01);
  EXPECT_NEAR(a.shift_mm.x(), 100.0, 0.005);
  EXPECT_NEAR(a.shift_mm.y(), 80.0, 0.005);
  EXPECT_NEAR(b.yaw_deg, 360.0 - 112.5, 0.01);
  EXPECT_NEAR(b.shift_mm.x(), 60.0, 0.005);
  EXPECT_NEAR(b.shift_mm.y(), 130.0, 0.005);
  EXPECT_NEAR(a.wall_inset_mm, kHalfLine, 0.01);
  EXPECT_LT(a.fit_rms_mm, 0.01);
  EXPECT_NEAR(a.volume_mm3, ea.volume, 1e-6 * ea.volume);
  EXPECT_NEAR(b.volume_mm3, eb.volume, 1e-6 * eb.volume);
  const Vec3 ca = ea.first / ea.volume, cb = eb.first / eb.volume;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.com_toy_mm[k], ca[k], 0.002) << k;
    EXPECT_NEAR(b.com_toy_mm[k], cb[k], 0.002) << k;
  }
  // The skirt is excluded, and nothing else is.
  const double skirt = 2 * (100 + 110) * kEPerMm * kPi / 4 * kDiameter * kDiameter;
  EXPECT_NEAR(r->excluded_mm3, skirt, 1e-6 * skirt);
  // Round trip of the registration.
  const Vec3 toy(5, 3, 2.1);
  const Vec2 p = pa.plate(toy.head<2>());
  EXPECT_LT((a.to_toy(Vec3(p.x(), p.y(), 2.1)) - toy).norm(), 0.01);
}

TEST(GcodeReference, RefusesArcsItDoesNotHandle) {
  TempDir dir;
  const std::string path = dir.file("arc.gcode");
  std::ofstream(path) << "G1 X0 Y0\nG2 X10 Y0 I5 J0 E1\n";
  Result<ReferenceAnalysis> r = analyse_gcode_reference(path, {}, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
}

}  // namespace
}  // namespace rolypoly::test
