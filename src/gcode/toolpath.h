#pragma once
// The nozzle's whole path through a G-code file, kept in memory in a compact form so that
// verify can find the parts in it (registration) and then attribute every move to the part
// under the nozzle (docs/gcode_attribution.md) without reading the file twice. One pass:
// every deposit (straight pieces; an arc's chords), every retraction, wipe and unretraction
// with where it happened, the labels that were open, and what the file says about itself.
//
// Memory: 28 bytes a move (about 70 MB for the 84 MB G-code of a 150 mm bunny) plus the
// label runs; positions are single precision (15 µm at 250 mm, far below a line width).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "core/vec.h"
#include "gcode/features.h"
#include "gcode/interpreter.h"

namespace rolypoly::gcode {

enum class MoveKind : std::uint8_t {
  kDeposit,    // E > 0 laid along the move (from == to for a blob)
  kRetract,    // E drawn back (a wipe when from != to)
  kUnretract,  // E refilled at `from`
};

struct ToolMove {
  float x0, y0, x1, y1;  // mm, the file's frame (the slicer's bed)
  float z;               // nozzle height at the end
  float e;               // E units > 0 (filament mm, or mm³ when `volumetric`)
  MoveKind kind;
  std::uint8_t flags;  // kVolumetric
  static constexpr std::uint8_t kVolumetric = 1;

  Vec3 from() const { return {x0, y0, z}; }
  Vec3 to() const { return {x1, y1, z}; }
};

// From move `first` on (until the next run), these labels were open.
struct LabelRun {
  std::size_t first = 0;
  std::uint32_t feature = 0;  // index into Toolpath::features
  std::uint32_t object = 0;   // index into Toolpath::objects
};

struct Toolpath {
  std::vector<ToolMove> moves;
  std::vector<LabelRun> runs;
  std::vector<std::string> features;  // the slicer's feature labels; [0] = "" (none yet)
  std::vector<FeatureClass> feature_class;
  std::vector<bool> feature_outer_wall;
  std::vector<std::string> objects;  // object labels; [0] = "" (outside every object)
  FileInfo info;
  ExtruderEvents events;
  std::size_t lines = 0, gcode_moves = 0, truncated_comment_lines = 0;

  // The run a move belongs to; runs are sorted by `first`.
  const LabelRun& run_of(std::size_t move) const;
};

// The distinct nozzle heights at which the toolpath deposits, sorted, each with the height
// of the layer it tops (the bead lies between it and the height below). Heights within
// 0.1 µm are one layer.
class LayerTable {
 public:
  explicit LayerTable(const Toolpath& path);
  std::size_t size() const { return z_.size(); }
  double z(std::size_t i) const { return z_[i]; }
  // The layer of a nozzle height (its nearest entry).
  std::size_t index_of(double z) const;
  // z minus the height below (z itself for the first), clamped to [0, 2] mm.
  double height_at(std::size_t i) const;
  double height_below(double z) const { return z_.empty() ? 0.0 : height_at(index_of(z)); }

 private:
  std::vector<double> z_;
};

struct ToolpathOptions {
  std::size_t max_line_bytes = std::size_t{1} << 20;
  std::uint64_t max_file_bytes = std::uint64_t{1} << 36;
  std::size_t max_labels = 100000;  // distinct feature and object labels each
  std::size_t max_moves = std::size_t{1} << 28;
  double arc_tolerance_mm = 0.001;
};

// Errors: kIo, kParse with "file:line" (malformed G-code, no moves at all), kLimit.
Result<Toolpath> read_toolpath(const std::filesystem::path& path,
                               const ToolpathOptions& options = {},
                               const ProgressFn& progress = {});
Result<Toolpath> read_toolpath_text(std::string_view gcode, const ToolpathOptions& options = {},
                                    std::string_view name = "<memory>");

}  // namespace rolypoly::gcode
