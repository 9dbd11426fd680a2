#pragma once
// A pause in the G-code at the layer that closes a weight pocket (README, "A weight in the base"):
// the printer stops before printing the first layer above the cavity's roof, the user drops the
// weight in, and resumes. Moving the head away is the firmware's part of M601/M600; for M0/M1 (and
// M25, M226) an M117 message says what to do.
//
// Streams line by line (constant memory apart from the lines of one layer start it holds
// while looking for that layer's z). Layers are recognised as the slicers mark them
// (gcode/layer_marker.h):
//   PrusaSlicer/OrcaSlicer  ;LAYER_CHANGE then ;Z:<z>
//   BambuStudio             ; CHANGE_LAYER then ; Z_HEIGHT: <z>
//   Cura                    ;LAYER:<n>, then the first G0/G1 with a Z word
// Idempotent: a file that already holds the block (its first line, kPauseMarker) passes
// through unchanged.

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "gcode/layer_marker.h"

namespace rolypoly::gcode {

inline constexpr std::string_view kPauseMarker = "; rolypoly: pause to insert the weight";

struct PauseSpec {
  double closing_z_mm = 0.0;     // plate z of the cavity's roof: pause before the layer above
  std::string command = "M601";  // the printer profile's pause_gcode
  std::string what;              // "12.7 mm steel ball, 8.42 g", for the comment
  std::string message = "Insert weight";  // M117 text for M0/M1/M25/M226
};

struct PauseResult {
  bool inserted = false;
  bool already_present = false;  // the block was there: nothing inserted
  double layer_z_mm = 0.0;       // print z of the layer the pause precedes
  std::size_t before_line = 0;   // 1-based input line the block was put before
  std::size_t layers_seen = 0;
};

// The block's lines, without terminators.
std::vector<std::string> pause_block(const PauseSpec& spec, double layer_z_mm);

using EmitFn = std::function<Status(std::string_view line)>;

class PauseInserter {
 public:
  explicit PauseInserter(PauseSpec spec);

  // One input line (no terminator) in; `emit` gets the lines to write, in order. A non-ok
  // Status from `emit` is returned.
  Status feed(std::string_view line, const EmitFn& emit);
  // The end of the input: emits any held lines.
  Status finish(const EmitFn& emit);

  const PauseResult& result() const { return result_; }

 private:
  Status decide(double layer_z_mm, const EmitFn& emit);
  Status flush(const EmitFn& emit);

  PauseSpec spec_;
  PauseResult result_;
  std::size_t line_no_ = 0;
  bool done_ = false;  // inserted, found, or past the closing layer
  // After a layer's marker: its height comes in a comment, or in the next move with a Z.
  enum class Wait { kNone, kZComment, kMove } wait_ = Wait::kNone;
  LayerMarker marker_ = LayerMarker::kNone;
  std::vector<std::string> held_;
  std::size_t held_first_line_ = 0;
};

// The whole text at once (tests, small files). Errors: kInvalidArgument when no layer of the
// file lies above the closing z, or it has no layer markers at all (the pause would be lost).
Result<std::string> insert_pause(std::string_view gcode, const PauseSpec& spec,
                                 PauseResult* result = nullptr);

}  // namespace rolypoly::gcode
