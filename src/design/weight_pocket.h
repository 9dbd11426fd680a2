#pragma once
// An optional weight in the base L (README, "A weight in the base"): a steel ball or a stack of
// coins in a cylindrical cavity on the axis, dropped in during a pause of the print. The weight
// lowers the centre of mass more than any infill can: steel is six times as dense as PLA.
//
// The cavity is a cylinder on the axis, the weight's size plus a print clearance, placed as
// low in L as a wall of at least `wall_mm` to L's dome allows. When upright, the weight
// rests on the cavity's floor (toy z_bottom). L prints flipped (plate z = h − toy z), so in
// print the cavity's floor is its roof: the layer at plate z = h − z_bottom closes it, and
// the print pauses before that layer for the weight to go in.

#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"
#include "design/base_mesh.h"
#include "design/base_shape.h"
#include "mass/moments.h"

namespace rolypoly::design {

enum class WeightKind { kSteelBall, kCoins };

const char* to_string(WeightKind kind);

// What goes in: a ball (thickness = diameter, count 1) or `count` coins of one size.
struct WeightSpec {
  WeightKind kind = WeightKind::kSteelBall;
  std::string name;  // the spec as given, or the short name ("ball-1/2in")
  double diameter_mm = 0.0;
  double thickness_mm = 0.0;  // of one coin; the ball's diameter
  int count = 1;
  double item_mass_g = 0.0;  // one ball or one coin
  double mass_g() const { return item_mass_g * count; }
  double stack_height_mm() const { return thickness_mm * count; }
};

inline constexpr double kSteelDensityGCm3 = 7.85;

// Parses `steel-ball:DIAMETER_MM`, `coins:DIAMETER_MM:THICKNESS_MM:COUNT:MASS_G` (MASS_G of one
// coin) or a short name of standard_weight_names(), optionally `NAME:COUNT` for coins
// ("euro-1:4"). Errors: kInvalidArgument saying what is accepted.
Result<WeightSpec> parse_weight_spec(std::string_view text);

// "ball-1/2in: 12.7 mm steel ball, 8.4 g; ..." for --help and README.
std::string standard_weight_names();

struct PocketClearance {
  double radial_mm = 0.3;  // cavity radius − the weight's radius
  double top_mm = 0.3;     // cavity height − the weight's height
};

struct WeightPocket {
  WeightSpec weight;
  double cavity_radius_mm = 0.0;
  double cavity_height_mm = 0.0;
  double bottom_z_mm = 0.0;  // toy frame: the cavity's floor, where the weight rests
  double wall_mm = 0.0;      // the least plastic between the cavity and L's surface
  double top_z_mm() const { return bottom_z_mm + cavity_height_mm; }
  // Toy-frame height of the weight's centre (resting on the floor, upright).
  double weight_center_z_mm() const { return bottom_z_mm + 0.5 * weight.stack_height_mm(); }
  // Plate z at which L's print closes the cavity (L flipped: h − z_bottom).
  double closing_plate_z_mm(const BaseShape& base) const { return base.height_mm() - bottom_z_mm; }
};

// The lowest cavity floor a wall of `wall_mm` allows at the cavity radius: the least z with
// the point (radius, z) at distance ≥ wall_mm inside the paraboloid z = aρ² (the whole
// cylinder is then inside, the solid being convex and closed upwards).
double lowest_cavity_floor_mm(double a_per_mm, double cavity_radius_mm, double wall_mm);

// The least base height h = a r² that holds the cavity at curvature a: floor + cavity + wall.
double least_base_height_mm(double a_per_mm, const WeightSpec& weight, double wall_mm,
                            const PocketClearance& clearance = {});

// The pocket placed as low as the wall allows in the base `base`.
// Errors: kInfeasible when L is too low or narrow for it, saying what to change.
// Precondition: base.a_per_mm > 0, base.radius_mm > 0, wall_mm > 0.
Result<WeightPocket> place_pocket(const WeightSpec& weight, const BaseShape& base, double wall_mm,
                                  const PocketClearance& clearance = {});

// The cavity as base_mesh cuts it; nothing without a pocket.
std::optional<CavityInBase> cavity_in_base(const std::optional<WeightPocket>& pocket);

// The least plastic around the cavity: the print's walls and skins, whichever is thickest
// (the dome side prints as top skin, the flat side as bottom skin, L being flipped).
double pocket_wall_mm(double wall_thickness_mm, double top_thickness_mm,
                      double bottom_thickness_mm);

// The weight's own mass moments (g, g·mm, g·mm², toy frame): a solid ball, or a solid
// cylinder for the coin stack, resting on the cavity floor.
mass::Moments weight_moments(const WeightPocket& pocket);
// Zero without a pocket.
mass::Moments weight_moments(const std::optional<WeightPocket>& pocket);

// The cavity's volume moments (mm³, mm⁴, mm⁵, toy frame).
mass::Moments cavity_volume_moments(const WeightPocket& pocket);

// What the pocket adds to a solid L of density rho_g_mm3: the weight minus the plastic its
// cavity removes (g, g·mm, g·mm²).
mass::Moments pocket_mass_moments(const WeightPocket& pocket, double rho_g_mm3);

}  // namespace rolypoly::design
