#include "design/weight_pocket.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace rolypoly::design {
namespace {

constexpr double kPi = std::numbers::pi;

struct StandardWeight {
  const char* name;
  const char* what;
  WeightKind kind;
  double diameter_mm;
  double thickness_mm;
  double item_mass_g;  // 0: a steel ball, from its volume
};

// Bearing balls in the common inch sizes, and coins by their mint specifications.
constexpr std::array<StandardWeight, 10> kStandard{{
    {"ball-1/4in", "6.35 mm steel ball", WeightKind::kSteelBall, 6.35, 6.35, 0.0},
    {"ball-3/8in", "9.525 mm steel ball", WeightKind::kSteelBall, 9.525, 9.525, 0.0},
    {"ball-1/2in", "12.7 mm steel ball", WeightKind::kSteelBall, 12.7, 12.7, 0.0},
    {"ball-5/8in", "15.875 mm steel ball", WeightKind::kSteelBall, 15.875, 15.875, 0.0},
    {"ball-3/4in", "19.05 mm steel ball", WeightKind::kSteelBall, 19.05, 19.05, 0.0},
    {"ball-1in", "25.4 mm steel ball", WeightKind::kSteelBall, 25.4, 25.4, 0.0},
    {"euro-1", "1 euro coin, 23.25 mm × 2.33 mm", WeightKind::kCoins, 23.25, 2.33, 7.5},
    {"euro-2", "2 euro coin, 25.75 mm × 2.2 mm", WeightKind::kCoins, 25.75, 2.2, 8.5},
    {"us-quarter", "US quarter, 24.26 mm × 1.75 mm", WeightKind::kCoins, 24.26, 1.75, 5.67},
    {"us-penny", "US cent, 19.05 mm × 1.52 mm", WeightKind::kCoins, 19.05, 1.52, 2.5},
}};

double steel_ball_mass_g(double diameter_mm) {
  return kSteelDensityGCm3 * 1e-3 * kPi * diameter_mm * diameter_mm * diameter_mm / 6.0;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = s.find(sep, start);
    parts.push_back(
        s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) return parts;
    start = at + 1;
  }
}

bool parse_positive(std::string_view s, double& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end && std::isfinite(out) && out > 0.0;
}

bool parse_count(std::string_view s, int& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end && out >= 1 && out <= 100;
}

Error spec_error(std::string_view text, std::string_view why) {
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("--weight-pocket \"{}\": {}; give steel-ball:DIAMETER_MM, "
                                "coins:DIAMETER_MM:THICKNESS_MM:COUNT:MASS_G (mass of one coin) or "
                                "one of: {}",
                                text, why, standard_weight_names()));
}

// Distance from the point (ρ0, z0), inside the parabola z = aρ² of a meridian plane, to it.
// The closest point's ρ is a root of the stationarity cubic 2a²ρ³ + (1 − 2a z0)ρ − ρ0 = 0.
double distance_to_parabola(double a, double rho0, double z0) {
  const double p = (1.0 - 2.0 * a * z0) / (2.0 * a * a), q = -rho0 / (2.0 * a * a);
  std::vector<double> roots;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  if (disc >= 0.0) {
    const double s = std::sqrt(disc);
    roots.push_back(std::cbrt(-q / 2.0 + s) + std::cbrt(-q / 2.0 - s));
  } else {
    const double m = 2.0 * std::sqrt(-p / 3.0);
    const double theta = std::acos(std::clamp(3.0 * q / (p * m), -1.0, 1.0)) / 3.0;
    for (int k = 0; k < 3; ++k) roots.push_back(m * std::cos(theta - 2.0 * kPi * k / 3.0));
  }
  roots.push_back(0.0);
  double best = std::numeric_limits<double>::infinity();
  for (double rho : roots) {
    // Newton on the cubic polishes Cardano's rounding (which cancels badly for small a).
    for (int i = 0; i < 20 && rho != 0.0; ++i) {
      const double f = (2.0 * a * a * rho * rho + (1.0 - 2.0 * a * z0)) * rho - rho0;
      const double df = 6.0 * a * a * rho * rho + (1.0 - 2.0 * a * z0);
      if (df == 0.0) break;
      const double step = f / df;
      rho -= step;
      if (std::abs(step) <= 1e-15 * (1.0 + std::abs(rho))) break;
    }
    if (rho < 0.0) continue;
    best = std::min(best, std::hypot(rho - rho0, a * rho * rho - z0));
  }
  return best;
}

}  // namespace

const char* to_string(WeightKind kind) {
  return kind == WeightKind::kSteelBall ? "steel-ball" : "coins";
}

std::string standard_weight_names() {
  std::string out;
  for (const StandardWeight& w : kStandard) {
    if (!out.empty()) out += "; ";
    const double mass = w.item_mass_g > 0 ? w.item_mass_g : steel_ball_mass_g(w.diameter_mm);
    out += fmt::format(
        "{} ({}, {:.2f} g{})", w.name, w.what, mass,
        w.kind == WeightKind::kCoins ? fmt::format(" each; {}:COUNT for a stack", w.name) : "");
  }
  return out;
}

Result<WeightSpec> parse_weight_spec(std::string_view text) {
  const std::vector<std::string_view> parts = split(text, ':');
  WeightSpec w;
  w.name = std::string(text);
  if (parts[0] == "steel-ball") {
    if (parts.size() != 2)
      return spec_error(text, "a steel ball takes one number, its diameter in mm");
    if (!parse_positive(parts[1], w.diameter_mm))
      return spec_error(text, "the diameter must be a positive number");
    w.kind = WeightKind::kSteelBall;
    w.thickness_mm = w.diameter_mm;
    w.item_mass_g = steel_ball_mass_g(w.diameter_mm);
    return w;
  }
  if (parts[0] == "coins") {
    if (parts.size() != 5)
      return spec_error(text, "coins take four values: diameter, thickness, count, mass");
    if (!parse_positive(parts[1], w.diameter_mm) || !parse_positive(parts[2], w.thickness_mm) ||
        !parse_positive(parts[4], w.item_mass_g))
      return spec_error(text, "diameter, thickness (mm) and mass (g) must be positive numbers");
    if (!parse_count(parts[3], w.count))
      return spec_error(text, "the count must be a whole number from 1 to 100");
    w.kind = WeightKind::kCoins;
    return w;
  }
  for (const StandardWeight& s : kStandard) {
    if (parts[0] != s.name) continue;
    w.kind = s.kind;
    w.diameter_mm = s.diameter_mm;
    w.thickness_mm = s.thickness_mm;
    w.item_mass_g = s.item_mass_g > 0 ? s.item_mass_g : steel_ball_mass_g(s.diameter_mm);
    if (parts.size() == 2 && s.kind == WeightKind::kCoins) {
      if (!parse_count(parts[1], w.count))
        return spec_error(text, "the count must be a whole number from 1 to 100");
    } else if (parts.size() != 1) {
      return spec_error(
          text, s.kind == WeightKind::kCoins ? "give NAME or NAME:COUNT" : "a ball takes no count");
    }
    return w;
  }
  return spec_error(text, "unknown weight");
}

double lowest_cavity_floor_mm(double a, double radius, double wall) {
  assert(a > 0 && radius >= 0 && wall > 0);
  // The distance inside grows with z at fixed ρ (the solid is closed upwards): bisect.
  const double z_surface = a * radius * radius;
  double lo = z_surface, step = wall;
  double hi = z_surface + step;
  while (distance_to_parabola(a, radius, hi) < wall) {
    lo = hi;
    step *= 2.0;
    hi = z_surface + step;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * (1.0 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (distance_to_parabola(a, radius, mid) >= wall ? hi : lo) = mid;
  }
  return hi;
}

namespace {
double cavity_radius(const WeightSpec& w, const PocketClearance& c) {
  return 0.5 * w.diameter_mm + c.radial_mm;
}
double cavity_height(const WeightSpec& w, const PocketClearance& c) {
  return w.stack_height_mm() + c.top_mm;
}
}  // namespace

double least_base_height_mm(double a, const WeightSpec& w, double wall, const PocketClearance& c) {
  return lowest_cavity_floor_mm(a, cavity_radius(w, c), wall) + cavity_height(w, c) + wall;
}

Result<WeightPocket> place_pocket(const WeightSpec& weight, const BaseShape& base, double wall,
                                  const PocketClearance& clearance) {
  assert(base.a_per_mm > 0 && base.radius_mm > 0 && wall > 0);
  WeightPocket p;
  p.weight = weight;
  p.cavity_radius_mm = cavity_radius(weight, clearance);
  p.cavity_height_mm = cavity_height(weight, clearance);
  p.wall_mm = wall;
  p.bottom_z_mm = lowest_cavity_floor_mm(base.a_per_mm, p.cavity_radius_mm, wall);
  const double needed = p.top_z_mm() + wall;
  if (needed > base.height_mm() + 1e-9)
    return make_error(
        ErrorCode::kInfeasible,
        fmt::format("the base (r = {:.1f} mm, height {:.2f} mm) cannot hold the weight pocket "
                    "for {} ({:.2f} mm wide × {:.2f} mm cavity, {:.2f} mm walls): it would need "
                    "a base {:.2f} mm high; use a smaller ball or fewer coins, or a larger toy "
                    "(--height)",
                    base.radius_mm, base.height_mm(), weight.name, 2 * p.cavity_radius_mm,
                    p.cavity_height_mm, wall, needed));
  return p;
}

mass::Moments weight_moments(const WeightPocket& p) {
  const double m = p.weight.mass_g();
  const Vec3 c(0, 0, p.weight_center_z_mm());
  const double r = 0.5 * p.weight.diameter_mm;
  // About its centre: ∫x² dm = m r²/5 for a ball; m r²/4 across and m H²/12 along a cylinder.
  Vec3 spread;
  if (p.weight.kind == WeightKind::kSteelBall) {
    spread = Vec3::Constant(r * r / 5.0);
  } else {
    const double hh = p.weight.stack_height_mm();
    spread = Vec3(r * r / 4.0, r * r / 4.0, hh * hh / 12.0);
  }
  mass::Moments out;
  out.zeroth = m;
  out.first = m * c;
  out.second = m * (c * c.transpose() + Mat3(spread.asDiagonal()));
  return out;
}

mass::Moments weight_moments(const std::optional<WeightPocket>& p) {
  return p ? weight_moments(*p) : mass::Moments{};
}

std::optional<CavityInBase> cavity_in_base(const std::optional<WeightPocket>& p) {
  if (!p) return std::nullopt;
  return CavityInBase{p->cavity_radius_mm, p->bottom_z_mm, p->top_z_mm()};
}

double pocket_wall_mm(double wall, double top, double bottom) {
  return std::max({wall, top, bottom});
}

mass::Moments cavity_volume_moments(const WeightPocket& p) {
  const double r = p.cavity_radius_mm, hh = p.cavity_height_mm;
  const double v = kPi * r * r * hh;
  const Vec3 c(0, 0, p.bottom_z_mm + 0.5 * hh);
  mass::Moments out;
  out.zeroth = v;
  out.first = v * c;
  out.second =
      v * (c * c.transpose() + Mat3(Vec3(r * r / 4.0, r * r / 4.0, hh * hh / 12.0).asDiagonal()));
  return out;
}

mass::Moments pocket_mass_moments(const WeightPocket& p, double rho_g_mm3) {
  return weight_moments(p) - rho_g_mm3 * cavity_volume_moments(p);
}

}  // namespace rolypoly::design
