#include "design/weight_pocket.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "design/base_mesh.h"
#include "mass/mass_properties.h"
#include "mesh/validate.h"

namespace rolypoly::design {
namespace {

constexpr double kPi = std::numbers::pi;

// The distance from (ρ0, z0) to the parabola z = aρ², by brute force over ρ.
double brute_distance(double a, double rho0, double z0) {
  double best = 1e300;
  for (int i = 0; i <= 400000; ++i) {
    const double rho = 40.0 * i / 400000.0;
    best = std::min(best, std::hypot(rho - rho0, a * rho * rho - z0));
  }
  return best;
}

TEST(WeightSpec, SteelBallWeighsItsVolumeOfSteel) {
  Result<WeightSpec> w = parse_weight_spec("steel-ball:12.7");
  ASSERT_TRUE(w) << w.error().describe();
  EXPECT_EQ(w->kind, WeightKind::kSteelBall);
  // 7.85 g/cm³ × π (12.7 mm)³ / 6 = 8.4194 g.
  EXPECT_NEAR(w->mass_g(), 7.85e-3 * kPi * std::pow(12.7, 3) / 6.0, 1e-12);
  EXPECT_NEAR(w->mass_g(), 8.4194, 1e-4);
  EXPECT_DOUBLE_EQ(w->stack_height_mm(), 12.7);
}

TEST(WeightSpec, CoinStackAndItsShortNameAgree) {
  Result<WeightSpec> w = parse_weight_spec("coins:23.25:2.33:4:7.5");
  Result<WeightSpec> named = parse_weight_spec("euro-1:4");
  ASSERT_TRUE(w && named);
  EXPECT_EQ(w->kind, WeightKind::kCoins);
  EXPECT_DOUBLE_EQ(w->mass_g(), 30.0);
  EXPECT_DOUBLE_EQ(named->mass_g(), 30.0);
  EXPECT_DOUBLE_EQ(w->stack_height_mm(), named->stack_height_mm());
  EXPECT_NEAR(w->stack_height_mm(), 9.32, 1e-12);
  Result<WeightSpec> ball = parse_weight_spec("ball-1/2in");
  ASSERT_TRUE(ball);
  EXPECT_NEAR(ball->mass_g(), parse_weight_spec("steel-ball:12.7")->mass_g(), 1e-12);
}

TEST(WeightSpec, BadSpecsSayWhatIsAccepted) {
  for (const char* bad : {"", "steel-ball", "steel-ball:-3", "steel-ball:1:2", "coins:20:2:0:5",
                          "coins:20:2:3", "euro-1:x", "ball-1/2in:3", "lead-ball:10"}) {
    Result<WeightSpec> w = parse_weight_spec(bad);
    ASSERT_FALSE(w) << bad;
    EXPECT_EQ(w.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(w.error().message.find("steel-ball:DIAMETER_MM"), std::string::npos)
        << w.error().message;
    EXPECT_NE(w.error().message.find("euro-1"), std::string::npos);
  }
}

TEST(WeightPocket, OnTheAxisTheFloorIsOneWallAboveTheVertex) {
  // Within the radius of curvature 1/(2a) the vertex is the nearest point of the axis.
  EXPECT_NEAR(lowest_cavity_floor_mm(0.02, 0.0, 1.0), 1.0, 1e-9);
}

TEST(WeightPocket, TheFloorRimIsExactlyOneWallFromTheDome) {
  for (double a : {0.005, 0.02, 0.05}) {
    const double radius = 6.65, wall = 1.0;
    const double z = lowest_cavity_floor_mm(a, radius, wall);
    EXPECT_NEAR(brute_distance(a, radius, z), wall, 1e-4) << "a = " << a;
    EXPECT_LT(brute_distance(a, radius, z - 0.01), wall);
    // First order: the surface's height there plus the wall along the normal, a little more
    // for the dome curving towards the rim.
    const double first_order =
        a * radius * radius + wall * std::sqrt(1 + 4 * a * a * radius * radius);
    EXPECT_GE(z, first_order - 1e-9);
    EXPECT_LT(z, first_order + 0.1);
  }
}

TEST(WeightPocket, PlacedAsLowAsTheWallAllowsWithClearances) {
  const WeightSpec ball = *parse_weight_spec("steel-ball:12.7");
  const BaseShape base{0.02, 30.0};  // h = 18 mm
  Result<WeightPocket> p = place_pocket(ball, base, 1.0);
  ASSERT_TRUE(p) << p.error().describe();
  EXPECT_DOUBLE_EQ(p->cavity_radius_mm, 6.35 + 0.3);
  EXPECT_DOUBLE_EQ(p->cavity_height_mm, 12.7 + 0.3);
  EXPECT_DOUBLE_EQ(p->bottom_z_mm, lowest_cavity_floor_mm(0.02, 6.65, 1.0));
  EXPECT_DOUBLE_EQ(p->weight_center_z_mm(), p->bottom_z_mm + 6.35);
  EXPECT_DOUBLE_EQ(p->closing_plate_z_mm(base), 18.0 - p->bottom_z_mm);
  EXPECT_LE(p->top_z_mm() + 1.0, base.height_mm());
  EXPECT_NEAR(least_base_height_mm(0.02, ball, 1.0), p->top_z_mm() + 1.0, 1e-12);
}

TEST(WeightPocket, ABaseTooLowFailsSayingWhatToChange) {
  const WeightSpec ball = *parse_weight_spec("steel-ball:25.4");
  Result<WeightPocket> p = place_pocket(ball, BaseShape{0.02, 25.0}, 1.0);  // h = 12.5 mm
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(p.error().message.find("smaller ball"), std::string::npos) << p.error().message;
}

TEST(WeightPocket, MomentsAreTheWeightAtItsCentreLessTheCavitysPlastic) {
  const WeightSpec ball = *parse_weight_spec("steel-ball:12.7");
  const WeightPocket p = *place_pocket(ball, BaseShape{0.02, 30.0}, 1.0);
  const mass::Moments w = weight_moments(p);
  const double m = ball.mass_g(), zc = p.weight_center_z_mm(), r = 6.35;
  EXPECT_DOUBLE_EQ(w.zeroth, m);
  EXPECT_NEAR(w.first.z(), m * zc, 1e-12);
  EXPECT_DOUBLE_EQ(w.first.x(), 0.0);
  // A solid ball's inertia about its centre, 2/5 m r², on every axis.
  const Mat3 i = w.inertia_about_centroid();
  EXPECT_NEAR(i(0, 0), 0.4 * m * r * r, 1e-9);
  EXPECT_NEAR(i(2, 2), 0.4 * m * r * r, 1e-9);
  const mass::Moments c = cavity_volume_moments(p);
  const double v = kPi * 6.65 * 6.65 * 13.0;
  EXPECT_NEAR(c.zeroth, v, 1e-9);
  EXPECT_NEAR(c.first.z() / c.zeroth, p.bottom_z_mm + 6.5, 1e-12);
  const double rho = 1.24e-3;
  const mass::Moments net = pocket_mass_moments(p, rho);
  EXPECT_NEAR(net.zeroth, m - rho * v, 1e-12);
  EXPECT_NEAR(net.first.z(), m * zc - rho * v * (p.bottom_z_mm + 6.5), 1e-9);
  EXPECT_GT(net.zeroth, 6.0);  // 8.42 g of steel for 2.24 g of plastic
}

TEST(WeightPocket, CoinStackInertiaIsACylinders) {
  const WeightPocket p = *place_pocket(*parse_weight_spec("euro-1:4"), BaseShape{0.01, 40.0}, 1.0);
  const mass::Moments w = weight_moments(p);
  const Mat3 i = w.inertia_about_centroid();
  const double m = 30.0, r = 23.25 / 2, h = 4 * 2.33;
  EXPECT_NEAR(i(2, 2), 0.5 * m * r * r, 1e-9);
  EXPECT_NEAR(i(0, 0), m * (r * r / 4 + h * h / 12), 1e-9);
}

TEST(BaseMesh, TheCavityIsAnInwardShellAndTheVolumeIsOuterLessCavity) {
  const BaseShape shape{0.02, 30.0};
  const WeightPocket p = *place_pocket(*parse_weight_spec("steel-ball:12.7"), shape, 1.0);
  const std::optional<CavityInBase> cavity = cavity_in_base(p);
  ASSERT_TRUE(cavity);
  Result<mesh::TriangleMesh> plain = base_mesh(shape, std::nullopt);
  Result<mesh::TriangleMesh> holed = base_mesh(shape, std::nullopt, {}, cavity);
  ASSERT_TRUE(plain && holed);
  const mesh::ValidatedMesh v = mesh::validate_and_repair(*holed);
  EXPECT_TRUE(v.report.is_solid) << v.report.reason;
  EXPECT_EQ(v.report.shells, 2u);
  EXPECT_TRUE(v.report.repairs.empty());  // nothing flipped: the void already faces inward
  const double n = cavity->segments;
  const double prism = 0.5 * n * p.cavity_radius_mm * p.cavity_radius_mm * std::sin(2 * kPi / n) *
                       p.cavity_height_mm;
  const mass::Moments outer = mass::solid_moments(*plain), with_void = mass::solid_moments(*holed);
  EXPECT_NEAR(with_void.zeroth, outer.zeroth - prism, 1e-6 * outer.zeroth);
  // And the prism is the analytic cavity to the polygon's 2·10⁻⁴.
  EXPECT_NEAR(prism, cavity_volume_moments(p).zeroth, 3e-4 * prism);
}

}  // namespace
}  // namespace rolypoly::design
