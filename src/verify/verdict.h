#pragma once
// The one verdict verify and postprocess give a printed toy: it rights itself; it rights itself
// but rests leaning by more than the maker allows (a centre of mass off the axis); or it does
// not right itself. Every verdict line carries the lean, the distance off the axis and the
// margin (docs/gcode_attribution.md).

#include <string>

#include "design/stance.h"
#include "design/toy_check.h"

namespace rolypoly::verify {

// The printed toy's stance (design/stance.h: one classification for the design and the print).
using Verdict = design::Stance;
using design::to_string;

struct VerdictSummary {
  Verdict verdict = Verdict::kFalls;
  double lean_deg = 0.0;  // rest lean from the centre of mass off the axis
  double max_lean_deg = design::kDefaultMaxLeanDeg;  // the allowed lean
  double off_axis_mm = 0.0;
  double margin_mm = 0.0;  // righting point less the centre of mass's height
  double margin_ratio = 0.0;

  // "rights itself but leans: lean 6.9° at rest (more than 1.5°), 0.318 mm off the axis,
  // margin 2.79 mm"
  std::string line() const;
};

// Precondition: max_lean_deg > 0.
VerdictSummary judge(const design::ToyCheck& check, double max_lean_deg);

}  // namespace rolypoly::verify
