#pragma once
// `rolypoly postprocess` (README, "Inside the slicer"): what a slicer's post-processing hook runs
// on every export. It measures the G-code against its design (verify: the parts found in the
// G-code, every deposit attributed to the part under the nozzle), corrects the sparse infill per
// design cell when the printed centre of mass misses the axis or sits too high, measures the
// corrected file again by the same attribution and keeps the correction only if the toy came
// closer to the axis and no higher, writes a report into the header and replaces the file
// atomically. Any failure, a G-code that does not print the design, a toy that would not
// right itself or would lean more than allowed leaves the slicer's file byte for byte as it
// was. A file this wrote for this design is recognised (body and design hashes) and left
// alone.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/result.h"
#include "gcode/measure.h"
#include "postprocess/correction.h"
#include "postprocess/report_block.h"
#include "verify/verify.h"

namespace rolypoly::postprocess {

struct PostprocessOptions {
  bool check_only = false;            // measure and report; never write
  bool correct = true;                // allow the sparse-infill correction
  double off_axis_trigger_mm = 0.05;  // correct when the centre of mass is further off
  double height_allowance_mm = 0.3;   // ... or higher than designed by more than this
  double max_change = 0.15;           // per-cell bound on the extrusion scale, ±
  verify::VerifyOptions verify;       // filament diameter, the allowed lean (--max-lean)
  std::string design_label;           // how the report names the design (its path)
  std::string version;                // rolypoly's, for the block's first line
};

enum class Outcome {
  kAlreadyProcessed,  // the file is exactly what an earlier run wrote: unchanged
  kChecked,           // --check-only: measured and reported, unchanged
  kWritten,           // report written, extrusion unchanged
  kCorrected,         // report written and sparse infill corrected
  kNoGain,            // a correction was made but brought the toy no closer: unchanged
  kRejected,          // the toy would not right itself, or would lean too much: unchanged
};

struct PostprocessResult {
  Outcome outcome = Outcome::kChecked;
  std::optional<verify::VerifyReport> before;  // as the slicer wrote it
  std::optional<verify::VerifyReport> after;   // the corrected file, measured again
  std::optional<CorrectionPlan> plan;
  double height_limit_mm = 0.0;  // the centre-of-mass height the correction aims under
  ReportEntries entries;         // the block written, or found
  bool rights_itself = false;    // the verdict is "rights itself" (not leaning too much)
  std::string verdict_line;      // verify::VerdictSummary::line() of the final measurement
  std::string problem;           // why it was rejected and what to change
  std::vector<std::string> notes;

  // The measurement the verdict is based on.
  const verify::VerifyReport* final_report() const {
    return after ? &*after : before ? &*before : nullptr;
  }
};

// Failures to write the result start their message with this (the CLI's exit code 9).
inline constexpr std::string_view kWriteFailure = "cannot write the G-code: ";

// Errors (the file is then unchanged): kIo/kParse/kLimit reading the G-code, kInvalidArgument
// when it does not print the design (the cause named, as verify), kIo when it cannot be
// written (read-only).
Result<PostprocessResult> postprocess_gcode(const std::filesystem::path& gcode,
                                            const verify::Design& design,
                                            const PostprocessOptions& options,
                                            const ProgressFn& progress = {});

}  // namespace rolypoly::postprocess
