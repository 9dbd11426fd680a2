#include "gcode/interpreter.h"

#include <fast_float/fast_float.h>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/text.h"
#include "gcode/layer_marker.h"

namespace rolypoly::gcode {
namespace {

constexpr double kInch = 25.4;
// Coordinates beyond a kilometre are not a print: refuse them so every sum stays finite.
constexpr double kMaxCoordinate = 1e6;

// A leading decimal number of `s` (exponent allowed: these are comments, not words).
std::optional<double> leading_number(std::string_view s, std::size_t* used = nullptr) {
  s = trim(s);
  std::size_t skip = 0;
  if (!s.empty() && s.front() == '+') skip = 1;
  double v = 0.0;
  const auto r = fast_float::from_chars(s.data() + skip, s.data() + s.size(), v);
  if (r.ec != std::errc() || !std::isfinite(v)) return std::nullopt;
  if (used) *used = static_cast<std::size_t>(r.ptr - s.data());
  return v;
}

// "1.5, 2.25" → 3.75; each item may end in a unit suffix such as "m".
std::optional<double> sum_of_list(std::string_view s) {
  double total = 0.0;
  bool any = false;
  while (!s.empty()) {
    const std::size_t comma = s.find(',');
    const auto v = leading_number(s.substr(0, comma));
    if (!v) return std::nullopt;
    total += *v;
    any = true;
    if (comma == std::string_view::npos) break;
    s.remove_prefix(comma + 1);
  }
  if (!any) return std::nullopt;
  return total;
}

// "1d 2h 3m 4s" → seconds.
std::optional<double> duration(std::string_view s) {
  double total = 0.0;
  bool any = false;
  s = trim(s);
  while (!s.empty()) {
    std::size_t used = 0;
    const auto v = leading_number(s, &used);
    if (!v || used >= s.size()) return std::nullopt;
    const char unit = s[used];
    switch (unit) {
      case 'd':
        total += *v * 86400.0;
        break;
      case 'h':
        total += *v * 3600.0;
        break;
      case 'm':
        total += *v * 60.0;
        break;
      case 's':
        total += *v;
        break;
      default:
        return std::nullopt;
    }
    any = true;
    s = trim(s.substr(used + 1));
  }
  if (!any) return std::nullopt;
  return total;
}

bool finite_coordinate(double v) { return std::fabs(v) <= kMaxCoordinate; }

}  // namespace

Interpreter::Interpreter(ExtrusionSink& sink, InterpreterOptions options)
    : sink_(sink), options_(options) {}

Error Interpreter::error(std::string message) const {
  return make_error(ErrorCode::kParse, std::move(message), fmt::format("line {}", lines_));
}

Status Interpreter::feed(std::string_view text) { return feed(parse_gcode_line(text)); }

Status Interpreter::feed(const GcodeLine& g) {
  ++lines_;
  switch (g.kind) {
    case LineKind::kEmpty:
      if (!g.comment.empty()) comment(g.comment);
      return ok_status();
    case LineKind::kCommand:
      return command(g);
    case LineKind::kExtended:
      extended(g);
      return ok_status();
    case LineKind::kError:
      return error(fmt::format("{} at column {}", g.error, g.error_column));
  }
  return ok_status();
}

void Interpreter::set_feature(std::string_view label) {
  if (label == feature_) return;
  feature_.assign(label.data(), label.size());
  ++labels_version_;
}

void Interpreter::set_object(std::string_view label) {
  if (label == object_) return;
  object_.assign(label.data(), label.size());
  ++labels_version_;
}

void Interpreter::comment(std::string_view c) {
  switch (layer_marker(c)) {
    case LayerMarker::kLayerChange:
    case LayerMarker::kChangeLayer:
      ++info_.layer_changes;
      return;
    case LayerMarker::kCuraLayer:
      ++info_.layer_markers;
      return;
    case LayerMarker::kNone:
      break;
  }
  switch (c.front()) {
    case 'T':
      if (c.starts_with("TYPE:")) return set_feature(trim(c.substr(5)));
      if (c.starts_with("TIME_ELAPSED:")) {
        if (auto v = leading_number(c.substr(13))) info_.time_elapsed_s = *v;
        return;
      }
      if (c.starts_with("TIME:")) {
        if (auto v = leading_number(c.substr(5))) info_.time_header_s = *v;
        return;
      }
      return;
    case 'F':
      if (c.starts_with("FEATURE:")) return set_feature(trim(c.substr(8)));
      if (c.starts_with("FLAVOR:")) {
        info_.flavor = std::string(trim(c.substr(7)));
        // Cura's UltiGCode and "(Volumetric)" flavours give E in mm³.
        flavor_volumetric_ =
            info_.flavor == "UltiGCode" || info_.flavor.find("Volumetric") != std::string::npos;
        return;
      }
      if (c.starts_with("Filament used:")) {  // Cura: "0.71392m", "0m" when unknown
        if (auto v = sum_of_list(c.substr(14)); v && *v > 0) info_.footer_filament_mm = *v * 1000;
      }
      return;
    case 'M':
      if (c.starts_with("MESH:")) {
        const std::string_view name = trim(c.substr(5));
        return set_object(name == "NONMESH" ? std::string_view() : name);
      }
      // UltiGCode's material volume (mm³); CuraEngine's command line leaves 6666 there.
      if (c.starts_with("MATERIAL:")) {
        if (auto v = leading_number(c.substr(9)); v && *v > 0 && *v != 6666) {
          info_.footer_filament_cm3 = *v / 1000.0;
          info_.cura_material_volume_mm3 = *v;
        }
      }
      return;
    case 'L':
      if (c.starts_with("Layer height:")) {  // Cura's header
        if (auto v = leading_number(c.substr(13)); v && *v > 0 && *v < 10)
          info_.layer_height_mm = *v;
      }
      return;
    case 'S':
      // Cura's GUI appends its settings, serialised and cut into ;SETTING_3 lines.
      if (c.starts_with("SETTING_3 ")) {
        constexpr std::size_t kMaxSettings = std::size_t{1} << 20;
        if (cura_settings_.size() < kMaxSettings) cura_settings_.append(c.substr(10));
        if (info_.cura_material_diameter_mm) return;
        const std::size_t at = cura_settings_.find("material_diameter = ");
        if (at == std::string::npos) return;
        const std::string_view rest = std::string_view(cura_settings_).substr(at + 20);
        // The number is complete once the escaped line break after it has arrived.
        const std::size_t end = rest.find('\\');
        if (end == std::string_view::npos) return;
        if (auto v = leading_number(rest.substr(0, end)); v && *v > 0 && *v < 10)
          info_.cura_material_diameter_mm = *v;
        return;
      }
      break;
    case 'E':
      if (c.starts_with("EXTRUDER_TRAIN.0.MATERIAL.VOLUME_USED:")) {  // Griffin, mm³
        if (auto v = leading_number(c.substr(38)); v && *v > 0) info_.cura_material_volume_mm3 = *v;
        return;
      }
      break;
    case 'G':
      if (c.starts_with("Generated with ") && info_.slicer.empty()) {
        info_.slicer = std::string(trim(c.substr(15)));
      }
      return;
    default:
      break;
  }
  if (c.starts_with("feature ")) return set_feature(trim(c.substr(8)));  // Simplify3D
  if (c.starts_with("printing object ")) return set_object(trim(c.substr(16)));
  if (c.starts_with("stop printing object")) return set_object({});
  if (c.starts_with("start printing object, unique label id:")) {  // OrcaSlicer, Bambu
    return set_object(fmt::format("label id {}", trim(c.substr(39))));
  }
  if (c.starts_with("stop printing object, unique label id:")) return set_object({});
  if (starts_with_ignoring_case(c, "generated by ")) {
    if (info_.slicer.empty()) {
      std::string_view s = trim(c.substr(13));
      const std::size_t on = s.find(" on ");
      info_.slicer = std::string(trim(s.substr(0, on)));
    }
    return;
  }
  if (c.starts_with("estimated printing time (normal mode) =")) {
    if (auto v = duration(c.size() > 40 ? c.substr(40) : std::string_view{}))
      info_.time_normal_s = *v;
    return;
  }
  if (const std::size_t at = c.find("total estimated time:"); at != std::string_view::npos) {
    std::string_view rest = c.substr(at + 21);
    rest = rest.substr(0, rest.find(';'));
    if (auto v = duration(rest)) info_.time_normal_s = *v;
    return;
  }
  if (c.starts_with("filament used [mm] =")) {
    if (auto v = sum_of_list(c.substr(20))) info_.footer_filament_mm = *v;
    return;
  }
  if (c.starts_with("filament used [cm3] =")) {
    if (auto v = sum_of_list(c.substr(21))) info_.footer_filament_cm3 = *v;
    return;
  }
  if (c.starts_with("filament_diameter =")) {  // PrusaSlicer/OrcaSlicer trailing config
    if (auto v = leading_number(c.substr(19).substr(0, c.substr(19).find(',')));
        v && *v > 0 && *v < 100) {
      info_.filament_diameter_mm = *v;
    }
    return;
  }
  if (c.starts_with("layer_height =")) {  // PrusaSlicer's config: global, not per object
    if (!info_.layer_height_mm)
      if (auto v = leading_number(c.substr(14)); v && *v > 0 && *v < 10) info_.layer_height_mm = *v;
    return;
  }
  if (c.starts_with("rolypoly: design_hash = ")) {
    info_.rolypoly_design_hash = std::string(trim(c.substr(24)));
    return;
  }
  if (c.starts_with("use_volumetric_e =")) {
    info_.config_volumetric_e = trim(c.substr(18)) == "1";
    return;
  }
}

void Interpreter::extended(const GcodeLine& g) {
  // Klipper's object labels, as PrusaSlicer/OrcaSlicer write them for Klipper printers.
  if (g.name == "EXCLUDE_OBJECT_START") {
    const std::size_t at = g.text.find("NAME=");
    if (at == std::string_view::npos) return;
    std::string_view name = g.text.substr(at + 5);
    name = name.substr(0, name.find(' '));
    set_object(name);
  } else if (g.name == "EXCLUDE_OBJECT_END") {
    set_object({});
  }
}

Status Interpreter::command(const GcodeLine& g) {
  if (g.letter == 'G') {
    switch (g.number) {
      case 0:
      case 1:
        return move(g);
      case 2:
      case 3:
        return arc(g, g.number == 2);
      case 10:
        // G10 with P or L sets tool offsets and temperatures (RepRapFirmware).
        if (!g.has('P') && !g.has('L')) ++events_.firmware_retracts;
        return ok_status();
      case 11:
        ++events_.firmware_unretracts;
        return ok_status();
      case 17:
      case 18:
      case 19:
        plane_ = g.number;
        return ok_status();
      case 20:
        inches_ = true;
        return ok_status();
      case 21:
        inches_ = false;
        return ok_status();
      case 28: {
        const bool all = !g.has('X') && !g.has('Y') && !g.has('Z');
        for (int a = 0; a < 3; ++a) {
          if (all || g.has(static_cast<char>('X' + a))) position_[a] = 0.0, offset_[a] = 0.0;
        }
        return ok_status();
      }
      case 90:
        axes_relative_ = false;
        e_relative_override_.reset();
        return ok_status();
      case 91:
        axes_relative_ = true;
        e_relative_override_.reset();
        return ok_status();
      case 92: {
        const double scale = inches_ ? kInch : 1.0;
        const bool none = !g.has('X') && !g.has('Y') && !g.has('Z') && !g.has('E');
        for (int a = 0; a < 3; ++a) {
          const char l = static_cast<char>('X' + a);
          if (none || g.has(l)) {
            const double v = g.value_or(l, 0.0) * scale;
            if (!finite_coordinate(v)) return error(fmt::format("G92 {} out of range", l));
            offset_[a] = position_[a] - v;
          }
        }
        if (none || g.has('E')) e_ = g.value_or('E', 0.0) * scale;
        return ok_status();
      }
      default:
        return ok_status();
    }
  }
  if (g.letter == 'T') {
    if (g.number >= 0 && static_cast<std::size_t>(g.number) < drawn_back_.size())
      tool_ = static_cast<std::size_t>(g.number);
    return ok_status();
  }
  if (g.letter == 'M') {
    switch (g.number) {
      case 82:
        e_relative_override_ = false;
        return ok_status();
      case 83:
        e_relative_override_ = true;
        return ok_status();
      case 200:
        // Marlin: D>0 sets the filament diameter and turns volumetric E on, D0 off; S0/S1
        // switch it with the stored diameter.
        if (g.has_value('D')) m200_volumetric_ = g.value_or('D', 0.0) > 0.0;
        if (g.has_value('S')) m200_volumetric_ = g.value_or('S', 0.0) != 0.0;
        return ok_status();
      case 486:
        if (g.has_value('S')) {
          const double id = g.value_or('S', -1.0);
          if (id < 0) {
            set_object({});
          } else {
            set_object(fmt::format("M486 id {}", static_cast<long long>(id)));
          }
        }
        return ok_status();
      default:
        return ok_status();
    }
  }
  return ok_status();
}

// Pushes one straight piece through the extrusion rules: deposit when E grows with XY
// travel, prime when it grows without, wipe when it shrinks while moving, else retract.
// A refill is counted in the mode of the E that refills: a file that switches between linear
// and volumetric E while retracted (none known) would mix the two.
void Interpreter::segment(const Vec3& from, const Vec3& to, double de, bool xy_travel) {
  const bool vol = volumetric();
  // E words have 5 decimals at most: differences below this are rounding, not filament.
  constexpr double kDust = 1e-9;
  double& owed = vol ? drawn_back_[tool_].volumetric : drawn_back_[tool_].linear;
  if (de > 0.0) {
    const double refill = std::min(owed, de);
    if (refill > 0.0) {
      owed -= refill;
      if (owed < kDust) owed = 0.0;
      events_.primed.add(refill, vol);
      ++events_.primes;
      sink_.unretract(from, refill, vol);
    }
    const double rest = de - refill;
    if (rest <= kDust) return;
    if (xy_travel) {
      sink_.deposit(from, to, rest, vol);
    } else {
      events_.blobbed.add(rest, vol);
      ++events_.blobs;
      sink_.deposit(to, to, rest, vol);
    }
  } else if (de < 0.0) {
    owed -= de;
    if (xy_travel || from.z() != to.z()) {
      events_.wiped.add(-de, vol);
      ++events_.wipes;
    } else {
      events_.retracted.add(-de, vol);
      ++events_.retracts;
    }
    sink_.retract(from, to, -de, vol);
  }
}

char Interpreter::target_of(const GcodeLine& g, double scale, Vec3& target) const {
  // One axis in a register; false when out of range.
  auto axis = [&](char l, double from, double offset, double& to) {
    if (!g.has_value(l)) return true;  // as Marlin, a letter without a value does not move
    const double v = g.values[static_cast<std::size_t>(l - 'A')] * scale;
    to = axes_relative_ ? from + v : v + offset;
    return finite_coordinate(to);
  };
  double x = position_.x(), y = position_.y(), z = position_.z();
  if (!axis('X', position_.x(), offset_.x(), x)) return 'X';
  if (!axis('Y', position_.y(), offset_.y(), y)) return 'Y';
  if (!axis('Z', position_.z(), offset_.z(), z)) return 'Z';
  // Stored whole, not a coordinate at a time through memory: the sinks read x and y in one
  // load, which two separate stores could not forward (a stall of about a dozen cycles a move).
  target = Vec3(x, y, z);
  return 0;
}

Status Interpreter::move(const GcodeLine& g) {
  const double scale = inches_ ? kInch : 1.0;
  Vec3 target;
  if (const char axis = target_of(g, scale, target))
    return error(fmt::format("{} out of range", axis));
  double de = 0.0;
  if (g.has_value('E')) {
    const double v = g.value_or('E', 0.0) * scale;
    de = e_relative() ? v : v - e_;
    e_ = e_relative() ? e_ + v : v;
  }
  ++moves_;
  const bool xy_travel = target.x() != position_.x() || target.y() != position_.y();
  segment(position_, target, de, xy_travel);
  position_ = target;
  return ok_status();
}

Status Interpreter::arc(const GcodeLine& g, bool clockwise) {
  const double scale = inches_ ? kInch : 1.0;
  // Plane axes (p, q), their centre-offset letters, and the linear axis.
  int p = 0, q = 1, lin = 2;
  char ip = 'I', iq = 'J';
  if (plane_ == 18) p = 2, q = 0, lin = 1, ip = 'K', iq = 'I';
  if (plane_ == 19) p = 1, q = 2, lin = 0, ip = 'J', iq = 'K';

  Vec3 target;
  if (const char axis = target_of(g, scale, target))
    return error(fmt::format("{} out of range", axis));
  double de = 0.0;
  if (g.has_value('E')) {
    const double v = g.value_or('E', 0.0) * scale;
    de = e_relative() ? v : v - e_;
  }

  // Centre offset from the start, Marlin's G2/G3 (gcode/motion/G2_G3.cpp).
  double op = 0.0, oq = 0.0;
  if (g.has_value('R')) {
    const double r = g.value_or('R', 0.0) * scale;
    const double dp = (target[p] - position_[p]) * 0.5, dq = (target[q] - position_[q]) * 0.5;
    const double len = std::hypot(dp, dq);
    if (len == 0.0 || r == 0.0) {
      return error(fmt::format("G{} with R needs a radius and distinct start and end", g.number));
    }
    const double e = (clockwise != (r < 0)) ? -1.0 : 1.0;
    const double h2 = (std::fabs(r) - len) * (std::fabs(r) + len);
    const double h = h2 >= 0 ? std::sqrt(h2) : 0.0;
    op = dp - dq / len * e * h;
    oq = dq + dp / len * e * h;
  } else if (g.has_value(ip) || g.has_value(iq)) {
    op = g.value_or(ip, 0.0) * scale;
    oq = g.value_or(iq, 0.0) * scale;
  } else {
    return error(fmt::format("G{} without a centre ({}/{}) or a radius (R)", g.number, ip, iq));
  }
  if (!finite_coordinate(op) || !finite_coordinate(oq)) return error("arc centre out of range");
  const double cp = position_[p] + op, cq = position_[q] + oq;
  const double r0 = std::hypot(op, oq);
  if (!(r0 > 0.0)) return error(fmt::format("G{} with a zero radius", g.number));
  const double sp = -op, sq = -oq;  // centre → start
  const double tp = target[p] - cp, tq = target[q] - cq;
  const double r1 = std::hypot(tp, tq);
  double angle = std::atan2(sp * tq - sq * tp, sp * tp + sq * tq);
  if (angle < 0) angle += 2 * std::numbers::pi;
  if (clockwise) angle -= 2 * std::numbers::pi;
  if (angle == 0.0 && target[p] == position_[p] && target[q] == position_[q]) {
    angle = clockwise ? -2 * std::numbers::pi : 2 * std::numbers::pi;  // a full circle
  }
  const double turns = std::floor(std::fabs(g.value_or('P', 1.0))) - 1.0;  // P: extra turns
  if (turns > 0 && turns < 1000)
    angle += (clockwise ? -2 * std::numbers::pi : 2 * std::numbers::pi) * turns;

  // Chords within the tolerance: sagitta r (1 − cos(φ/2)) ≤ tol.
  const double r_max = std::max(r0, r1);
  std::size_t n = 1;
  if (r_max > options_.arc_tolerance_mm) {
    const double phi = 2.0 * std::acos(1.0 - options_.arc_tolerance_mm / r_max);
    const double wanted = std::ceil(std::fabs(angle) / phi);
    n = wanted >= static_cast<double>(options_.max_arc_segments)
            ? options_.max_arc_segments
            : std::max<std::size_t>(1, static_cast<std::size_t>(wanted));
  }
  const double start_angle = std::atan2(sq, sp);
  Vec3 from = position_;
  for (std::size_t k = 1; k <= n; ++k) {
    Vec3 to;
    if (k == n) {
      to = target;
    } else {
      const double t = static_cast<double>(k) / static_cast<double>(n);
      const double a = start_angle + angle * t;
      const double r = r0 + (r1 - r0) * t;  // a spiral when the end is off the circle
      to[p] = cp + r * std::cos(a);
      to[q] = cq + r * std::sin(a);
      to[lin] = position_[lin] + (target[lin] - position_[lin]) * t;
    }
    const bool travel = plane_ == 17 ? (to.x() != from.x() || to.y() != from.y()) : to != from;
    segment(from, to, de / static_cast<double>(n), travel);
    from = to;
  }
  e_ += de;  // unchanged without E
  ++moves_;
  position_ = target;
  return ok_status();
}

}  // namespace rolypoly::gcode
