#include "slicer/slicer_settings.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

namespace rolypoly::slicer {
namespace {

struct PatternNames {
  std::string_view ours, prusa, cura;  // "" where the slicer has none
};

constexpr std::array<PatternNames, 9> kPatterns{{
    {"rectilinear", "rectilinear", "lines"},
    {"lines", "rectilinear", "lines"},
    {"grid", "grid", "grid"},
    {"gyroid", "gyroid", "gyroid"},
    {"cubic", "cubic", "cubic"},
    {"triangles", "triangles", "triangles"},
    {"honeycomb", "honeycomb", ""},
    {"concentric", "concentric", "concentric"},
    {"lightning", "lightning", "lightning"},
}};

Result<const PatternNames*> find_pattern(std::string_view pattern) {
  for (const PatternNames& p : kPatterns)
    if (p.ours == pattern) return &p;
  return make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("unknown infill pattern \"{}\" (known: rectilinear, lines, grid, gyroid, "
                  "cubic, triangles, honeycomb, concentric, lightning)",
                  pattern));
}

bool solid(double percent) { return percent >= 100.0 - 1e-9; }

// A solid region's infill as solid infill in every layer: left as 100 % sparse infill,
// PrusaSlicer lays it beside the solid infill of its top and bottom skins and vertical
// shells with a gap of about a line's width at every seam (2.2 % of a base's volume missing,
// docs/layer_model.md); as one solid infill it lays the layers' volume.
Settings solid_region_settings(double fill_percent) {
  if (!solid(fill_percent)) return {};
  return {{"fill_pattern", "rectilinear"}, {"solid_infill_every_layers", "1"}};
}

}  // namespace

Result<std::string> prusa_fill_pattern(std::string_view pattern) {
  Result<const PatternNames*> p = find_pattern(pattern);
  if (!p) return p.error();
  return std::string((*p)->prusa);
}

Result<std::string> cura_infill_pattern(std::string_view pattern) {
  Result<const PatternNames*> p = find_pattern(pattern);
  if (!p) return p.error();
  if ((*p)->cura.empty())
    return make_error(
        ErrorCode::kUnsupported,
        fmt::format("Cura has no \"{}\" infill pattern: design with another print profile",
                    pattern));
  return std::string((*p)->cura);
}

std::string number_text(double value) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), r.ptr);
}

std::string percent_text(double percent) {
  const double rounded = std::round(percent * 100.0) / 100.0;
  std::array<char, 32> buf{};
  const auto r =
      std::to_chars(buf.data(), buf.data() + buf.size(), rounded, std::chars_format::fixed, 2);
  std::string s(buf.data(), r.ptr);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s + "%";
}

double cura_infill_line_distance_mm(std::string_view p, double line_width_mm,
                                    double density_percent) {
  if (density_percent <= 0) return 0.0;
  double factor = 1.0;
  if (p == "grid" || p == "tetrahedral" || p == "quarter_cubic")
    factor = 2.0;
  else if (p == "triangles" || p == "trihexagon" || p == "cubic" || p == "cubicsubdiv")
    factor = 3.0;
  else if (p == "lightning")
    factor = 1.6;
  return line_width_mm * 100.0 / density_percent * factor;
}

Result<Settings> prusa_object_settings(const print_model::PrintProfile& print,
                                       double fill_percent) {
  Result<std::string> pattern = prusa_fill_pattern(print.infill_pattern);
  if (!pattern) return pattern.error();
  const std::string width = number_text(print.line_width_mm);
  Settings s = {
      {"layer_height", number_text(print.layer_height_mm)},
      {"perimeters", std::to_string(print.perimeters)},
      {"top_solid_layers", std::to_string(print.top_layers)},
      {"bottom_solid_layers", std::to_string(print.bottom_layers)},
      // Thickness minimums would add solid layers the mass model does not know about.
      {"top_solid_min_thickness", "0"},
      {"bottom_solid_min_thickness", "0"},
      // PrusaSlicer's default (70 mm²) turns every small section of the toy (ears, legs,
      // tail) solid, which the mass model would not see.
      {"solid_infill_below_area", "0"},
      // The vertical shells the layer model computes (docs/layer_model.md). PrusaSlicer 2.5's
      // default is off, and then discover_horizontal_shells grows every shell narrower than
      // three lines by 1.35 mm: on Spot at 80 mm, 12 % more solid infill than the model has.
      {"ensure_vertical_shell_thickness", "1"},
      {"extrusion_width", width},
      {"perimeter_extrusion_width", width},
      {"external_perimeter_extrusion_width", width},
      {"infill_extrusion_width", width},
      {"solid_infill_extrusion_width", width},
      {"top_infill_extrusion_width", width},
      {"fill_density", percent_text(fill_percent)},
  };
  if (!solid(fill_percent)) s.push_back({"fill_pattern", *pattern});
  for (const auto& kv : solid_region_settings(fill_percent)) s.push_back(kv);
  return s;
}

Settings prusa_modifier_settings(double fill_percent) {
  Settings s = {{"fill_density", percent_text(fill_percent)}};
  for (const auto& kv : solid_region_settings(fill_percent)) s.push_back(kv);
  return s;
}

Result<Settings> cura_mesh_settings(const print_model::PrintProfile& print, double fill_percent,
                                    CuraReader reader) {
  Result<std::string> pattern = cura_infill_pattern(print.infill_pattern);
  if (!pattern) return pattern.error();
  const std::string width = number_text(print.line_width_mm);
  if (reader == CuraReader::kCuraApp)
    return Settings{{"wall_line_count", std::to_string(print.perimeters)},
                    {"top_layers", std::to_string(print.top_layers)},
                    {"bottom_layers", std::to_string(print.bottom_layers)},
                    {"line_width", width},
                    {"infill_pattern", *pattern},
                    {"infill_sparse_density", number_text(fill_percent)}};
  Settings s = {
      {"wall_line_count", std::to_string(print.perimeters)},
      {"wall_thickness", number_text(print.perimeters * print.line_width_mm)},
      {"top_layers", std::to_string(print.top_layers)},
      {"bottom_layers", std::to_string(print.bottom_layers)},
      {"top_thickness", number_text(print.top_layers * print.layer_height_mm)},
      {"bottom_thickness", number_text(print.bottom_layers * print.layer_height_mm)},
      {"line_width", width},
      {"wall_line_width", width},
      {"wall_line_width_0", width},
      {"wall_line_width_x", width},
      {"skin_line_width", width},
      {"infill_line_width", width},
      {"infill_sparse_thickness", number_text(print.layer_height_mm)},
      {"infill_pattern", *pattern},
      {"zig_zaggify_infill", "false"},
      {"infill_sparse_density", number_text(fill_percent)},
      {"infill_line_distance",
       number_text(cura_infill_line_distance_mm(*pattern, print.line_width_mm, fill_percent))},
  };
  return s;
}

Result<Settings> cura_infill_mesh_settings(const print_model::PrintProfile& print,
                                           double fill_percent, CuraReader reader) {
  Result<std::string> pattern = cura_infill_pattern(print.infill_pattern);
  if (!pattern) return pattern.error();
  const std::string width = number_text(print.line_width_mm);
  if (reader == CuraReader::kCuraApp)
    return Settings{{"infill_mesh", "True"},
                    {"infill_mesh_order", "1"},
                    {"infill_pattern", *pattern},
                    {"infill_sparse_density", number_text(fill_percent)}};
  Settings s = {
      {"infill_mesh", "true"},
      {"infill_mesh_order", "1"},
      {"wall_line_count", "0"},
      {"top_layers", "0"},
      {"bottom_layers", "0"},
      {"line_width", width},
      {"infill_line_width", width},
      {"infill_sparse_thickness", number_text(print.layer_height_mm)},
      {"infill_pattern", *pattern},
      {"zig_zaggify_infill", "false"},
      {"infill_sparse_density", number_text(fill_percent)},
      {"infill_line_distance",
       number_text(cura_infill_line_distance_mm(*pattern, print.line_width_mm, fill_percent))},
  };
  return s;
}

Settings cura_global_settings(const print_model::PrintProfile& print,
                              const print_model::PrinterProfile& printer) {
  return {
      {"machine_width", number_text(printer.bed_x_mm)},
      {"machine_depth", number_text(printer.bed_y_mm)},
      {"machine_height", number_text(printer.max_height_mm)},
      {"machine_nozzle_size", number_text(printer.nozzle_mm)},
      {"layer_height", number_text(print.layer_height_mm)},
      {"layer_height_0", number_text(print.first_layer_height())},
  };
}

Settings cura_flow_settings(const print_model::Material& m, CuraReader reader) {
  if (m.extrusion_multiplier == 1.0) return {};
  const std::string flow = number_text(std::round(1e4 * 100.0 * m.extrusion_multiplier) / 1e4);
  Settings s{{"material_flow", flow}, {"material_flow_layer_0", flow}};
  if (reader == CuraReader::kEngine)
    for (const char* key : {"wall_material_flow", "wall_0_material_flow", "wall_x_material_flow",
                            "skin_material_flow", "roofing_material_flow", "infill_material_flow"})
      s.push_back({key, flow});
  return s;
}

}  // namespace rolypoly::slicer
