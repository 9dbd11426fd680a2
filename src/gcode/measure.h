#pragma once
// The material a sliced G-code file really deposits: volume and mass moments integrated
// from its extrusion, per object and per feature label, with skirt, brim, support, wipe
// tower and start code kept apart from the model, and retraction/prime/wipe E reported
// on their own. Streams the file in constant memory.
//
// Each extruding move deposits V = E × filament cross-section (E itself when volumetric)
// spread uniformly along its segment from a to b: with midpoint m and d = b − a,
//   ∫dV = V,  ∫p dV = V m,  ∫p pᵀ dV = V (m mᵀ + d dᵀ / 12)
// (the second moment of a uniform rod, e.g. Goldstein, Classical Mechanics, §5.3).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "core/vec.h"
#include "gcode/features.h"
#include "mass/moments.h"

namespace rolypoly::gcode {

struct FeatureTotals {
  mass::Moments volume;      // mm³, about the G-code origin (the slicer's bed frame)
  double filament_mm = 0.0;  // filament length pushed for these moves
  double path_mm = 0.0;      // length of the extruding path
  std::size_t moves = 0;     // extruding pieces (an arc's chords count one each)

  FeatureTotals& operator+=(const FeatureTotals& o);
};

using ClassTotals = std::array<FeatureTotals, kFeatureClassCount>;  // index: FeatureClass

// Pure-E extruder motion, in filament mm (after G20 scaling and volumetric conversion).
struct NonDepositing {
  double retracted_mm = 0.0, primed_mm = 0.0, wiped_mm = 0.0;
  std::size_t retracts = 0, primes = 0, wipes = 0;
  // Positive E beyond the refill of a retraction, without XY travel: deposited at a point
  // (counted in the totals above as well, under its labels).
  double blobbed_mm = 0.0;
  std::size_t blobs = 0;
  std::size_t firmware_retracts = 0, firmware_unretracts = 0;  // G10 / G11 (amounts unknown)
};

struct ExtrusionReport {
  // object label ("" outside any object, Cura's NONMESH) → the slicer's feature label
  // ("" before the first label) → totals. classify_feature(label) gives the class.
  // PrusaSlicer 2.5 labels objects only with gcode_label_objects = 1 (off by default);
  // Cura's ;MESH: names the mesh as given on its command line (the full path).
  std::map<std::string, std::map<std::string, FeatureTotals>> by_object_and_feature;
  ClassTotals by_class;
  FeatureTotals model_total, excluded_total;

  // When ReadOptions::region_of is set: deposits per region index it returned (pieces of
  // at most region_step_mm), and those it put in no region (-1).
  std::vector<ClassTotals> by_region;
  ClassTotals outside_regions;

  NonDepositing non_depositing;
  double filament_diameter_mm = 0.0;       // 0 when unknown and unneeded (all E volumetric)
  std::string filament_diameter_source;    // "caller", "file", ""
  bool volumetric = false;                 // some E was volumetric
  std::optional<double> estimated_time_s;  // the slicer's own estimate
  std::size_t lines = 0, layers = 0, moves = 0, truncated_comment_lines = 0;
  std::string slicer;  // "PrusaSlicer 2.5.0", "Cura_SteamEngine 4.13.0"
  std::string flavor;  // Cura's ;FLAVOR:
  std::optional<double> footer_filament_mm, footer_filament_cm3;  // the slicer's totals
  Vec3 model_min = Vec3::Zero(), model_max = Vec3::Zero();        // deposit bounds, model classes
  std::vector<std::string> warnings;  // unknown labels, unlabelled material
};

// Returns a region index ≥ 0 for a deposit point (mm, G-code frame), or -1 for none.
using RegionClassifier = std::function<int(const Vec3& point_mm)>;

struct ReadOptions {
  std::optional<double> filament_diameter_mm;  // overrides the file's
  std::size_t max_line_bytes = std::size_t{1} << 20;
  std::uint64_t max_file_bytes = std::uint64_t{1} << 36;
  std::size_t max_labels = 100000;  // distinct (object, feature) pairs
  double arc_tolerance_mm = 0.001;
  // The bead of a layer lies below the nozzle: its centre is half a layer height under
  // the nozzle path. When set, each deposit is lowered by half the height of its layer
  // (nozzle z minus the previous layer's, from the deposits themselves; not for vase mode).
  // Off by default: moments are then those of the nozzle path, the usual convention.
  bool bead_below_nozzle = false;
  RegionClassifier region_of;   // optional
  double region_step_mm = 0.5;  // deposits are cut into pieces this long for region_of
  std::size_t max_regions = 1 << 20;
};

// Errors: kIo (cannot read), kParse with where "file:line" (malformed G-code, no
// G-code moves at all), kLimit, kInvalidArgument (linear E but no filament diameter in
// the file or the options).
Result<ExtrusionReport> measure_gcode(const std::filesystem::path& path,
                                      const ReadOptions& options = {},
                                      const ProgressFn& progress = {});

// The same for G-code in memory; `name` is used in error places.
Result<ExtrusionReport> measure_gcode_text(std::string_view gcode, const ReadOptions& options = {},
                                           std::string_view name = "<memory>");

// First box containing the point wins; -1 when none does.
struct RegionBox {
  Vec3 min_mm, max_mm;
  int region = 0;
};
RegionClassifier box_classifier(std::vector<RegionBox> boxes);

// Sum of the model classes of a ClassTotals.
FeatureTotals model_sum(const ClassTotals& totals);

}  // namespace rolypoly::gcode
