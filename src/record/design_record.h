#pragma once
// design.json, the design record: every input, setting, region and result of a design, with
// units and the tool's version, and where the slicer plate put each part. `rolypoly design`
// writes it; slice, verify, postprocess and the slicer loop read it back. This is the one
// place that spells its keys: docs/design-json.md describes the format.
//
// Frames: the toy frame (z up, floor z = 0, the base's vertex at the origin, mm) for
// everything but the plate, whose maps go from the toy frame to the slicer's bed.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "core/rigid_transform.h"
#include "core/vec.h"
#include "design/base_material_choice.h"
#include "design/base_shape.h"
#include "design/fit_base.h"
#include "design/toy_check.h"
#include "design/weight_pocket.h"
#include "mass/grid.h"
#include "mass/mass_properties.h"
#include "print_model/profiles.h"

namespace rolypoly::record {

// design.json's "format_version". Raise it when a reader of the old format would misread the
// new one (a key renamed, a meaning changed); adding a key does not need it.
inline constexpr int kFormatVersion = 2;

struct DefectRecord {
  std::string kind;  // mesh::to_string(DefectKind)
  std::size_t count = 0;
  std::string where;
  bool repaired = false;
};

struct InputRecord {
  std::string file;
  std::string units = "mm";
  std::string up = "+z";
  std::optional<double> height_mm, scale;  // as the user gave them
  double scale_to_mm = 1.0;                // applied to the file's coordinates
  std::size_t input_triangles = 0, triangles = 0, shells = 0;
  std::vector<DefectRecord> defects;
  std::vector<std::string> repairs;
};

struct SettingsRecord {
  print_model::Material material;       // U's filament (--material, --upper-material)
  print_model::Material base_material;  // L's (--base-material); U's when the toy has one
  std::optional<design::BaseMaterialChoice> base_material_choice;  // --base-material auto
  print_model::PrintProfile print;
  print_model::PrinterProfile printer;
  print_model::DensityProfile density_profile;  // with its curve
  design::BaseWeights weights;
  double min_infill_percent = 10.0, max_infill_percent = 100.0;
  double margin_limit = 0.9;  // 2a·c_M ≤ margin_limit
  double cell_mm = 0.0, lattice_mm = 0.0, cut_height_mm = 0.0;
  std::string shell_rules;  // the layer model's: "prusa-slicer" or "cura-engine"
  bool peg_enabled = true;
};

struct UpperRecord {
  std::string file = "upper.stl";
  double height_mm = 0.0;  // above the interface
  double footprint_radius_mm = 0.0, footprint_area_mm2 = 0.0;
  Vec3 input_to_upper_offset_mm = Vec3::Zero();
  Vec2 shift_on_base_mm = Vec2::Zero();
  Vec3 bounds_min_mm = Vec3::Zero(), bounds_max_mm = Vec3::Zero();  // of upper.stl, toy frame
  double volume_mm3 = 0.0, shell_volume_mm3 = 0.0, infill_volume_mm3 = 0.0;
};

struct PegRecord {
  Vec2 center_mm = Vec2::Zero();  // toy frame, on L's top
  double radius_mm = 0.0, height_mm = 0.0, socket_radius_mm = 0.0, socket_depth_mm = 0.0;
};

struct BaseRecord {
  std::string file = "base.stl";
  design::BaseShape shape;
  double volume_mm3 = 0.0;
  double infill_percent = 100.0;
  std::optional<PegRecord> peg;
};

struct RegionRecord {
  double nominal_percent = 0.0;    // the slicer setting
  double fraction = 0.0;           // the real volume fraction the design assumed
  double infill_volume_mm3 = 0.0;  // sparse-infill volume of U in the region
  std::vector<int> cells;          // grid cells, i + nx·(j + ny·k)
  std::string file;                // the region's mesh, relative to the folder
  // What the slicer's infill anchors lay there beyond the calibration cube's share of them:
  // the region's sparse infill is fraction × infill_volume_mm3 + anchor_mm3 (can be < 0).
  double anchor_mm3 = 0.0;
};

// The analysis's verdict (analysis/verdict.h): the one answer the summary, the report and the
// exit code give.
struct VerdictRecord {
  bool rights_itself = false;
  std::string headline;        // "Rights itself", "Rights itself in only 18.3 % of printed toys"
  double success_share = 0.0;  // of the simulated prints, 0..1
  double min_success = 0.95;
};

struct ResultRecord {
  // Mass properties of the whole toy, of U and of L (L with the weight in its pocket, if
  // any), and every balance figure; design.json has U's and L's under "upper" and "base".
  design::ToyCheck check;
  double objective = 0.0, certified_gap = 0.0;
  double objective_mass_term = 0.0;  // eq. 23's first term: L's volume over U's, at U's density
  double base_to_upper_mass_ratio = 0.0;  // m_L / m_U, each at its own density
  int rounds = 0;
  std::optional<VerdictRecord> verdict;  // absent when the design was not analysed
  bool printable_files = true;           // false: a failed design, only design.json and report
};

// How U's place on L is set at assembly: L's peg in U's socket, the printed jig, or nothing.
struct AlignmentRecord {
  std::string kind = "none";      // "peg", "jig" or "none"
  std::optional<double> play_mm;  // the sideways play it leaves
  std::string file;               // jig.stl; empty for a peg or none
};

struct PlateModifierRecord {
  std::string name;
  double fill_density_percent = 0.0;
  std::string region_file;  // empty when none
};

struct PlateObjectRecord {
  std::string name;  // "upper" or "base"
  double fill_density_percent = 0.0;
  std::string region_file;  // the level the object's own density comes from; empty: none
  RigidTransform toy_to_plate;
  std::vector<PlateModifierRecord> modifiers;
};

// Where the slicer projects put the parts: the plate frame is the bed's corner at the origin,
// z up, mm, the G-code frame of `rolypoly slice`.
struct PlateRecord {
  double bed_x_mm = 0.0, bed_y_mm = 0.0;
  std::string prusa_slicer_file = "toy.3mf", cura_file = "toy.cura.3mf";
  PlateObjectRecord upper, base;
};

struct DesignRecord {
  int format_version = kFormatVersion;
  std::string tool_version;
  InputRecord input;
  SettingsRecord settings;
  UpperRecord upper;
  BaseRecord base;
  std::optional<design::WeightPocket> weight_pocket;
  mass::Grid grid;
  std::vector<RegionRecord> regions;
  ResultRecord result;
  std::vector<std::string> notes;
  AlignmentRecord alignment;
  // Every file of the folder that is this design's, relative to it (a later design removes
  // them); empty in records of `design --json`.
  std::vector<std::string> files;
  std::optional<PlateRecord> plate;  // absent in `design --json` (no folder was written)
};

// L's plastic alone: the base's designed mass and centre of mass less the weight in its
// pocket, which is not printed.
struct PartMass {
  double mass_g = 0.0;
  Vec3 center_of_mass_mm = Vec3::Zero();
};
PartMass base_plastic(const DesignRecord& record);

nlohmann::json to_json(const DesignRecord& record);

// Errors: kParse naming `name` when the text is not JSON, lacks a field or holds a value out
// of range; kUnsupported when its format_version is not kFormatVersion (saying which
// rolypoly wrote it and to design again).
Result<DesignRecord> parse_design_record(std::string_view json_text, std::string_view name);

// Errors: kIo when unreadable, kLimit above 256 MiB, then those of parse_design_record.
Result<DesignRecord> read_design_record(const std::filesystem::path& path);

// design.json written atomically (core/atomic_file.h).
Status write_design_record(const DesignRecord& record, const std::filesystem::path& path);

// "fnv1a64:<16 hex digits>" of the record's canonical JSON (its keys sorted, numbers as
// written): two designs share a hash only when every field agrees.
std::string design_hash(const DesignRecord& record);

}  // namespace rolypoly::record
