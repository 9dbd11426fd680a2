#pragma once
// The print model's data (profiles/ folder): materials, printers, print settings and
// measured-density curves. Every profile is a small JSON file with a "kind" field.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/result.h"

namespace rolypoly::print_model {

// A filament (docs/materials.md). Two densities matter and must not be mixed up:
// density_g_cm3 is the filament's own, what every mm³ of E in a G-code weighs (the slicer's
// filament_density); the design's mass model prices geometric volume at
// printed_density_g_cm3(), the filament's density times the flow the slicer is told to use
// (PrusaSlicer's extrusion_multiplier, Cura's material_flow), since the slicer then lays
// that much more (metal fills, 1.1–1.15) or less (foaming PLA, about 0.5) filament per mm³
// of line than for plain PLA. A foaming filament only fills its lines at that flow when it
// is printed at density_holds_at_nozzle_c.
struct Material {
  std::string id;  // file stem, e.g. "pla"
  std::string name;
  double density_g_cm3 = 0.0;         // the filament's
  double extrusion_multiplier = 1.0;  // the flow the slicer uses for it
  std::string filament_type = "PLA";  // PrusaSlicer's filament_type
  double nozzle_temperature_c = 0.0;  // 0: not stated (the slicer's preset decides)
  double first_layer_nozzle_temperature_c = 0.0;
  double bed_temperature_c = 0.0;
  double first_layer_bed_temperature_c = 0.0;
  double max_volumetric_speed_mm3_s = 0.0;  // 0: not stated
  // Filled with metal or other hard powder: it wears a brass nozzle, needs hardened steel.
  bool abrasive = false;
  double min_nozzle_mm = 0.0;  // 0: any
  // Foaming filaments: the nozzle temperature at which density and flow hold.
  double density_holds_at_nozzle_c = 0.0;
  bool base_candidate = false;  // tried by --base-material auto
  std::string density_source;   // where the figures come from (a data sheet, a vendor profile)
  std::string print_note;       // what the slicer and the printer need, in a sentence or two

  double printed_density_g_cm3() const { return density_g_cm3 * extrusion_multiplier; }
  // The sentence a report shows about printing it (nozzle, temperatures).
  std::string print_summary() const;
};

struct PrinterProfile {
  std::string id;
  std::string name;
  double bed_x_mm = 0.0;
  double bed_y_mm = 0.0;
  double max_height_mm = 0.0;
  double nozzle_mm = 0.4;
  // The firmware's pause that waits for the user (a weight pocket, weight_pocket.h):
  // M601 (Prusa firmware, Buddy), M600 (filament change, Marlin with ADVANCED_PAUSE_FEATURE),
  // M0/M1 (Marlin with an LCD: "click to resume", e.g. Creality's stock Ender-3), M25, M226.
  std::string pause_gcode = "M601";
};

// The pause commands a printer profile may name (PrinterProfile::pause_gcode).
bool is_known_pause_gcode(std::string_view command);

struct PrintProfile {
  std::string id;
  std::string name;
  double nozzle_mm = 0.4;
  double line_width_mm = 0.45;
  double layer_height_mm = 0.2;
  double first_layer_height_mm = 0.0;  // 0: the layer height (the toy's projects say so)
  int perimeters = 2;
  int top_layers = 5;
  int bottom_layers = 4;
  std::string infill_pattern = "gyroid";

  // The solid shell the slicer lays around sparse infill.
  double wall_thickness_mm() const { return perimeters * line_width_mm; }
  double top_thickness_mm() const { return top_layers * layer_height_mm; }
  double bottom_thickness_mm() const { return bottom_layers * layer_height_mm; }
  double first_layer_height() const {
    return first_layer_height_mm > 0 ? first_layer_height_mm : layer_height_mm;
  }
};

// Nominal infill % → real volume fraction, piecewise linear through measured points.
struct DensityProfile {
  std::string id;
  std::string name;
  bool measured = false;  // false: the nominal mapping, to be labelled "unmeasured"
  std::string slicer;
  std::string pattern;
  std::vector<std::pair<double, double>> points;  // (nominal %, fraction), increasing
  // Infill anchors (docs/layer_model.md): along the boundary of a sparse area the slicer joins
  // and anchors its lines, laying anchor_mm × (1 − fraction) mm² more per mm of boundary and
  // mm of layer height than the fraction says; the calibration cube's fractions hold its own
  // share of it, cube_edge_per_mm2 of boundary per mm² of its sparse area. 0: not measured.
  double anchor_mm = 0.0;
  double cube_edge_per_mm2 = 0.0;

  double fraction_for_nominal(double nominal_percent) const;
  // Inverse of fraction_for_nominal; clamps to the measured range.
  double nominal_for_fraction(double fraction) const;
};

// Parsers take the text and a name for messages; loaders read a file.
Result<Material> parse_material(std::string_view json, std::string_view name);
Result<PrinterProfile> parse_printer(std::string_view json, std::string_view name);
Result<PrintProfile> parse_print(std::string_view json, std::string_view name);
Result<DensityProfile> parse_density(std::string_view json, std::string_view name);

Result<Material> load_material(const std::filesystem::path& file);
Result<PrinterProfile> load_printer(const std::filesystem::path& file);
Result<PrintProfile> load_print(const std::filesystem::path& file);
Result<DensityProfile> load_density(const std::filesystem::path& file);

// Finds `<dir>/<kind_folder>/<id>.json`, or `id` itself when it names an existing file.
Result<std::filesystem::path> find_profile(const std::filesystem::path& profiles_dir,
                                           std::string_view kind_folder, std::string_view id);

// Ids available in a profile folder (file stems), sorted.
std::vector<std::string> list_profiles(const std::filesystem::path& profiles_dir,
                                       std::string_view kind_folder);

}  // namespace rolypoly::print_model
