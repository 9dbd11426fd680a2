#pragma once
// The machine state a G-code file drives, one line at a time: where the nozzle is, how
// much filament has been pushed, and what the slicer says it is printing. It turns moves
// into straight deposits for a sink, and keeps retractions, primes and wipes apart.
//
// Conventions (docs/slicers.md, "What a mass-measuring G-code reader must handle"): M82/M83;
// G90/G91 with Marlin's rule that G90/G91 set E too and a later M82/M83 overrides; G92 on E and on
// the axes (positions are reported in the frame before any G92, so a G92 X0 does not move the
// print); G28 homes to 0; G20/G21; G17/G18/G19 arc planes; G2/G3 with I/J/K or R (Marlin's
// construction, P extra turns), cut into chords within a tolerance; G10/G11 firmware retraction
// (net zero); negative E on a moving segment is a wipe; M200 D/S volumetric E; feature labels
// (;TYPE:, ; FEATURE:, ; feature), object labels (; printing object, ;MESH:,
// M486 S, EXCLUDE_OBJECT_START/END), layer markers, time estimates, footers and the
// trailing config of PrusaSlicer/OrcaSlicer.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "core/vec.h"
#include "gcode/gcode_line.h"

namespace rolypoly::gcode {

// An amount of E in the file's unit after G20/G21 scaling, kept apart by the mode it was
// given in: filament millimetres (linear) or mm³ (volumetric, M200 or a volumetric flavour).
struct EAmount {
  double linear = 0.0;
  double volumetric = 0.0;
  void add(double e, bool is_volumetric) { (is_volumetric ? volumetric : linear) += e; }
};

// Extruder motion that deposits nothing on the part. Filament drawn back (a retraction or a
// wipe) leaves the nozzle short by that much; the positive E that follows first refills it
// (an unretraction: `primed`) and deposits only what goes beyond (docs/gcode_attribution.md).
struct ExtruderEvents {
  EAmount retracted;  // negative E without travel (amounts positive)
  EAmount primed;     // positive E refilling what was drawn back (unretraction)
  EAmount wiped;      // negative E on a moving segment (amounts positive)
  EAmount blobbed;    // positive E beyond the refill without XY travel: deposited at a point
  std::size_t retracts = 0, primes = 0, wipes = 0, blobs = 0;
  std::size_t firmware_retracts = 0, firmware_unretracts = 0;  // G10 / G11
};

// What the file says about itself, from comments and commands.
struct FileInfo {
  std::string slicer;                          // "PrusaSlicer 2.5.0", "Cura_SteamEngine 4.13.0"
  std::string flavor;                          // Cura's ;FLAVOR:
  std::optional<double> filament_diameter_mm;  // ; filament_diameter = 1.75
  bool config_volumetric_e = false;            // ; use_volumetric_e = 1 (whole file)
  std::optional<double> time_normal_s;         // ; estimated printing time (normal mode) = ...
  std::optional<double> time_header_s;         // Cura ;TIME:
  std::optional<double> time_elapsed_s;        // Cura's last ;TIME_ELAPSED:
  std::optional<double> footer_filament_mm;    // ; filament used [mm], ;Filament used: ..m
  std::optional<double> footer_filament_cm3;   // ; filament used [cm3], ;MATERIAL: (mm³/1000)
  std::size_t layer_changes = 0;               // ;LAYER_CHANGE
  std::size_t layer_markers = 0;               // ;LAYER:n
  std::optional<double> layer_height_mm;       // Cura's ;Layer height:, PrusaSlicer's config
  // Cura's own statement of the filament: its settings block (;SETTING_3, written by the GUI)
  // naming material_diameter, or a material volume (UltiGCode ;MATERIAL:, Griffin's
  // ;EXTRUDER_TRAIN.0.MATERIAL.VOLUME_USED:) with ;Filament used: (length).
  std::optional<double> cura_material_diameter_mm;
  std::optional<double> cura_material_volume_mm3;
  std::string rolypoly_design_hash;  // "; rolypoly: design_hash = ..." of a postprocess block
};

class ExtrusionSink {
 public:
  virtual ~ExtrusionSink() = default;
  // A straight deposit from `from` to `to` (mm) of `e` > 0 E units, filament mm or, when
  // `volumetric`, mm³. `from` == `to` in XY for a blob (positive E beyond a refill, no XY
  // travel), deposited at that point.
  virtual void deposit(const Vec3& from, const Vec3& to, double e, bool volumetric) = 0;
  // Extruder motion that deposits nothing, where the nozzle is: a retraction (`e` > 0 drawn
  // back, with `from` == `to` unless it is a wipe) and an unretraction (`e` > 0 refilled).
  virtual void retract(const Vec3& from, const Vec3& to, double e, bool volumetric) {
    (void)from, (void)to, (void)e, (void)volumetric;
  }
  virtual void unretract(const Vec3& at, double e, bool volumetric) {
    (void)at, (void)e, (void)volumetric;
  }
};

struct InterpreterOptions {
  double arc_tolerance_mm = 0.001;  // largest distance of a chord from its arc
  std::size_t max_arc_segments = 4096;
};

class Interpreter {
 public:
  explicit Interpreter(ExtrusionSink& sink, InterpreterOptions options = {});

  // One line without its terminator. Errors (malformed syntax, a motion command with a
  // bad parameter, an arc without centre) have `where` = "line N"; the state is unchanged.
  Status feed(std::string_view line);
  // The same for a line already parsed (parse_gcode_line; its views must still be valid).
  Status feed(const GcodeLine& parsed);

  const Vec3& position_mm() const { return position_; }  // frame before any G92
  double logical_e() const { return e_; }
  bool e_relative() const { return e_relative_override_.value_or(axes_relative_); }
  bool volumetric() const { return m200_volumetric_ || flavor_volumetric_; }
  bool inches() const { return inches_; }

  // Current labels: the slicer's feature label ("" before the first) and object label
  // ("" outside any object). labels_version() changes whenever either changes.
  const std::string& feature() const { return feature_; }
  const std::string& object() const { return object_; }
  std::uint64_t labels_version() const { return labels_version_; }

  const FileInfo& info() const { return info_; }
  const ExtruderEvents& events() const { return events_; }
  std::size_t lines() const { return lines_; }
  std::size_t moves() const { return moves_; }  // G0/G1/G2/G3 executed

 private:
  Status command(const GcodeLine& g);
  // Where X/Y/Z of a move or arc take the nozzle (units, relative mode and G92 applied), into
  // `target`; the letter of an axis out of range, else 0. (No Result<Vec3>: returning one cost
  // a store-forwarding stall on every move, 8 % of gcode-stats' time.)
  char target_of(const GcodeLine& g, double scale, Vec3& target) const;
  Status move(const GcodeLine& g);
  Status arc(const GcodeLine& g, bool clockwise);
  void comment(std::string_view c);
  void extended(const GcodeLine& g);
  void set_feature(std::string_view label);
  void set_object(std::string_view label);
  void segment(const Vec3& from, const Vec3& to, double de, bool xy_travel);
  Error error(std::string message) const;

  ExtrusionSink& sink_;
  InterpreterOptions options_;
  Vec3 position_ = Vec3::Zero();
  Vec3 offset_ = Vec3::Zero();  // physical = logical + offset (G92)
  double e_ = 0.0;
  bool axes_relative_ = false;
  std::optional<bool> e_relative_override_;  // M82/M83, cleared by G90/G91
  bool inches_ = false;
  int plane_ = 17;
  bool m200_volumetric_ = false;
  // Filament retracted or wiped and not yet refilled, per tool (T0…T15): a tool change
  // retracts one filament and primes another.
  std::array<EAmount, 16> drawn_back_{};
  std::size_t tool_ = 0;
  std::string cura_settings_;  // ;SETTING_3 text, up to a limit
  bool flavor_volumetric_ = false;
  std::string feature_, object_;
  std::uint64_t labels_version_ = 0;
  FileInfo info_;
  ExtruderEvents events_;
  std::size_t lines_ = 0;
  std::size_t moves_ = 0;
};

}  // namespace rolypoly::gcode
