#include "verify/verdict.h"

#include <fmt/format.h>

namespace rolypoly::verify {

std::string VerdictSummary::line() const {
  const std::string lean =
      verdict == Verdict::kLeans
          ? fmt::format("lean {:.2f}° at rest (more than {:.2f}°)", lean_deg, max_lean_deg)
          : fmt::format("lean {:.2f}° at rest", lean_deg);
  return fmt::format("{}: {}, {:.3f} mm off the axis, margin {:.2f} mm (2a·c_M = {:.3f})",
                     to_string(verdict), lean, off_axis_mm, margin_mm, margin_ratio);
}

VerdictSummary judge(const design::ToyCheck& check, double max_lean_deg) {
  VerdictSummary v;
  v.lean_deg = check.lean_deg;
  v.max_lean_deg = max_lean_deg;
  v.off_axis_mm = check.off_axis_mm;
  v.margin_mm = check.margin_mm;
  v.margin_ratio = check.margin_ratio;
  v.verdict = design::stance_of(check, max_lean_deg);
  return v;
}

}  // namespace rolypoly::verify
