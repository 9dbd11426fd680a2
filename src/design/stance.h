#pragma once
// How a toy comes to rest, decided in one place from its balance check: the design's verdict
// (analysis/verdict.h) and the printed toy's (verify/verdict.h) both start from it, with the
// same words. A toy rights itself when its centre of mass is below the righting point 1/(2a)
// (eq. 8) and it rests upright within the allowed lean; it rights itself but leans when its
// centre of mass off the axis makes it rest leaning more than that, atan(x0 / margin); it does
// not right itself when the centre of mass is at or above the righting point.

#include <string_view>

#include "design/toy_check.h"

namespace rolypoly::design {

enum class Stance {
  kRightsItself,
  kLeans,  // rights itself, but rests leaning more than the allowed lean
  kFalls,  // does not right itself
};

// The lean a maker accepts by default (verify, postprocess --max-lean), degrees.
inline constexpr double kDefaultMaxLeanDeg = 1.5;

// "rights itself", "rights itself but leans", "does not right itself".
std::string_view to_string(Stance stance);

// Precondition: max_lean_deg > 0.
Stance stance_of(const ToyCheck& check, double max_lean_deg = kDefaultMaxLeanDeg);

}  // namespace rolypoly::design
