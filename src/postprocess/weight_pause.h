#pragma once
// The weight pocket's pause in `rolypoly postprocess` (README, "A weight in the base"): when the
// design has a pocket, the pause (gcode/pause_insert.h) goes into the G-code before it is measured
// and reported, so that the report's body hash covers it and a second run changes nothing.
//
// The pause is put into a hidden copy beside the file; postprocess runs on the copy, and the
// copy replaces the file (one rename) only when postprocess wrote it. On any failure, a
// rejection or --check-only the slicer's file stays byte for byte as it was.

#include <filesystem>
#include <functional>

#include "core/result.h"
#include "gcode/pause_insert.h"
#include "postprocess/postprocess.h"
#include "verify/verify.h"

namespace rolypoly::postprocess {

// The pause for the design's pocket: its roof's plate z (through the plate map when the
// record has one), the printer's pause command. Precondition: design.pocket.
gcode::PauseSpec weight_pause_spec(const record::DesignRecord& design);

using PostprocessRun = std::function<Result<PostprocessResult>(const std::filesystem::path& gcode)>;

// `run` on `gcode` with the pause in, when the design has a pocket (else `run(gcode)` as it
// is). Errors: those of `run` (their place named as `gcode`), and of the pause insertion
// (no layer above the roof: the file is then unchanged).
Result<PostprocessResult> postprocess_with_weight_pause(const std::filesystem::path& gcode,
                                                        const record::DesignRecord& design,
                                                        bool check_only, const PostprocessRun& run);

}  // namespace rolypoly::postprocess
