#include "verify/print_match.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rolypoly::verify {
namespace {

constexpr auto kWall = static_cast<std::size_t>(gcode::FeatureClass::kWall);

std::string percent_list(std::vector<double> percents) {
  std::sort(percents.begin(), percents.end());
  percents.erase(std::unique(percents.begin(), percents.end()), percents.end());
  std::string out;
  for (std::size_t i = 0; i < percents.size(); ++i) {
    if (i > 0) out += i + 1 == percents.size() ? " and " : ", ";
    out += fmt::format("{:g} %", percents[i]);
  }
  return out;
}

Status layer_height_matches(const record::DesignRecord& design, const PrintFacts& f) {
  if (design.settings.print.layer_height_mm <= 0 || f.layer_height_mm <= 0) return ok_status();
  if (std::abs(f.layer_height_mm - design.settings.print.layer_height_mm) <= 0.015)
    return ok_status();
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("{:.2f} mm layers; the design assumed {:.2f} mm: use {:.2f} mm "
                                "layers or design with a {:.2f} mm print profile",
                                f.layer_height_mm, design.settings.print.layer_height_mm,
                                design.settings.print.layer_height_mm, f.layer_height_mm));
}

// Cura's G-code without a diameter gets 2.85 mm; a file made for 1.75 mm filament then puts
// (2.85 / 1.75)² = 2.65 times the plastic in every line.
Status filament_plausible(const record::DesignRecord& design, const PrintFacts& f) {
  if (!f.filament_defaulted || design.settings.print.line_width_mm <= 0 || f.layer_height_mm <= 0)
    return ok_status();
  const gcode::FeatureTotals& walls = f.upper->by_class[kWall];
  if (walls.path_mm <= 0) return ok_status();
  const double section = walls.volume.zeroth / walls.path_mm;
  const double ratio = section / (design.settings.print.line_width_mm * f.layer_height_mm);
  if (ratio < 1.8 && ratio > 0.55) return ok_status();
  const double implied = f.filament_diameter_mm / std::sqrt(ratio);
  return make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("the G-code does not state its filament diameter; with {:.2f} mm its walls "
                  "carry {:.2f} times the plastic of a {:.2f} × {:.2f} mm line, as if the "
                  "filament were {:.2f} mm: give --filament-diameter {}",
                  f.filament_diameter_mm, ratio, design.settings.print.line_width_mm,
                  f.layer_height_mm, implied,
                  std::abs(implied - 1.75) < std::abs(implied - 2.85) ? "1.75" : "2.85"));
}

// The design's infill levels come from modifier volumes; a slice of upper.stl alone has one
// density everywhere.
Status levels_present(const record::DesignRecord& design, const PrintFacts& f) {
  double total = 0;
  for (const record::RegionRecord& r : design.regions) total += r.infill_volume_mm3;
  double design_lo = 1e9, design_hi = -1e9, got_lo = 1e9, got_hi = -1e9, got_sum = 0, got_w = 0;
  std::vector<double> percents;
  int used = 0;
  for (std::size_t l = 0; l < design.regions.size() && l < f.regions->size(); ++l) {
    const record::RegionRecord& r = design.regions[l];
    if (r.infill_volume_mm3 < 0.03 * total || r.infill_volume_mm3 <= 0) continue;
    const double got = (*f.regions)[l].deposited_mm3 / r.infill_volume_mm3;
    design_lo = std::min(design_lo, r.fraction), design_hi = std::max(design_hi, r.fraction);
    got_lo = std::min(got_lo, got), got_hi = std::max(got_hi, got);
    got_sum += got * r.infill_volume_mm3, got_w += r.infill_volume_mm3;
    percents.push_back(r.nominal_percent);
    ++used;
  }
  if (used < 2 || design_hi - design_lo < 0.15) return ok_status();
  if (got_hi - got_lo >= 0.3 * (design_hi - design_lo)) return ok_status();
  return make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("U's sparse infill fills about {:.0f} % of every region where the design has "
                  "{} regions: the slicer had none of the design's modifiers; slice toy.3mf "
                  "(PrusaSlicer, OrcaSlicer) or toy.cura.3mf (Cura), not upper.stl",
                  100.0 * got_sum / got_w, percent_list(percents)));
}

// Every wall loop has about the outer wall's length (a little less inside): their volume over
// the outer walls' counts them (Spot and a cylinder with 2 perimeters: 1.99, PrusaSlicer 2.5).
Status walls_match(const record::DesignRecord& design, const PrintFacts& f) {
  if (design.settings.print.perimeters <= 0) return ok_status();
  const double walls = printed_walls(*f.upper);
  if (walls <= 0 || std::abs(walls - design.settings.print.perimeters) <= 0.6) return ok_status();
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("U is printed with about {:.1f} walls where the design assumed {}: "
                                "use {} perimeters (walls), as the design's print profile says, or "
                                "design with a print profile of {:.0f}",
                                walls, design.settings.print.perimeters,
                                design.settings.print.perimeters, std::round(walls)));
}

}  // namespace

double main_layer_height_mm(const PartMaterial& part) {
  long best = 0;
  double most = 0;
  for (const auto& [um, v] : part.volume_by_layer_height_um)
    if (v > most) most = v, best = um;
  return static_cast<double>(best) / 1000.0;
}

double printed_walls(const PartMaterial& part) {
  if (part.outer_wall_mm3 <= 0) return 0.0;
  return part.by_class[kWall].volume.zeroth / part.outer_wall_mm3;
}

Status check_print_matches(const record::DesignRecord& design, const PrintFacts& facts) {
  // The most telling first: a slice without the modifiers is wrong in every other way too.
  if (Status s = levels_present(design, facts); !s.ok()) return s;
  if (Status s = layer_height_matches(design, facts); !s.ok()) return s;
  if (Status s = filament_plausible(design, facts); !s.ok()) return s;
  if (Status s = walls_match(design, facts); !s.ok()) return s;
  return ok_status();
}

}  // namespace rolypoly::verify
